//! Which key a TOML syntax error is about. The `toml` crate reports a message and the byte span
//! of the offending token (for a duplicate table, its last name segment); this reads the text up
//! to that line to give the full dotted key, with array-of-tables entries by position
//! (`member[1].section`), as every other case error does.

use std::collections::HashMap;

/// One syntax error: the key it is about (empty if none can be told) and the reason, with the
/// line number.
pub(crate) fn describe(text: &str, error: &toml::de::Error) -> (String, String) {
    let message = error.message().trim();
    let Some(span) = error.span() else {
        return (String::new(), format!("invalid TOML: {message}"));
    };
    let offset = floor_char_boundary(text, span.start.min(text.len()));
    let line_no = text[..offset].matches('\n').count() + 1;
    let Some(at) = key_at(text, line_no) else {
        return (
            String::new(),
            format!("line {line_no}: invalid TOML: {message}"),
        );
    };
    let reason = match (message, at.header) {
        ("duplicate key", true) => format!(
            "line {line_no}: duplicate table `[{}]`: defined earlier in the file",
            at.written
        ),
        ("duplicate key", false) => format!(
            "line {line_no}: duplicate key `{}`: set earlier in the same table",
            at.written
        ),
        (m, _) => format!("line {line_no}: invalid TOML: {m}"),
    };
    (at.key, reason)
}

fn floor_char_boundary(text: &str, mut i: usize) -> usize {
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// The key a line is about.
struct KeyAt {
    /// Full dotted path.
    key: String,
    /// The key as written on the line (a header's name, or the dotted key before `=`).
    written: String,
    /// Whether the line is a table header.
    header: bool,
}

/// The dotted segments of a key as written (`a."b.c" . d` -> a, b.c, d).
fn segments(written: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut current = String::new();
    let mut quote: Option<char> = None;
    for c in written.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), c) => current.push(c),
            (None, '"' | '\'') => quote = Some(c),
            (None, '.') => out.push(std::mem::take(&mut current).trim().to_string()),
            (None, c) => current.push(c),
        }
    }
    out.push(current.trim().to_string());
    out
}

/// The part of `line` before the first `=` outside quotes, if there is one.
fn before_equals(line: &str) -> Option<&str> {
    let mut quote: Option<char> = None;
    for (i, c) in line.char_indices() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '=') => return Some(&line[..i]),
            (None, '#') => return None,
            _ => {}
        }
    }
    None
}

/// Change of bracket depth over `text`, outside strings and comments.
fn depth_change(text: &str) -> i64 {
    let mut depth = 0;
    let mut quote: Option<char> = None;
    for c in text.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, '#') => break,
            _ => {}
        }
    }
    depth
}

/// The key that line `line_no` (1-based) of `text` is about: the table header's path, the
/// key set on the line, or the key whose multi-line value the line continues.
fn key_at(text: &str, line_no: usize) -> Option<KeyAt> {
    // Entries seen per array-of-tables path (without indices), and the current header.
    let mut entries: HashMap<String, usize> = HashMap::new();
    let mut table: Vec<String> = Vec::new();
    // The key of a multi-line value being read, and the bracket depth still open.
    let mut open: Option<(KeyAt, i64)> = None;
    for (n, line) in text.lines().enumerate() {
        let this = n + 1 == line_no;
        let trimmed = line.trim();
        if let Some((at, depth)) = open.take() {
            let depth = depth + depth_change(trimmed);
            if this {
                return Some(at);
            }
            if depth > 0 {
                open = Some((at, depth));
            }
            continue;
        }
        if trimmed.starts_with('[') {
            let array = trimmed.starts_with("[[");
            let inner = trimmed.trim_start_matches('[');
            let inner = inner.split(']').next().unwrap_or(inner);
            let names = segments(inner);
            let path = indexed(&names, &entries);
            if this {
                return Some(KeyAt {
                    key: join(&path),
                    written: inner.trim().to_string(),
                    header: true,
                });
            }
            if array {
                *entries.entry(names.join(".")).or_insert(0) += 1;
            }
            table = indexed(&names, &entries);
            continue;
        }
        let Some(written) = before_equals(trimmed) else {
            if this {
                let word = trimmed.split_whitespace().next().unwrap_or("");
                let mut path = table.clone();
                path.extend(segments(word));
                return Some(KeyAt {
                    key: join(&path),
                    written: word.to_string(),
                    header: false,
                });
            }
            continue;
        };
        let mut path = table.clone();
        path.extend(segments(written));
        let at = KeyAt {
            key: join(&path),
            written: written.trim().to_string(),
            header: false,
        };
        if this {
            return Some(at);
        }
        let depth = depth_change(&trimmed[written.len()..]);
        if depth > 0 {
            open = Some((at, depth));
        }
    }
    None
}

/// Header segments with each array-of-tables prefix given its current entry (`member[2]`).
fn indexed(names: &[String], entries: &HashMap<String, usize>) -> Vec<String> {
    let mut out = Vec::new();
    for k in 0..names.len() {
        let prefix = names[..=k].join(".");
        match entries.get(&prefix) {
            Some(count) if *count > 0 => out.push(format!("{}[{}]", names[k], count - 1)),
            _ => out.push(names[k].clone()),
        }
    }
    out
}

fn join(path: &[String]) -> String {
    path.iter()
        .filter(|s| !s.is_empty())
        .cloned()
        .collect::<Vec<_>>()
        .join(".")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn first_error(text: &str) -> (String, String) {
        let e = toml::from_str::<toml::Table>(text).unwrap_err();
        describe(text, &e)
    }

    #[test]
    fn syntax_errors_name_their_key_or_table() {
        let cases = [
            (
                "[run]\ndt_s = 1\n[tank]\nx = 1\n[run]\ny = 2\n",
                "run",
                "line 5: duplicate table `[run]`",
            ),
            (
                "[run]\ndt_s = 1\ndt_s = 2\n",
                "run.dt_s",
                "line 3: duplicate key `dt_s`",
            ),
            (
                "[[member]]\nname = 'a'\n[[member]]\nname = 'b'\nname = 'c'\n",
                "member[1].name",
                "line 5",
            ),
            (
                "[[member]]\nname = 'a'\n[member.section]\nw = 1\n[member.section]\n",
                "member[0].section",
                "line 5",
            ),
            (
                "[run]\nend_time_s = = 2\n",
                "run.end_time_s",
                "line 2: invalid TOML",
            ),
            (
                "[fluid]\nd = 1\n[[fluid.water]]\nmin_m = [1,\n  2,, 3]\n",
                "fluid.water[0].min_m",
                "line 5",
            ),
            ("[run]\ndt_s = 1e400\n", "run.dt_s", "line 2"),
            ("[run\ndt_s = 1\n", "run", "line 1"),
        ];
        for (text, key, reason) in cases {
            let (k, r) = first_error(text);
            assert_eq!(k, key, "{text:?}: {r}");
            assert!(r.starts_with(reason), "{text:?}: {r}");
        }
    }
}
