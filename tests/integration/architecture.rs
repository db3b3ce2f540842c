//! The library's layers run one way: every top-level module of `src/` imports only modules of
//! the layers below its own (the table below, which the README's layout follows). Test code
//! (`#[cfg(test)]` modules) may reach up; the modules themselves may not.
//!
//! The check reads the sources: every `crate::` path (in `use` declarations, groups included,
//! and in expressions) and every `super::` path that climbs out of its top-level module names
//! the module it imports. Comments, strings and test modules are skipped.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The layers, bottom first. A module may import the modules of any layer before its own.
const LAYERS: &[&[&str]] = &[
    &["error"],
    &["cpu", "threads", "progress"],
    &["math"],
    &["params"],
    &["sampler"],
    &["texture"],
    &["bsdf"],
    &["shape"],
    &["accel"],
    &["emitter"],
    &["film"],
    &["camera"],
    &["output"],
    &["scene"],
    &["integrator"],
    &["render"],
    &["pose"],
    &["model"],
    &["placement"],
    &["composite"],
    &["draw"],
    &["dataset"],
    &["eval"],
    &["report"],
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|layer| layer.contains(&module))
}

/// One import of another top-level module: where it is and what it names.
#[derive(Debug, PartialEq)]
struct Import {
    line: usize,
    module: String,
}

/// `src` with comments, string and character literals blanked out (newlines kept, so that
/// line numbers stay right).
fn strip_comments_and_strings(src: &str) -> String {
    let b = src.as_bytes();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    let blank = |out: &mut String, c: u8| out.push(if c == b'\n' { '\n' } else { ' ' });
    while i < b.len() {
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            let mut depth = 0;
            while i < b.len() {
                if b[i..].starts_with(b"/*") {
                    depth += 1;
                    i += 2;
                    out.push_str("  ");
                } else if b[i..].starts_with(b"*/") {
                    depth -= 1;
                    i += 2;
                    out.push_str("  ");
                    if depth == 0 {
                        break;
                    }
                } else {
                    blank(&mut out, b[i]);
                    i += 1;
                }
            }
        } else if b[i] == b'"' || raw_string_starts(b, i) {
            i = skip_string(b, i, &mut out);
        } else if b[i] == b'\'' && b.get(i + 2) == Some(&b'\'') {
            out.push_str("   ");
            i += 3;
        } else if b[i] == b'\'' && b.get(i + 1) == Some(&b'\\') {
            // An escaped character literal: '\n', '\'', '\u{..}'; the escaped character may be
            // a quote itself.
            let end = b[i + 3..].iter().position(|&c| c == b'\'').map_or(b.len(), |p| i + 4 + p);
            out.push_str(&" ".repeat(end - i));
            i = end;
        } else {
            out.push(b[i] as char);
            i += 1;
        }
    }
    out
}

/// Whether a raw string literal (`r"..."`, `r#"..."#`, `br"..."`) starts at `i`: an `r` that
/// does not end an identifier, then hashes and a quote (not a raw identifier such as `r#type`).
fn raw_string_starts(b: &[u8], i: usize) -> bool {
    let ident = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    let before_ok = match i {
        0 => true,
        _ if b[i - 1] == b'b' => i < 2 || !ident(b[i - 2]),
        _ => !ident(b[i - 1]),
    };
    let mut j = i + 1;
    while b.get(j) == Some(&b'#') {
        j += 1;
    }
    b[i] == b'r' && before_ok && b.get(j) == Some(&b'"')
}

/// Skips the string literal (plain or raw) starting at `i`, blanking it into `out`; returns the
/// index after it.
fn skip_string(b: &[u8], mut i: usize, out: &mut String) -> usize {
    let start = i;
    let raw = b[i] == b'r';
    let mut hashes = 0;
    if raw {
        i += 1;
        while b.get(i) == Some(&b'#') {
            hashes += 1;
            i += 1;
        }
    }
    i += 1; // the opening quote
    while i < b.len() {
        if !raw && b[i] == b'\\' {
            i += 2;
            continue;
        }
        if b[i] == b'"' && b[i + 1..].iter().take(hashes).filter(|&&c| c == b'#').count() == hashes {
            i += 1 + hashes;
            break;
        }
        i += 1;
    }
    for &c in &b[start..i.min(b.len())] {
        out.push(if c == b'\n' { '\n' } else { ' ' });
    }
    i
}

