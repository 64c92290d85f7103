//! Loading a case file: TOML syntax, `--set` overrides, typed parsing; every error names the
//! file, the key and the reason.

use std::path::{Path, PathBuf};

use protocol::case::Case;

pub mod generate;
mod syntax;

pub use generate::{Generated, GeneratorRecord};

/// One problem with a case: ``<file>: key `<key>`: <reason>``.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CaseError {
    /// The case file.
    pub file: String,
    /// Dotted key path (empty for whole-file problems).
    pub key: String,
    /// What is wrong.
    pub reason: String,
}

impl std::fmt::Display for CaseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.key.is_empty() {
            write!(f, "{}: {}", self.file, self.reason)
        } else {
            write!(f, "{}: key `{}`: {}", self.file, self.key, self.reason)
        }
    }
}

/// A case read from disk, overrides applied.
#[derive(Debug, Clone)]
pub struct LoadedCase {
    /// The case file.
    pub path: PathBuf,
    /// Its folder (relative paths in the case are relative to it).
    pub dir: PathBuf,
    /// The typed case.
    pub case: Case,
    /// The merged case as TOML text (what the participants receive).
    pub merged_toml: String,
    /// The merged case as a table (for the summary).
    pub merged: toml::Table,
    /// The `--set` overrides as given.
    pub overrides: Vec<String>,
    /// The members that `[[member_array]]` and `[[frame]]` made (they are in `case`, `merged`
    /// and `merged_toml` as `[[member]]` tables).
    pub generated: Generated,
}

/// Reads, overrides and parses a case file.
pub fn load(path: &Path, overrides: &[String]) -> Result<LoadedCase, Vec<CaseError>> {
    parse(path, &read_text(path)?, overrides)
}

/// The text of a case file, or the error naming the file.
pub fn read_text(path: &Path) -> Result<String, Vec<CaseError>> {
    std::fs::read_to_string(path).map_err(|e| {
        vec![CaseError {
            file: path.display().to_string(),
            key: String::new(),
            reason: format!("cannot read: {e}"),
        }]
    })
}

/// Overrides and parses the text of the case file at `path` (which gives the error messages their
/// file and the case its folder; it is not read).
pub fn parse(path: &Path, text: &str, overrides: &[String]) -> Result<LoadedCase, Vec<CaseError>> {
    let file = path.display().to_string();
    let err = |key: &str, reason: String| {
        vec![CaseError {
            file: file.clone(),
            key: key.to_string(),
            reason,
        }]
    };
    let mut table: toml::Table = toml::from_str(text).map_err(|e| {
        let (key, reason) = syntax::describe(text, &e);
        err(&key, reason)
    })?;
    // Overrides of `member.…` apply after the generators have been expanded, so that they can
    // name a generated member (`--set member.forest_r03_c07.drag_width_m=0.01`); the others
    // before, so that they can change a generator (`--set member_array.forest.rows=5`).
    let (mut late, mut early): (Vec<&String>, Vec<&String>) = overrides
        .iter()
        .partition(|o| o.trim_start().starts_with("member."));
    let generators = ["member_array", "frame"];
    if !generators.iter().any(|g| table.contains_key(*g)) {
        // no generator: one pass, in the order given
        early = overrides.iter().collect();
        late.clear();
    }
    apply_overrides(&mut table, &early, &file)?;
    finite_floats(&table, &file)?;
    let generated = generate::expand(&mut table, &file)?;
    if !late.is_empty() {
        apply_overrides(&mut table, &late, &file)?;
        finite_floats(&table, &file)?;
    }
    let case = Case::from_table(table.clone()).map_err(|e| {
        let message = e.to_string();
        let errors = match message
            .strip_prefix("key `")
            .and_then(|r| r.split_once("`: "))
        {
            Some((key, reason)) => err(key, reason.to_string()),
            None => err("", message),
        };
        generated.remap(errors)
    })?;
    let merged_toml = toml::to_string(&table).map_err(|e| err("", format!("re-encoding: {e}")))?;
    let dir = path
        .parent()
        .map(Path::to_path_buf)
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or_else(|| PathBuf::from("."));
    Ok(LoadedCase {
        path: path.to_path_buf(),
        dir,
        case,
        merged_toml,
        merged: table,
        overrides: overrides.to_vec(),
        generated,
    })
}

