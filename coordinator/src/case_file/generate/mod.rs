//! Member generators: `[[member_array]]` (a rectangular or staggered grid of straight members)
//! and `[[frame]]` (members between named nodes, joined where they share one), expanded into
//! plain `[[member]]` tables before the case is parsed and validated. The participants receive
//! the expanded case and never see a generator; `forces.csv`, `summary.json` and the probes name
//! a generated member like a hand-written one.
//!
//! Generated members follow the hand-written ones: every `[[member_array]]` in file order, row by
//! row, then every `[[frame]]` in file order, member by member. Each remembers where it came from
//! (`Origin`), so that a problem the schema or the validation finds with a generated member is
//! reported at the generator's key that made it (`member_array[0].member.section.width_m`, not
//! `member[14].section.width_m`). The schema is documented in `docs/case-format.md`
//! (`[[member_array]]`, `[[frame]]`).

use serde::{Deserialize, Serialize};

use super::CaseError;

mod array;
mod frame;
pub mod overlap;
#[cfg(test)]
mod tests;

/// Most members a case may have, hand-written and generated together. The count is computed
/// from `rows × columns` and the frames' member lists before anything is allocated; beyond it a
/// count can only be a typing error (`structure-proc --check` refuses more than 1e5 elements,
/// two per member at the least, anyway).
pub const MAX_MEMBERS: u64 = 100_000;

/// Of a refused generated member, at most this many problems at one key are listed (the rest
/// are counted in one line).
const SAME_KEY_SHOWN: usize = 3;

/// What one generator made, for `coordinator check` and `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GeneratorRecord {
    /// `member_array` or `frame`.
    pub kind: String,
    /// Its `name`.
    pub name: String,
    /// Its key in the case (`member_array[0]`).
    pub key: String,
    /// The names of the members it made, in case order.
    pub members: Vec<String>,
}

/// Where a generated member came from.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Origin {
    /// Member (row, column) of the array at `key`.
    Array {
        /// `member_array[i]`.
        key: String,
        /// Row index.
        row: u64,
        /// Column index, plus ½ on a shifted row of a staggered array.
        column: f64,
        /// Whether a position jitter moved it.
        moved: bool,
        /// Whether a tilt jitter turned it.
        tilted: bool,
    },
    /// Entry `entry` of the frame at `key`.
    Frame {
        /// `frame[i]`.
        key: String,
        /// Index in `members`.
        entry: usize,
        /// Its start node.
        from: String,
        /// Its end node.
        to: String,
        /// Member keys its entry sets itself (the others come from the frame's `member`).
        own_keys: Vec<String>,
    },
}

impl Origin {
    /// The member and how it was placed, with the keys that place it: ``member `f_r01_c02`
    /// (member_array[0].origin_m + 1 × member_array[0].row_spacing_m + …)``.
    pub(crate) fn describe(&self, name: &str) -> String {
        format!("member `{name}` ({})", self.placement())
    }

    fn placement(&self) -> String {
        match self {
            Origin::Array {
                key,
                row,
                column,
                moved,
                tilted,
            } => {
                let mut text = format!("{key}.origin_m");
                if *row > 0 {
                    text += &format!(" + {row} × {key}.row_spacing_m");
                }
                if *column > 0.0 {
                    text += &format!(" + {column} × {key}.column_spacing_m");
                }
                text += &format!(", then {key}.axis_m");
                if *moved {
                    text += &format!(", moved by {key}.jitter.position_m");
                }
                if *tilted {
                    text += &format!(", tilted by {key}.jitter.tilt_deg");
                }
                text
            }
            Origin::Frame {
                key,
                entry,
                from,
                to,
                ..
            } => format!("{key}.members[{entry}], from {key}.nodes.{from} to {key}.nodes.{to}"),
        }
    }

    /// The generator key of member key `rest` (`section.width_m`, `start_m[1]`, `` for the
    /// whole member).
    fn key_of(&self, rest: &str) -> String {
        let (head, tail) = match rest.find(['.', '[']) {
            Some(k) => (&rest[..k], &rest[k..]),
            None => (rest, ""),
        };
        match self {
            Origin::Array { key, .. } => match head {
                "" => key.clone(),
                "name" => format!("{key}.name"),
                "start_m" => format!("{key}.origin_m"),
                "end_m" => format!("{key}.axis_m"),
                _ => format!("{key}.member.{rest}"),
            },
            Origin::Frame {
                key,
                entry,
                from,
                to,
                own_keys,
            } => match head {
                "" => format!("{key}.members[{entry}]"),
                "name" => format!("{key}.members[{entry}].name"),
                "start_m" => format!("{key}.nodes.{from}"),
                "end_m" => format!("{key}.nodes.{to}"),
                "support_start" | "support_start_dofs" => format!("{key}.supports.{from}"),
                "support_end" | "support_end_dofs" => format!("{key}.supports.{to}"),
                _ if own_keys.iter().any(|k| k == head) => {
                    format!("{key}.members[{entry}].{head}{tail}")
                }
                _ => format!("{key}.member.{head}{tail}"),
            },
        }
    }
}