/// `src` without its `#[cfg(test)]` items (a module's body or a declaration), and the names of
/// the test modules it declares in files of their own.
fn strip_test_items(src: &str) -> (String, Vec<String>) {
    let mut out = src.to_string();
    let mut test_files = Vec::new();
    let mut from = 0;
    while let Some(at) = out[from..].find("#[cfg(test)]").map(|p| p + from) {
        let rest = &out[at..];
        let body = rest.find('{');
        let semi = rest.find(';');
        let body = body.filter(|&b| semi.is_none_or(|s| b < s));
        let end = match (body, semi) {
            (Some(b), _) => at + b + matching_brace(&rest[b..]),
            (None, Some(s)) => {
                // A declaration: `mod name;` is a test module in a file of its own.
                let decl = &rest[..s];
                if let Some(name) = decl.split_whitespace().skip_while(|w| *w != "mod").nth(1) {
                    test_files.push(name.to_string());
                }
                at + s + 1
            }
            (None, None) => out.len(),
        };
        let blanked: String = out[at..end].chars().map(|c| if c == '\n' { '\n' } else { ' ' }).collect();
        out.replace_range(at..end, &blanked);
        from = end;
    }
    (out, test_files)
}

/// The length of the brace group `s` starts with, closing brace included.
fn matching_brace(s: &str) -> usize {
    let mut depth = 0;
    for (i, c) in s.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if depth == 0 {
                    return i + 1;
                }
            }
            _ => {}
        }
    }
    s.len()
}

fn identifier_at(s: &str) -> &str {
    let end = s.find(|c: char| !(c.is_alphanumeric() || c == '_')).unwrap_or(s.len());
    &s[..end]
}

fn line_of(src: &str, at: usize) -> usize {
    src[..at].matches('\n').count() + 1
}

/// The top-level modules that the code of module `path` (its path below the crate, e.g.
/// `["scene", "gltf", "camera"]`) imports, other than its own.
fn imports(code: &str, path: &[String]) -> Vec<Import> {
    let mut found = Vec::new();
    let own = &path[0];
    let mut push = |at: usize, module: &str| {
        if !module.is_empty() && module != own && module != "self" && module != "super" {
            found.push(Import { line: line_of(code, at), module: module.to_string() });
        }
    };
    for (at, _) in code.match_indices("crate::") {
        if code[..at].ends_with(|c: char| c.is_alphanumeric() || c == '_' || c == ':') {
            continue; // `$crate::` or a longer path
        }
        let rest = &code[at + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            // `crate::{a::x, b::{y, z}}`: the names at the group's top level.
            let group = &group[..matching_brace(rest) - 2];
            let mut depth = 0;
            let mut start = true;
            for (i, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => start = true,
                    c if start && depth == 0 && !c.is_whitespace() => {
                        push(at, identifier_at(&group[i..]));
                        start = false;
                    }
                    _ => {}
                }
            }
        } else {
            push(at, identifier_at(rest));
        }
    }
    for (at, _) in code.match_indices("super::") {
        if code[..at].ends_with(|c: char| c.is_alphanumeric() || c == '_' || c == ':') {
            continue; // counted with the first `super::` of the chain
        }
        let mut rest = &code[at..];
        let mut up = 0;
        while let Some(r) = rest.strip_prefix("super::") {
            up += 1;
            rest = r;
        }
        // Climbing to the crate root and naming another top-level module from there.
        if up == path.len() {
            push(at, identifier_at(rest));
        }
    }
    found
}

