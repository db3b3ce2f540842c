//! The line of a key in a TOML file, so that a value refused after parsing (out of range, an
//! unknown name) is reported where it is set, as parse errors are.

/// The 1-based line of `text` where the value of the key at `path` (table names, then the
/// key: `["camera", "fov"]`) starts, if the text sets it.
pub fn key_line<S: AsRef<str>>(text: &str, path: &[S]) -> Option<u32> {
    let doc = toml::de::DeTable::parse(text).ok()?;
    let mut table = doc.get_ref();
    let mut start = None;
    for (i, part) in path.iter().enumerate() {
        let (_, value) = table.iter().find(|(k, _)| k.get_ref().as_ref() == part.as_ref())?;
        start = Some(value.span().start);
        if i + 1 < path.len() {
            let toml::de::DeValue::Table(t) = value.get_ref() else { return None };
            table = t;
        }
    }
    let start = start?.min(text.len());
    Some(text[..start].matches('\n').count() as u32 + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_keys_in_tables_dotted_keys_and_inline_tables() {
        let text = "width = 0\n\n[ground]\nalbedo = 2.0\n\n[parts.map]\ntail = [\"a\"]\n";
        assert_eq!(key_line(text, &["width"]), Some(1));
        assert_eq!(key_line(text, &["ground", "albedo"]), Some(4));
        assert_eq!(key_line(text, &["parts", "map", "tail"]), Some(7));
        assert_eq!(key_line(text, &["ground", "shadow_catcher"]), None);
        assert_eq!(key_line(text, &["width", "x"]), None);
        assert_eq!(key_line("camera.fov = 300.0\n", &["camera", "fov"]), Some(1));
        assert_eq!(key_line("a = 1\nb = { c = 2 }\n", &["b", "c"]), Some(2));
        assert_eq!(key_line("not toml [", &["a"]), None);
    }
}
