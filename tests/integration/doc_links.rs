//! Every relative link in the repository's Markdown resolves.
//!
//! Walks every `*.md` under the crate root (skipping `target/`, `node_modules/` and hidden
//! folders such as `.git/`), finds its inline links and images, `[text](target)` and
//! `![alt](target)`, and its reference definitions, `[label]: target`, and checks each target
//! that is not a URL (`http:`, `https:`, `mailto:` or any other scheme):
//! - the file or folder exists, relative to the Markdown file (`#anchor` stripped);
//! - an anchor (`#name` alone, or after a path to a `.md` file) names a heading of that file,
//!   slugged as GitHub does: lower case, spaces to `-`, punctuation other than `-` and `_`
//!   dropped, `-1`, `-2`, ... after repeats.
//!
//! Fenced code blocks, indented code blocks and code spans hold no links. The test fails listing
//! every broken link as `file:line`.

use std::collections::{HashMap, HashSet};
use std::path::{Component, Path, PathBuf};

/// A link found in a Markdown file: its 1-based line and its target as written.
#[derive(Debug, PartialEq)]
struct Link {
    line: usize,
    target: String,
}

/// What a Markdown file offers and asks for: its heading anchors and its links.
#[derive(Debug, Default)]
struct Document {
    anchors: HashSet<String>,
    links: Vec<Link>,
}

/// Every `*.md` under `dir`, sorted, without `target/`, `node_modules/` and hidden folders.
fn markdown_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let mut entries: Vec<_> = entries.filter_map(|e| e.ok()).map(|e| e.path()).collect();
    entries.sort();
    for path in entries {
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or_default();
        if path.is_dir() {
            if !(name.starts_with('.') || name == "target" || name == "node_modules") {
                markdown_files(&path, out);
            }
        } else if name.ends_with(".md") {
            out.push(path);
        }
    }
}

/// GitHub's anchor for a heading's text: lower case, spaces to `-`, and every character other
/// than letters, digits, `-` and `_` dropped.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The index of the `)` that closes the parenthesis opened just before `start` (nested
/// parentheses and backslash escapes skipped), or the length of `chars` if none does.
fn closing_paren(chars: &[char], start: usize) -> usize {
    let mut depth = 1;
    let mut j = start;
    while j < chars.len() {
        match chars[j] {
            '\\' => j += 1,
            '(' => depth += 1,
            ')' => {
                depth -= 1;
                if depth == 0 {
                    return j;
                }
            }
            _ => {}
        }
        j += 1;
    }
    chars.len()
}

/// The text a heading shows: links and images reduced to their text, code spans to their
/// content, emphasis markers dropped.
fn heading_text(raw: &str) -> String {
    let chars: Vec<char> = raw.chars().collect();
    let mut out = String::new();
    let mut i = 0;
    while i < chars.len() {
        match chars[i] {
            '!' if chars.get(i + 1) == Some(&'[') => i += 1,
            '[' => i += 1,
            // Skip the target.
            ']' if chars.get(i + 1) == Some(&'(') => i = closing_paren(&chars, i + 2) + 1,
            '`' | '*' => i += 1,
            c => {
                out.push(c);
                i += 1;
            }
        }
    }
    out
}

/// The line with its code spans blanked out (same length, so columns keep their meaning).
fn without_code_spans(line: &str) -> String {
    let chars: Vec<char> = line.chars().collect();
    let mut out = String::with_capacity(line.len());
    let mut i = 0;
    while i < chars.len() {
        if chars[i] == '`' {
            let run = chars[i..].iter().take_while(|&&c| c == '`').count();
            // The closing run of the same length, if any.
            let mut j = i + run;
            let mut close = None;
            while j < chars.len() {
                if chars[j] == '`' {
                    let r = chars[j..].iter().take_while(|&&c| c == '`').count();
                    if r == run {
                        close = Some(j);
                        break;
                    }
                    j += r;
                } else {
                    j += 1;
                }
            }
            match close {
                Some(j) => {
                    out.extend(std::iter::repeat_n(' ', j + run - i));
                    i = j + run;
                }
                None => {
                    out.extend(&chars[i..i + run]);
                    i += run;
                }
            }
        } else {
            out.push(chars[i]);
            i += 1;
        }
    }
    out
}

