//! `[[frame]]`: straight members between named nodes. Members that share a node share its
//! point, and `structure-proc` joins member ends at one point into one rigid joint
//! (`structure-proc/src/model.rs`: ends within `joint_merge_tolerance_m` become one node, with
//! its rotations shared); supports are given per node. Pinned joints (rotations released between
//! the members) are not supported by `structure-proc` and are refused.
//!
//! Member `m` of frame `f` is named `<f>_<m>`; its keys are those of the frame's `member` table
//! with the entry's own keys over them (a key given in the entry replaces the frame's whole
//! value: a `section` given in an entry is the entry's section).

use std::collections::BTreeMap;

use protocol::case::Support;
use serde::Deserialize;

use super::{Made, Origin, Problem, forbid, vector};

/// A node's support: a name, or the held DOFs `[ux, uy, uz, rx, ry, rz]`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(untagged)]
pub(super) enum NodeSupport {
    /// `"fixed"`, `"pinned"` or `"free"`.
    Named(Support),
    /// Per DOF, `true` = held.
    Dofs([bool; 6]),
}

/// How the members at a node are joined.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(super) enum Joint {
    /// One node: translations and rotations shared (the default).
    Rigid,
    /// Translations shared, rotations free: not supported yet.
    Pinned,
}

/// `[[frame]]` as written.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct FrameToml {
    name: String,
    nodes: BTreeMap<String, [f64; 3]>,
    #[serde(default)]
    member: toml::Table,
    members: Vec<toml::Table>,
    #[serde(default)]
    supports: BTreeMap<String, NodeSupport>,
    #[serde(default)]
    joints: BTreeMap<String, Joint>,
}

/// One entry of `members`.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Entry {
    name: String,
    from: String,
    to: String,
    /// Its member keys (name, from and to taken out).
    keys: toml::Table,
}

/// A frame, read and checked.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct FrameSpec {
    /// The frame's name (prefix of its members' names).
    pub name: String,
    nodes: BTreeMap<String, [f64; 3]>,
    template: toml::Table,
    /// Its members.
    pub members: Vec<Entry>,
    supports: BTreeMap<String, NodeSupport>,
}

/// Member keys a frame sets itself.
const SET_BY_THE_FRAME: [(&str, &str); 6] = [
    (
        "start_m",
        "a frame member runs `from` one node `to` another",
    ),
    ("end_m", "a frame member runs `from` one node `to` another"),
    ("support_start", "supports are given per node in `supports`"),
    ("support_end", "supports are given per node in `supports`"),
    (
        "support_start_dofs",
        "supports are given per node in `supports`",
    ),
    (
        "support_end_dofs",
        "supports are given per node in `supports`",
    ),
];