/// Applies `--set` overrides; every one that fails is an error.
fn apply_overrides(
    table: &mut toml::Table,
    overrides: &[&String],
    file: &str,
) -> Result<(), Vec<CaseError>> {
    let mut errors = Vec::new();
    for item in overrides {
        if let Err((key, reason)) = apply_override(table, item) {
            errors.push(CaseError {
                file: file.to_string(),
                key,
                reason: format!("in --set {item}: {reason}"),
            });
        }
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors)
    }
}

/// Every non-finite float, not only the first the typed parse would refuse.
fn finite_floats(table: &toml::Table, file: &str) -> Result<(), Vec<CaseError>> {
    let errors: Vec<CaseError> = protocol::case::non_finite_floats(table)
        .into_iter()
        .map(|(key, value)| CaseError {
            file: file.to_string(),
            key,
            reason: format!("must be a finite number, got {value}"),
        })
        .collect();
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors)
    }
}

/// Applies `dotted.key=value`. The value is read as a TOML value (`1e-3`, `true`, `[1, 0, 0]`,
/// `"text"`); anything that is not valid TOML is taken as a plain string. Path segments index
/// tables by key, arrays of tables by position (`member.0`) or by their `name` (`member.prism`).
/// Missing table keys are created (the typed parse then rejects unknown ones).
fn apply_override(table: &mut toml::Table, item: &str) -> Result<(), (String, String)> {
    let (key, raw) = item
        .split_once('=')
        .ok_or_else(|| (item.to_string(), "expected dotted.key=value".to_string()))?;
    let key = key.trim();
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err((key.to_string(), "empty key segment".into()));
    }
    let mut root = toml::Value::Table(std::mem::take(table));
    let result = set_path(&mut root, &parts, parse_value(raw.trim()));
    if let toml::Value::Table(t) = root {
        *table = t;
    }
    result.map_err(|reason| (key.to_string(), reason))
}