/// The targets of the inline links and images of one line (code spans already removed).
fn inline_targets(line: &str) -> Vec<String> {
    let chars: Vec<char> = line.chars().collect();
    let mut open = 0usize; // unclosed `[` so far
    let mut targets = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        match chars[i] {
            '\\' => i += 1, // an escaped character is text
            '[' => open += 1,
            ']' if open > 0 => {
                open -= 1;
                if chars.get(i + 1) == Some(&'(') {
                    // The destination runs to the matching `)`; a title may follow it.
                    let start = i + 2;
                    let j = closing_paren(&chars, start);
                    let inside: String = chars[start..j.min(chars.len())].iter().collect();
                    let inside = inside.trim();
                    let target = match inside.strip_prefix('<') {
                        Some(rest) => rest.split('>').next().unwrap_or_default(),
                        None => inside.split_whitespace().next().unwrap_or_default(),
                    };
                    targets.push(target.to_string());
                    i = j;
                }
            }
            _ => {}
        }
        i += 1;
    }
    targets
}

/// A reference definition's target: `[label]: target`, indented at most three spaces.
fn reference_target(line: &str) -> Option<String> {
    let indent = line.len() - line.trim_start_matches(' ').len();
    let rest = line.trim_start_matches(' ');
    if indent > 3 || !rest.starts_with('[') || rest.starts_with("[^") {
        return None;
    }
    let close = rest.find("]:")?;
    let target = rest[close + 2..].split_whitespace().next()?;
    Some(target.trim_start_matches('<').trim_end_matches('>').to_string())
}

fn is_list_item(line: &str) -> bool {
    let t = line.trim_start();
    t.starts_with("- ")
        || t.starts_with("* ")
        || t.starts_with("+ ")
        || t.split_once(". ").is_some_and(|(n, _)| !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()))
}

/// Reads a Markdown text's anchors and links.
fn parse(text: &str) -> Document {
    let mut doc = Document::default();
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut add_heading = |doc: &mut Document, raw: &str| {
        let base = slug(&heading_text(raw));
        let n = seen.entry(base.clone()).or_insert(0);
        let anchor = if *n == 0 { base.clone() } else { format!("{base}-{n}") };
        *n += 1;
        doc.anchors.insert(anchor);
    };
    let mut fence: Option<String> = None; // the opening fence while inside a fenced block
    let mut in_indented_code = false;
    let mut previous = ""; // the previous line, outside code
    for (number, line) in text.lines().enumerate() {
        let trimmed = line.trim_start();
        let indent = line.len() - trimmed.len();
        if let Some(f) = &fence {
            if indent <= 3
                && trimmed.starts_with(f.as_str())
                && trimmed.trim_start_matches(f.chars().next().unwrap()).trim().is_empty()
            {
                fence = None;
            }
            continue;
        }
        if indent <= 3 && (trimmed.starts_with("```") || trimmed.starts_with("~~~")) {
            let c = trimmed.chars().next().unwrap();
            fence = Some(trimmed.chars().take_while(|&x| x == c).collect());
            continue;
        }
        // An indented code block starts after a blank line (or follows one) with 4+ spaces; a
        // list item's continuation at 4+ spaces is taken for code too, which only ever skips a
        // link, never invents one.
        if line.trim().is_empty() {
            previous = "";
            continue;
        }
        if indent >= 4 && (previous.is_empty() || in_indented_code) {
            in_indented_code = true;
            continue;
        }
        in_indented_code = false;
        // Headings: ATX (`## Title`) and setext (a line of `=` or `-` under a paragraph line).
        let hashes = trimmed.chars().take_while(|&c| c == '#').count();
        if indent <= 3 && (1..=6).contains(&hashes) && trimmed[hashes..].starts_with([' ', '\t']) {
            let title = trimmed[hashes..].trim().trim_end_matches('#').trim_end();
            add_heading(&mut doc, title);
        } else if indent <= 3
            && !previous.is_empty()
            && !previous.trim_start().starts_with(['#', '|', '>'])
            && !is_list_item(previous)
            && (trimmed.trim_end().chars().all(|c| c == '=') || trimmed.trim_end().chars().all(|c| c == '-'))
        {
            add_heading(&mut doc, previous.trim());
        }
        // HTML anchors: `<a name="x">`, `id="x"`.
        for key in ["name=\"", "id=\""] {
            for (at, _) in line.match_indices(key) {
                if let Some(value) = line[at + key.len()..].split('"').next() {
                    doc.anchors.insert(value.to_string());
                }
            }
        }
        let code_free = without_code_spans(line);
        for target in inline_targets(&code_free).into_iter().chain(reference_target(&code_free)) {
            doc.links.push(Link { line: number + 1, target });
        }
        previous = line;
    }
    doc
}