/// The generated members of a case and where each came from.
#[derive(Debug, Clone, Default)]
pub struct Generated {
    /// What each generator made, in case order.
    pub records: Vec<GeneratorRecord>,
    /// Index of the first generated member (the hand-written ones come first).
    first: usize,
    /// Origin of member `first + k`.
    origins: Vec<Origin>,
    /// Names of the generated members, as `origins`.
    names: Vec<String>,
}

impl Generated {
    /// The origin and name of member `index`, if it was generated.
    pub(crate) fn origin(&self, index: usize) -> Option<(&Origin, &str)> {
        let k = index.checked_sub(self.first)?;
        Some((self.origins.get(k)?, self.names.get(k)?.as_str()))
    }

    /// Whether any member was generated.
    pub fn is_empty(&self) -> bool {
        self.origins.is_empty()
    }

    /// Index of the first generated member.
    pub(crate) fn first(&self) -> usize {
        self.first
    }

    /// The problems of `errors` with the keys of generated members (`member[14].section`)
    /// moved to the generator's key that made them, the member named in the reason; of many
    /// members with a problem at one generator key, the first few are kept and the rest
    /// counted.
    pub fn remap(&self, errors: Vec<CaseError>) -> Vec<CaseError> {
        if self.is_empty() {
            return errors;
        }
        let mut out: Vec<CaseError> = Vec::new();
        let mut hidden: Vec<(String, String, usize)> = Vec::new();
        for mut e in errors {
            let Some((index, rest)) = member_key(&e.key) else {
                e.reason += &self.hint(&e.reason);
                out.push(e);
                continue;
            };
            let Some((origin, name)) = self.origin(index) else {
                out.push(e);
                continue;
            };
            let missing = e.reason == "required key is missing";
            let key = origin.key_of(rest);
            let shown = out.iter().filter(|o| o.key == key).count();
            if shown >= SAME_KEY_SHOWN {
                match hidden.iter_mut().find(|h| h.1 == key) {
                    Some(h) => h.2 += 1,
                    None => hidden.push((e.file.clone(), key, 1)),
                }
                continue;
            }
            let mut reason = e.reason;
            if missing {
                reason = match origin {
                    Origin::Array { key: g, .. } => {
                        format!("required key is missing from the template {g}.member")
                    }
                    Origin::Frame { key: g, entry, .. } => format!(
                        "required key is missing: give {g}.member.{rest} (every member of the \
                         frame) or {g}.members[{entry}].{rest}"
                    ),
                };
            }
            let reason = format!("{reason} [generated: {}]", origin.describe(name));
            out.push(CaseError {
                file: e.file,
                key,
                reason,
            });
        }
        for (file, key, n) in hidden {
            out.push(CaseError {
                file,
                key,
                reason: format!(
                    "and {n} more generated member{} with a problem at this key",
                    if n == 1 { "" } else { "s" }
                ),
            });
        }
        out
    }
}

impl Generated {
    /// For a reference to a missing member (``no [[member]] named `forest_r05_c00` ``) whose
    /// name a generator's prefix starts, what that generator makes.
    fn hint(&self, reason: &str) -> String {
        let Some(missing) = reason
            .strip_prefix("no [[member]] named `")
            .and_then(|r| r.split('`').next())
        else {
            return String::new();
        };
        let Some(r) = self
            .records
            .iter()
            .find(|r| missing.starts_with(&format!("{}_", r.name)))
        else {
            return String::new();
        };
        let made = match r.members.as_slice() {
            [] => String::new(),
            [one] => one.clone(),
            [first, .., last] if r.kind == "member_array" => format!("{first} … {last}"),
            all => all.join(", "),
        };
        let entries = if r.kind == "frame" {
            format!(" ({}.members has no entry for it)", r.key)
        } else {
            String::new()
        };
        format!(" ({} `{}` makes {made}{entries})", r.key, r.name)
    }
}

/// `member[14].section.width_m` → (14, `section.width_m`); `member[3]` → (3, ``).
fn member_key(key: &str) -> Option<(usize, &str)> {
    let rest = key.strip_prefix("member[")?;
    let (index, rest) = rest.split_once(']')?;
    let index = index.parse().ok()?;
    Some((index, rest.strip_prefix('.').unwrap_or(rest)))
}

/// One generator's members before they join the case: each member's table, its origin and name.
struct Made {
    members: Vec<(toml::Table, Origin, String)>,
}

/// The generators of a case, parsed, with their counts, before any member is built.
enum Spec {
    Array(array::ArraySpec),
    Frame(frame::FrameSpec),
}