/// Sets `parts` below `node` to `new`, creating missing tables.
fn set_path(node: &mut toml::Value, parts: &[&str], new: toml::Value) -> Result<(), String> {
    let Some((head, rest)) = parts.split_first() else {
        return Err("empty key".into());
    };
    match node {
        toml::Value::Table(t) => {
            if rest.is_empty() {
                let _ = t.insert((*head).to_string(), new);
                return Ok(());
            }
            let child = t
                .entry((*head).to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            set_path(child, rest, new)
        }
        toml::Value::Array(items) => {
            let found = match head.parse::<usize>() {
                Ok(index) => items.get_mut(index),
                Err(_) => items
                    .iter_mut()
                    .find(|v| v.get("name").and_then(toml::Value::as_str) == Some(*head)),
            };
            let Some(entry) = found else {
                return Err(format!(
                    "the array has no entry `{head}` (by position or name)"
                ));
            };
            if rest.is_empty() {
                return Err("cannot replace a whole array entry; name a key inside it".into());
            }
            set_path(entry, rest, new)
        }
        _ => Err(format!("cannot set `{head}`: its parent is not a table")),
    }
}

fn parse_value(raw: &str) -> toml::Value {
    let doc = format!("v = {raw}");
    match toml::from_str::<toml::Table>(&doc) {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or(toml::Value::String(raw.to_string())),
        Err(_) => toml::Value::String(raw.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A structure-only case: one wooden prism in the tank.
    fn case() -> String {
        use protocol::case_fixture::{WOOD, run_and_tank, wood_member};
        run_and_tank("[1, 1, 1]")
            + WOOD
            + &wood_member("prism", "[0.5, 0.5, 0.0]", "[0.5, 0.5, 0.3]", (0.05, 0.05))
    }

    fn write(text: &str) -> (tempdir::Dir, PathBuf) {
        let dir = tempdir::Dir::new();
        let path = dir.path().join("case.toml");
        std::fs::write(&path, text).unwrap();
        (dir, path)
    }

    mod tempdir {
        /// A scratch folder removed on drop (tests only).
        pub struct Dir(std::path::PathBuf);
        impl Dir {
            pub fn new() -> Dir {
                let p = std::env::temp_dir().join(format!(
                    "cosim-case-test-{}-{:?}",
                    std::process::id(),
                    std::thread::current().id()
                ));
                let _ = std::fs::create_dir_all(&p);
                Dir(p)
            }
            pub fn path(&self) -> &std::path::Path {
                &self.0
            }
        }
        impl Drop for Dir {
            fn drop(&mut self) {
                let _ = std::fs::remove_dir_all(&self.0);
            }
        }
    }

    #[test]
    fn overrides_reach_scalars_arrays_and_named_entries() {
        let (_d, path) = write(&case());
        let set = [
            "run.dt_s=5e-4".to_string(),
            "member.prism.drag_width_m=0.001".to_string(),
            "member.0.asi_members=8".to_string(),
            "coupling.upstream_direction=[0, -1, 0]".to_string(),
        ];
        let loaded = load(&path, &set).unwrap();
        assert_eq!(loaded.case.run.dt_s, 5e-4);
        assert_eq!(loaded.case.members[0].drag_width_m, Some(0.001));
        assert_eq!(loaded.case.members[0].asi_members, Some(8));
        assert_eq!(loaded.case.coupling.upstream_direction, [0.0, -1.0, 0.0]);
        let again = Case::parse(&loaded.merged_toml).unwrap();
        assert_eq!(again, loaded.case);
    }

    #[test]
    fn bad_overrides_name_the_key() {
        let (_d, path) = write(&case());
        let e = load(&path, &["run.dt_s".to_string()]).unwrap_err();
        assert!(e[0].to_string().contains("dotted.key=value"), "{}", e[0]);
        let e = load(&path, &["member.beam.asi_members=2".to_string()]).unwrap_err();
        assert!(e[0].to_string().contains("no entry `beam`"), "{}", e[0]);
        let e = load(&path, &["run.dt_s=fast".to_string()]).unwrap_err();
        assert_eq!(e[0].key, "run.dt_s", "{}", e[0]);
    }

    #[test]
    fn syntax_errors_give_the_line() {
        let (_d, path) = write("[run]\ndt_s = 1e-3\nend_time_s = = 2\n");
        let e = load(&path, &[]).unwrap_err();
        assert!(e[0].reason.starts_with("line 3"), "{}", e[0]);
        assert_eq!(e[0].key, "run.end_time_s", "{}", e[0]);
        let (_d, path) = write(&(case() + "[run]\ndt_s = 1e-3\n"));
        let e = load(&path, &[]).unwrap_err();
        assert_eq!(e[0].key, "run", "{}", e[0]);
        assert!(e[0].reason.contains("duplicate table `[run]`"), "{}", e[0]);
    }

    #[test]
    fn every_non_finite_float_is_named() {
        let (_d, path) = write(&case());
        let set = [
            "run.end_time_s=inf".to_string(),
            "member.prism.start_m=[0.5, nan, 0.0]".to_string(),
        ];
        let e = load(&path, &set).unwrap_err();
        let mut keys: Vec<&str> = e.iter().map(|e| e.key.as_str()).collect();
        keys.sort();
        assert_eq!(keys, ["member[0].start_m[1]", "run.end_time_s"], "{e:?}");
        assert!(e.iter().all(|e| e.reason.contains("finite")), "{e:?}");
    }
}