impl FrameSpec {
    /// Reads and checks the table at `key` (`frame[0]`).
    pub fn read(value: toml::Value, key: &str) -> Result<FrameSpec, Vec<Problem>> {
        let raw: FrameToml = protocol::case::from_value_at(value, key).map_err(|e| vec![e])?;
        let mut p = Vec::new();
        if raw.name.is_empty() {
            p.push((
                format!("{key}.name"),
                "must not be empty (it prefixes the member names)".into(),
            ));
        }
        if raw.members.is_empty() {
            p.push((
                format!("{key}.members"),
                "a frame needs at least one member".into(),
            ));
        }
        let node_list = raw.nodes.keys().cloned().collect::<Vec<_>>().join(", ");
        let template = raw.member;
        forbid(
            &template,
            &format!("{key}.member"),
            &SET_BY_THE_FRAME,
            &mut p,
        );
        if template.contains_key("name") {
            p.push((
                format!("{key}.member.name"),
                "is not taken here: each entry of `members` names its member".into(),
            ));
        }
        let mut members = Vec::with_capacity(raw.members.len());
        for (j, mut t) in raw.members.into_iter().enumerate() {
            let at = format!("{key}.members[{j}]");
            let mut text = |field: &str, t: &mut toml::Table| -> Option<String> {
                match t.remove(field) {
                    Some(toml::Value::String(s)) => Some(s),
                    Some(other) => {
                        p.push((
                            format!("{at}.{field}"),
                            format!("must be a string, got {}", other.type_str()),
                        ));
                        None
                    }
                    None => {
                        p.push((format!("{at}.{field}"), "required key is missing".into()));
                        None
                    }
                }
            };
            let (name, from, to) = (
                text("name", &mut t),
                text("from", &mut t),
                text("to", &mut t),
            );
            forbid(&t, &at, &SET_BY_THE_FRAME, &mut p);
            let (Some(name), Some(from), Some(to)) = (name, from, to) else {
                continue;
            };
            for (field, node) in [("from", &from), ("to", &to)] {
                if !raw.nodes.contains_key(node) {
                    p.push((
                        format!("{at}.{field}"),
                        format!(
                            "names node `{node}`, but there is no {key}.nodes.{node} (the frame's \
                             nodes: {node_list})"
                        ),
                    ));
                }
            }
            if from == to {
                p.push((
                    format!("{at}.to"),
                    format!("is its `from` node `{from}` too: a member runs between two nodes"),
                ));
            }
            members.push(Entry {
                name,
                from,
                to,
                keys: t,
            });
        }
        let used = |node: &str| members.iter().any(|m| m.from == node || m.to == node);
        for (table, nodes) in [
            ("supports", raw.supports.keys().collect::<Vec<_>>()),
            ("joints", raw.joints.keys().collect::<Vec<_>>()),
        ] {
            for node in nodes {
                if !raw.nodes.contains_key(node) {
                    p.push((
                        format!("{key}.{table}.{node}"),
                        format!("there is no {key}.nodes.{node} (the frame's nodes: {node_list})"),
                    ));
                } else if !used(node) {
                    p.push((
                        format!("{key}.{table}.{node}"),
                        format!("no member of {key}.members starts or ends at node `{node}`"),
                    ));
                }
            }
        }
        for (node, joint) in &raw.joints {
            if *joint == Joint::Pinned {
                p.push((
                    format!("{key}.joints.{node}"),
                    "pinned joints are not supported yet: structure-proc joins the member ends \
                     at a node rigidly (one node, its rotations shared by every member); give \
                     \"rigid\" or leave the node out of `joints`"
                        .into(),
                ));
            }
        }
        if !p.is_empty() {
            return Err(p);
        }
        Ok(FrameSpec {
            name: raw.name,
            nodes: raw.nodes,
            template,
            members,
            supports: raw.supports,
        })
    }

    /// The members, in the order of `members`.
    pub fn expand(&self, key: &str) -> Result<Made, Vec<Problem>> {
        let mut members = Vec::with_capacity(self.members.len());
        for (j, e) in self.members.iter().enumerate() {
            let mut table = self.template.clone();
            for (k, v) in &e.keys {
                let _ = table.insert(k.clone(), v.clone());
            }
            let name = format!("{}_{}", self.name, e.name);
            let _ = table.insert("name".into(), toml::Value::String(name.clone()));
            // `read` checked that both nodes exist.
            let _ = table.insert("start_m".into(), vector(self.nodes[&e.from]));
            let _ = table.insert("end_m".into(), vector(self.nodes[&e.to]));
            for (node, end) in [(&e.from, "start"), (&e.to, "end")] {
                match self.supports.get(node) {
                    Some(NodeSupport::Named(s)) => {
                        let _ = table.insert(
                            format!("support_{end}"),
                            toml::Value::String(support_name(*s).into()),
                        );
                    }
                    Some(NodeSupport::Dofs(d)) => {
                        let _ = table.insert(
                            format!("support_{end}_dofs"),
                            toml::Value::Array(
                                d.iter().map(|b| toml::Value::Boolean(*b)).collect(),
                            ),
                        );
                    }
                    None => {}
                }
            }
            let origin = Origin::Frame {
                key: key.to_string(),
                entry: j,
                from: e.from.clone(),
                to: e.to.clone(),
                own_keys: e.keys.keys().cloned().collect(),
            };
            members.push((table, origin, name));
        }
        Ok(Made { members })
    }
}

fn support_name(s: Support) -> &'static str {
    match s {
        Support::Fixed => "fixed",
        Support::Pinned => "pinned",
        Support::Free => "free",
    }
}