impl Spec {
    fn count(&self) -> u64 {
        match self {
            Spec::Array(a) => a.count(),
            Spec::Frame(f) => f.members.len() as u64,
        }
    }

    fn record(&self, key: &str, members: Vec<String>) -> GeneratorRecord {
        let (kind, name) = match self {
            Spec::Array(a) => ("member_array", a.name.clone()),
            Spec::Frame(f) => ("frame", f.name.clone()),
        };
        GeneratorRecord {
            kind: kind.into(),
            name,
            key: key.into(),
            members,
        }
    }
}

/// A problem found while expanding: (key, reason).
type Problem = (String, String);

/// Expands `[[member_array]]` and `[[frame]]` of `table` into `[[member]]` entries (after the
/// hand-written ones) and removes the generator tables. Nothing is built before every generator
/// has been read and the total count checked against [`MAX_MEMBERS`].
pub fn expand(table: &mut toml::Table, file: &str) -> Result<Generated, Vec<CaseError>> {
    let to_errors = |problems: Vec<Problem>| -> Vec<CaseError> {
        problems
            .into_iter()
            .map(|(key, reason)| CaseError {
                file: file.to_string(),
                key,
                reason,
            })
            .collect()
    };
    let arrays = table.remove("member_array");
    let frames = table.remove("frame");
    if arrays.is_none() && frames.is_none() {
        return Ok(Generated::default());
    }
    let mut problems = Vec::new();
    let mut specs: Vec<(String, Spec)> = Vec::new();
    for (section, value) in [("member_array", arrays), ("frame", frames)] {
        let Some(value) = value else { continue };
        let toml::Value::Array(items) = value else {
            problems.push((
                section.to_string(),
                format!("must be an array of tables ([[{section}]])"),
            ));
            continue;
        };
        for (i, item) in items.into_iter().enumerate() {
            let key = format!("{section}[{i}]");
            let parsed = if section == "member_array" {
                array::ArraySpec::read(item, &key).map(Spec::Array)
            } else {
                frame::FrameSpec::read(item, &key).map(Spec::Frame)
            };
            match parsed {
                Ok(spec) => specs.push((key, spec)),
                Err(mut p) => problems.append(&mut p),
            }
        }
    }
    if !problems.is_empty() {
        return Err(to_errors(problems));
    }
    let written = match table.get("member") {
        Some(toml::Value::Array(a)) => a.len() as u64,
        _ => 0,
    };
    let mut total = written;
    for (key, spec) in &specs {
        total = total.saturating_add(spec.count());
        if total > MAX_MEMBERS {
            let (what, how) = match spec {
                Spec::Array(a) => a.count_keys(key),
                Spec::Frame(_) => (format!("{key}.members"), format!("{key}.members")),
            };
            return Err(to_errors(vec![(
                what,
                format!(
                    "the case would have {} members or more ({} from {how}), more than the \
                     limit of {MAX_MEMBERS}",
                    limits_num(total),
                    limits_num(spec.count())
                ),
            )]));
        }
    }
    let mut generated = Generated {
        first: written as usize,
        ..Generated::default()
    };
    let mut new_members = Vec::with_capacity((total - written) as usize);
    for (key, spec) in &specs {
        let made = match spec {
            Spec::Array(a) => a.expand(key),
            Spec::Frame(f) => f.expand(key),
        };
        let made = match made {
            Ok(m) => m,
            Err(mut p) => {
                problems.append(&mut p);
                continue;
            }
        };
        let names: Vec<String> = made.members.iter().map(|m| m.2.clone()).collect();
        generated.records.push(spec.record(key, names));
        for (member, origin, name) in made.members {
            new_members.push(toml::Value::Table(member));
            generated.origins.push(origin);
            generated.names.push(name);
        }
    }
    if !problems.is_empty() {
        return Err(to_errors(problems));
    }
    // A `member` that is not an array is left as it is: the typed parse names it.
    if let toml::Value::Array(members) = table
        .entry("member")
        .or_insert_with(|| toml::Value::Array(Vec::new()))
    {
        members.extend(new_members);
    }
    Ok(generated)
}

fn limits_num(v: u64) -> String {
    if v >= 1_000_000 {
        format!("{:e}", v as f64)
    } else {
        v.to_string()
    }
}

/// `[x, y, z]` as a TOML array.
fn vector(v: [f64; 3]) -> toml::Value {
    toml::Value::Array(v.iter().map(|x| toml::Value::Float(*x)).collect())
}

/// Keys a generator sets itself and a member template must not: (key, what sets it).
fn forbid(template: &toml::Table, key: &str, keys: &[(&str, &str)], problems: &mut Vec<Problem>) {
    for (k, why) in keys {
        if template.contains_key(*k) {
            problems.push((format!("{key}.{k}"), format!("is not taken here: {why}")));
        }
    }
}