/// Whether a target is a URL: a scheme (letters, digits, `+`, `-`, `.`) and a colon before any
/// `/`, `#` or `?`.
fn is_url(target: &str) -> bool {
    match target.find(':') {
        Some(colon) => {
            let scheme = &target[..colon];
            !scheme.is_empty()
                && scheme.chars().next().unwrap().is_ascii_alphabetic()
                && scheme.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.'))
        }
        None => false,
    }
}

/// `%XX` escapes decoded (a link to `my%20file.md` names `my file.md`).
fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = bytes.get(i + 1..i + 3).and_then(|h| std::str::from_utf8(h).ok());
        match hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
            Some(v) if bytes[i] == b'%' => {
                out.push(v);
                i += 3;
            }
            _ => {
                out.push(bytes[i]);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// `a/./b/../c` as `a/c`, without touching the file system.
fn normalise(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for part in path.components() {
        match part {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            other => out.push(other),
        }
    }
    out
}

/// The broken links of the file `md` (parsed as `doc`), as `file:line: message`; `docs` holds
/// every Markdown file's parse, by normalised path, for anchors into other files.
fn broken_links(root: &Path, md: &Path, doc: &Document, docs: &HashMap<PathBuf, Document>) -> Vec<String> {
    let shown = md.strip_prefix(root).unwrap_or(md).display().to_string();
    let dir = md.parent().unwrap_or(root);
    let mut broken = Vec::new();
    for link in &doc.links {
        let target = link.target.as_str();
        if target.is_empty() {
            broken.push(format!("{shown}:{}: empty link target", link.line));
            continue;
        }
        if is_url(target) {
            continue;
        }
        let (path_part, anchor) = match target.split_once('#') {
            Some((p, a)) => (p, Some(a)),
            None => (target, None),
        };
        let path_part = path_part.split('?').next().unwrap_or_default();
        let file =
            if path_part.is_empty() { md.to_path_buf() } else { normalise(&dir.join(percent_decode(path_part))) };
        if !file.exists() {
            broken.push(format!("{shown}:{}: `{target}`: no such file or folder", link.line));
            continue;
        }
        if let Some(anchor) = anchor {
            let anchor = percent_decode(anchor);
            match docs.get(&file) {
                Some(other) if !other.anchors.contains(&anchor) && !other.anchors.contains(&anchor.to_lowercase()) => {
                    broken.push(format!("{shown}:{}: `{target}`: no heading with the anchor #{anchor}", link.line))
                }
                Some(_) => {}
                None if file.extension().is_some_and(|e| e == "md") => {
                    broken.push(format!("{shown}:{}: `{target}`: the Markdown file was not read", link.line))
                }
                None => {} // an anchor into a non-Markdown file (a line of source, say): not checked
            }
        }
    }
    broken
}

/// Every broken link of every Markdown file under `root`.
fn check_tree(root: &Path) -> (usize, usize, Vec<String>) {
    let mut files = Vec::new();
    markdown_files(root, &mut files);
    let docs: HashMap<PathBuf, Document> = files
        .iter()
        .map(|f| {
            let text = std::fs::read_to_string(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
            (normalise(f), parse(&text))
        })
        .collect();
    let links = docs.values().map(|d| d.links.len()).sum();
    let mut broken = Vec::new();
    for f in &files {
        let key = normalise(f);
        broken.extend(broken_links(root, &key, &docs[&key], &docs));
    }
    (files.len(), links, broken)
}

#[test]
fn every_relative_link_in_the_markdown_resolves() {
    let root = normalise(Path::new(env!("CARGO_MANIFEST_DIR")));
    let (files, links, broken) = check_tree(&root);
    assert!(files >= 2, "found only {files} Markdown files under {}", root.display());
    assert!(links > 0, "found no links at all in {files} Markdown files: the parser is broken");
    assert!(broken.is_empty(), "{} broken link(s) in {files} Markdown files:\n{}", broken.len(), broken.join("\n"));
}

#[test]
fn slugs_follow_github() {
    assert_eq!(slug(&heading_text("The two commands")), "the-two-commands");
    assert_eq!(
        slug(&heading_text("`dynadog eval`: the paper's segmentation metrics")),
        "dynadog-eval-the-papers-segmentation-metrics"
    );
    assert_eq!(slug(&heading_text("glTF 2.0 scenes")), "gltf-20-scenes");
    assert_eq!(slug(&heading_text("Shards, Slurm & Kubernetes")), "shards-slurm--kubernetes");
    assert_eq!(slug(&heading_text("A [linked](x.md) *word*")), "a-linked-word");
    assert_eq!(slug(&heading_text("snake_case_name")), "snake_case_name");
}

#[test]
fn links_are_found_outside_code_only() {
    let text = [
        "# Title",
        "See [one](a.md), ![two](img/b.png \"title\") and [three](<c d.md>).",
        "Not `[code](x.md)`, but [![nested](n.png)](outer.md#title) and [ref]: r.md",
        "",
        "[def]: defined.md",
        "",
        "```",
        "[fenced](f.md)",
        "```",
        "",
        "    [indented](i.md)",
        "",
        "A [url](https://example.com/x) and [mail](mailto:a@b.c) and [here](#title).",
        "Title again",
        "===",
    ]
    .join("\n");
    let doc = parse(&text);
    let targets: Vec<&str> = doc.links.iter().map(|l| l.target.as_str()).collect();
    assert_eq!(
        targets,
        [
            "a.md",
            "img/b.png",
            "c d.md",
            "n.png",
            "outer.md#title",
            "defined.md",
            "https://example.com/x",
            "mailto:a@b.c",
            "#title"
        ]
    );
    assert_eq!(doc.links[5].line, 5);
    assert!(doc.anchors.contains("title") && doc.anchors.contains("title-again"), "{:?}", doc.anchors);
}

#[test]
fn broken_links_and_anchors_are_reported_with_their_line() {
    let dir = std::env::temp_dir().join(format!("dynadog-doc-links-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("docs/img")).unwrap();
    std::fs::write(dir.join("docs/img/a.png"), b"").unwrap();
    std::fs::write(dir.join("docs/guide.md"), "# Guide\n\n## Step one\n\n[back](../README.md#intro)\n").unwrap();
    std::fs::write(
        dir.join("README.md"),
        "# Intro\n\
         [ok](docs/guide.md#step-one) ![ok](docs/img/a.png) [ok](docs/) [ok](#intro)\n\
         [missing](docs/nope.md)\n\
         [bad anchor](docs/guide.md#step-two)\n\
         [bad local anchor](#outro) ![missing image](docs/img/b.png)\n",
    )
    .unwrap();
    let (files, _, broken) = check_tree(&dir);
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(files, 2);
    assert_eq!(
        broken,
        [
            "README.md:3: `docs/nope.md`: no such file or folder",
            "README.md:4: `docs/guide.md#step-two`: no heading with the anchor #step-two",
            "README.md:5: `#outro`: no heading with the anchor #outro",
            "README.md:5: `docs/img/b.png`: no such file or folder",
        ]
    );
}