/// Every library source file under `dir` with its module path, skipping the test modules
/// declared in files of their own.
fn library_files(dir: &Path, path: &[String], skip: &BTreeSet<String>, out: &mut Vec<(PathBuf, Vec<String>)>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    entries.sort();
    for p in entries {
        let stem = p.file_stem().unwrap().to_string_lossy().to_string();
        if skip.contains(&stem) {
            continue;
        }
        if p.is_dir() {
            let mut sub = path.to_vec();
            sub.push(stem);
            library_files(&p, &sub, skip, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            let mut module = path.to_vec();
            if stem != "mod" {
                module.push(stem);
            }
            out.push((p, module));
        }
    }
}

/// The names `lib.rs` re-exports at the crate root (`pub use error::{Error, Result};`), each
/// with the module it comes from.
fn root_reexports(src_dir: &Path) -> Vec<(String, String)> {
    let lib = std::fs::read_to_string(src_dir.join("lib.rs")).unwrap_or_default();
    let mut out = Vec::new();
    for line in lib.lines().filter_map(|l| l.trim().strip_prefix("pub use ")) {
        let Some((module, names)) = line.trim_end_matches(';').split_once("::") else { continue };
        for name in names.trim_matches(|c| c == '{' || c == '}').split(',') {
            out.push((name.trim().to_string(), module.to_string()));
        }
    }
    out
}

/// Every import of a module of the same or a higher layer, as `file:line: a imports b`.
fn violations(src_dir: &Path) -> Vec<String> {
    let reexports = root_reexports(src_dir);
    let mut files = Vec::new();
    let roots = BTreeSet::from(["lib".to_string(), "main".to_string()]);
    library_files(src_dir, &[], &roots, &mut files);
    let mut bad = Vec::new();
    let mut test_modules = BTreeSet::new();
    // Test modules in files of their own are found in their parents, which sort first.
    files.sort_by_key(|(_, m)| m.len());
    for (file, module) in &files {
        if (1..=module.len()).any(|n| test_modules.contains(&module[..n])) {
            continue;
        }
        let text = std::fs::read_to_string(file).unwrap();
        let (code, tests) = strip_test_items(&strip_comments_and_strings(&text));
        for t in tests {
            let mut m = module.clone();
            m.push(t);
            test_modules.insert(m);
        }
        let Some(own) = layer_of(&module[0]) else {
            bad.push(format!("{}: module {} is in no layer", file.display(), module[0]));
            continue;
        };
        for mut import in imports(&code, module) {
            if let Some((_, from)) = reexports.iter().find(|(name, _)| *name == import.module) {
                import.module = from.clone();
            }
            if import.module == module[0] {
                continue;
            }
            match layer_of(&import.module) {
                Some(l) if l < own => {}
                Some(_) => bad.push(format!(
                    "{}:{}: {} imports {}, which is not below it",
                    file.display(),
                    import.line,
                    module[0],
                    import.module
                )),
                None => bad.push(format!("{}:{}: unknown module {}", file.display(), import.line, import.module)),
            }
        }
    }
    bad
}

#[test]
fn every_module_imports_only_the_layers_below_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let bad = violations(&src);
    assert!(
        bad.is_empty(),
        "{} import(s) against the layers (tests/integration/architecture.rs):\n{}",
        bad.len(),
        bad.join("\n")
    );
}

#[test]
fn every_top_level_module_has_a_layer() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let lib = std::fs::read_to_string(src.join("lib.rs")).unwrap();
    let declared: Vec<&str> =
        lib.lines().filter_map(|l| l.trim().strip_prefix("pub mod ")).map(|m| m.trim_end_matches(';')).collect();
    assert!(declared.len() > 10);
    for m in declared {
        assert!(layer_of(m).is_some(), "src/{m}: add it to LAYERS in tests/integration/architecture.rs");
    }
}

#[test]
fn the_reader_finds_imports_and_skips_comments_strings_and_tests() {
    let path = vec!["bsdf".to_string(), "diffuse".to_string()];
    let code = r#"
use crate::math::Rgb;
use crate::{params::props::Props, texture::{self, Texture}};
// use crate::scene::Scene;
/* crate::render */
const S: &str = "crate::dataset";
fn f() { let _ = crate::sampler::Sampler::new(0, 0, 0); let _ = super::super::shape::Mesh::default(); }
#[cfg(test)]
mod tests {
    use crate::scene::Scene;
}
"#;
    let (stripped, tests) = strip_test_items(&strip_comments_and_strings(code));
    assert!(tests.is_empty());
    let found: Vec<(usize, String)> = imports(&stripped, &path).into_iter().map(|i| (i.line, i.module)).collect();
    let want = [(2, "math"), (3, "params"), (3, "texture"), (7, "sampler"), (7, "shape")];
    assert_eq!(found, want.map(|(l, m)| (l, m.to_string())).to_vec());
    let (_, files) = strip_test_items("#[cfg(test)]\nmod testing;\npub mod other;");
    assert_eq!(files, ["testing"]);
}

#[test]
fn an_upward_import_is_reported() {
    let dir = std::env::temp_dir().join(format!("dynadog-architecture-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("math")).unwrap();
    std::fs::write(dir.join("math/mod.rs"), "pub mod frame;\n").unwrap();
    std::fs::write(dir.join("math/frame.rs"), "use crate::error::Result;\nuse crate::scene::Scene;\n").unwrap();
    let bad = violations(&dir);
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert!(bad[0].ends_with("frame.rs:2: math imports scene, which is not below it"), "{}", bad[0]);
}
