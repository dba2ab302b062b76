//! The configuration printed as TOML with each key's documentation above it
//! (`runtime --print-config`). The comments are the doc comments of the configuration's
//! fields, read from `config.rs`'s own source, so they cannot drift from the code.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use crate::config::Config;

/// The source the comments come from.
const SOURCE: &str = include_str!("config.rs");

/// Per struct of `config.rs`, its fields' doc comments (one line each, joined).
fn field_docs() -> BTreeMap<&'static str, BTreeMap<&'static str, String>> {
    let mut out: BTreeMap<&str, BTreeMap<&str, String>> = BTreeMap::new();
    let (mut current, mut doc) = (None, Vec::new());
    for line in SOURCE.lines() {
        let t = line.trim();
        if let Some(rest) = line.strip_prefix("pub struct ") {
            current = rest.split([' ', '{', '<']).next();
            doc.clear();
        } else if line.starts_with('}') {
            current = None;
        } else if let Some(d) = t.strip_prefix("///") {
            doc.push(d.trim());
        } else if let (Some(s), Some(field)) = (current, t.strip_prefix("pub ").and_then(|f| f.split(':').next())) {
            out.entry(s).or_default().insert(field, doc.join(" "));
            doc.clear();
        } else if !t.starts_with("#[") {
            doc.clear();
        }
    }
    out
}

/// `text`'s words wrapped at 88 columns as `# ` comment lines.
fn comment(text: &str, out: &mut String) {
    let mut line = String::from("#");
    for w in text.split_whitespace() {
        if line.len() + 1 + w.len() > 88 && line.len() > 1 {
            let _ = writeln!(out, "{line}");
            line = String::from("#");
        }
        line.push(' ');
        line.push_str(w);
    }
    let _ = writeln!(out, "{line}");
}

impl Config {
    /// This configuration as TOML, each key with its documentation as a comment above
    /// it; a key without one is named in the error (a field added without a doc).
    pub fn commented_toml(&self) -> Result<String, String> {
        let text = toml::to_string_pretty(self).map_err(|e| e.to_string())?;
        let docs = field_docs();
        let top = &docs["Config"];
        // Sections by the type of Config's field of that name.
        let section_type: BTreeMap<&str, &str> = SOURCE
            .split("pub struct Config {")
            .nth(1)
            .and_then(|s| s.split("\n}").next())
            .map(|body| {
                body.lines()
                    .filter_map(|l| l.trim().strip_prefix("pub "))
                    .filter_map(|l| l.split_once(':'))
                    .map(|(k, v)| (k, v.trim().trim_end_matches(',')))
                    .collect()
            })
            .unwrap_or_default();
        let mut out = String::new();
        let mut fields = top;
        let mut missing = Vec::new();
        for line in text.lines() {
            if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
                if let Some(d) = top.get(name) {
                    let _ = writeln!(out);
                    comment(d, &mut out);
                }
                fields = section_type.get(name).and_then(|t| docs.get(t)).unwrap_or(top);
                let _ = writeln!(out, "{line}");
                continue;
            }
            if !line.starts_with(' ')
                && let Some((key, _)) = line.split_once(" = ")
            {
                match fields.get(key) {
                    Some(d) if !d.is_empty() => comment(d, &mut out),
                    _ => missing.push(key.to_string()),
                }
            }
            if !line.is_empty() {
                let _ = writeln!(out, "{line}");
            }
        }
        if missing.is_empty() { Ok(out) } else { Err(format!("keys without a doc comment: {}", missing.join(", "))) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_printed_has_its_fields_doc_and_the_text_reads_back_the_same() {
        let c = Config::default();
        let text = c.commented_toml().expect("every key documented");
        assert!(text.contains("# The model artifact"), "{text}");
        assert!(text.contains("\n[limits]\n"));
        let back = Config::parse(&text, std::path::Path::new("printed")).unwrap();
        assert_eq!(back, c);
        let keys = text.lines().filter(|l| !l.starts_with([' ', '#', '[']) && l.contains(" = ")).count();
        let comments = text.lines().filter(|l| l.starts_with('#')).count();
        assert!(comments >= keys, "{comments} comment lines for {keys} keys");
    }
}
