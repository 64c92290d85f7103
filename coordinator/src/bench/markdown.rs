//! Marked sections of the project's markdown files (`<!-- NAME:begin -->` … `<!-- NAME:end -->`),
//! rewritten by the benchmark harnesses so that the documented numbers are the measured ones.

use std::path::Path;

/// Replaces the body of the section `name` in `doc` with `body`; a missing section is appended
/// at the end under a `## heading`. The file is written through a temporary file and a rename,
/// so an interrupted write never leaves it half written.
pub fn replace_section(doc: &Path, name: &str, heading: &str, body: &str) -> Result<(), String> {
    let begin = format!("<!-- {name}:begin -->");
    let end = format!("<!-- {name}:end -->");
    let text = match std::fs::read_to_string(doc) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
        Err(e) => return Err(format!("{}: {e}", doc.display())),
    };
    let section = format!("{begin}\n{body}{end}");
    let new = match (text.find(&begin), text.find(&end)) {
        (Some(a), Some(b)) if a < b => {
            format!("{}{section}{}", &text[..a], &text[b + end.len()..])
        }
        (None, None) => {
            let sep = if text.is_empty() || text.ends_with("\n\n") {
                ""
            } else if text.ends_with('\n') {
                "\n"
            } else {
                "\n\n"
            };
            format!("{text}{sep}## {heading}\n\n{section}\n")
        }
        _ => {
            return Err(format!(
                "{}: the markers of `{name}` are incomplete or out of order",
                doc.display()
            ));
        }
    };
    let tmp = doc.with_extension("md.tmp");
    std::fs::write(&tmp, new)
        .and_then(|()| std::fs::rename(&tmp, doc))
        .map_err(|e| format!("writing {}: {e}", doc.display()))
}

/// The body of the section `name` in `doc` (between its markers), if the file and the
/// section exist.
pub fn read_section(doc: &Path, name: &str) -> Option<String> {
    let text = std::fs::read_to_string(doc).ok()?;
    let begin = format!("<!-- {name}:begin -->\n");
    let end = format!("<!-- {name}:end -->");
    let a = text.find(&begin)? + begin.len();
    let b = text[a..].find(&end)? + a;
    Some(text[a..b].to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_or_appends_a_section() {
        let dir = std::env::temp_dir().join(format!("cosim-md-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let doc = dir.join("doc.md");
        std::fs::write(&doc, "# T\n\ntext\n").unwrap();
        replace_section(&doc, "s", "Section", "one\n").unwrap();
        let t = std::fs::read_to_string(&doc).unwrap();
        assert_eq!(
            t,
            "# T\n\ntext\n\n## Section\n\n<!-- s:begin -->\none\n<!-- s:end -->\n"
        );
        replace_section(&doc, "s", "Section", "two\n").unwrap();
        let t = std::fs::read_to_string(&doc).unwrap();
        assert!(t.contains("<!-- s:begin -->\ntwo\n<!-- s:end -->") && !t.contains("one"));
        std::fs::write(&doc, "<!-- s:end --> <!-- s:begin -->").unwrap();
        assert!(
            replace_section(&doc, "s", "S", "x")
                .unwrap_err()
                .contains("out of order")
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
