//! `[[probe]]`: the columns of `probes.csv`.
//!
//! A probe table holds `name`, `kind` and the keys of that kind. serde cannot refuse unknown keys
//! of an internally tagged enum whose variants have different fields (a unit variant takes any
//! key), so a probe is read by hand: the kind is looked up first, then every key of the table
//! must be one of that kind's, and each value is read on its own, so that an error names the key
//! (`key `position_m`: …`, which [`super::Case::from_table`] joins to `probe[2].position_m`).

use serde::Deserialize;
use serde::de::DeserializeOwned;

/// Vector component selector for probes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Component {
    /// x.
    X,
    /// y.
    Y,
    /// z.
    Z,
    /// Euclidean norm.
    Magnitude,
}

impl Component {
    /// Picks the component of a vector.
    pub fn of(self, v: [f64; 3]) -> f64 {
        match self {
            Component::X => v[0],
            Component::Y => v[1],
            Component::Z => v[2],
            Component::Magnitude => (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(),
        }
    }
}

/// `[[probe]]`: one column of `probes.csv`: `name`, `kind` and the kind's own keys.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "toml::Table")]
pub struct Probe {
    /// Column name.
    pub name: String,
    /// What it measures.
    pub kind: ProbeKind,
}

/// Every kind with the keys it takes besides `name` and `kind`.
const KINDS: [(&str, &[&str]); 8] = [
    ("surge_front", &[]),
    ("column_height", &["x_max_m"]),
    ("water_level", &["position_m"]),
    ("pressure", &["position_m"]),
    ("face_pressure", &["body", "position_m"]),
    ("velocity", &["position_m", "component"]),
    ("displacement", &["member", "eta", "component"]),
    ("centroid", &["member", "component"]),
];

/// Takes `key` out of `table` and reads it as a `T`; the error names the key.
fn take<T: DeserializeOwned>(table: &mut toml::Table, key: &str) -> Result<T, String> {
    let value = table
        .remove(key)
        .ok_or_else(|| format!("key `{key}`: required key is missing"))?;
    T::deserialize(value).map_err(|e| format!("key `{key}`: {}", e.message().trim()))
}

fn quoted(keys: &[&str]) -> String {
    let list: Vec<String> = keys.iter().map(|k| format!("`{k}`")).collect();
    list.join(", ")
}

impl TryFrom<toml::Table> for Probe {
    type Error = String;

    fn try_from(mut table: toml::Table) -> Result<Self, Self::Error> {
        let kind: String = take(&mut table, "kind")?;
        let Some((kind, fields)) = KINDS.iter().find(|(k, _)| *k == kind) else {
            let names: Vec<&str> = KINDS.iter().map(|(k, _)| *k).collect();
            return Err(format!(
                "key `kind`: unknown probe kind `{kind}`, expected one of {}",
                quoted(&names)
            ));
        };
        if let Some(unknown) = table
            .keys()
            .find(|k| *k != "name" && !fields.contains(&k.as_str()))
        {
            let mut known = vec!["name", "kind"];
            known.extend_from_slice(fields);
            return Err(format!(
                "key `{unknown}`: unknown key for a `{kind}` probe, expected one of {}",
                quoted(&known)
            ));
        }
        let name: String = take(&mut table, "name")?;
        let t = &mut table;
        let kind = match *kind {
            "surge_front" => ProbeKind::SurgeFront,
            "column_height" => ProbeKind::ColumnHeight {
                x_max_m: take(t, "x_max_m")?,
            },
            "water_level" => ProbeKind::WaterLevel {
                position_m: take(t, "position_m")?,
            },
            "pressure" => ProbeKind::Pressure {
                position_m: take(t, "position_m")?,
            },
            "face_pressure" => ProbeKind::FacePressure {
                body: take(t, "body")?,
                position_m: take(t, "position_m")?,
            },
            "velocity" => ProbeKind::Velocity {
                position_m: take(t, "position_m")?,
                component: take(t, "component")?,
            },
            "displacement" => ProbeKind::Displacement {
                member: take(t, "member")?,
                eta: take(t, "eta")?,
                component: take(t, "component")?,
            },
            "centroid" => ProbeKind::Centroid {
                member: take(t, "member")?,
                component: take(t, "component")?,
            },
            other => return Err(format!("key `kind`: probe kind `{other}` has no reader")),
        };
        Ok(Probe { name, kind })
    }
}

/// The quantity a probe measures.
#[derive(Debug, Clone, PartialEq)]
pub enum ProbeKind {
    /// Fluid: furthest x of the connected water body, m.
    SurgeFront,
    /// Fluid: height of the water at the back wall (x ≤ `x_max_m`), m.
    ColumnHeight {
        /// Width of the band at the back wall, m.
        x_max_m: f64,
    },
    /// Fluid: height z of the water surface above a point (x, y) of the floor, a wave gauge:
    /// the tank floor's z plus the depth of the water column there, from a horizontal kernel
    /// average of the particle volumes, m.
    WaterLevel {
        /// The gauge's (x, y), m.
        position_m: [f64; 2],
    },
    /// Fluid: pressure at a point, Pa.
    Pressure {
        /// Position, m.
        position_m: [f64; 3],
    },
    /// Fluid: pressure the water exerts at a point on a face of a resolved body, Pa: the
    /// average of the water particles near the point only. `pressure` there would average the
    /// body's solid particles in, whose pressure inside the body is the PPE's continuation,
    /// not the water's (docs/isph.md §6.4).
    FacePressure {
        /// The `[[fluid.resolved_body]]` whose face the point lies on.
        body: String,
        /// Position on the face (within d/2 of it), m.
        position_m: [f64; 3],
    },
    /// Fluid: velocity component at a point, m/s.
    Velocity {
        /// Position, m.
        position_m: [f64; 3],
        /// Component.
        component: Component,
    },
    /// Structure: displacement component of a point of a member, m.
    Displacement {
        /// Member name.
        member: String,
        /// Position along the member, 0 = start, 1 = end.
        eta: f64,
        /// Component.
        component: Component,
    },
    /// Structure: centre of mass of a member (all its pieces after fracture), m.
    Centroid {
        /// Member name.
        member: String,
        /// Component.
        component: Component,
    },
}

impl ProbeKind {
    /// Which participant computes this probe.
    pub fn role(&self) -> crate::Role {
        match self {
            ProbeKind::Displacement { .. } | ProbeKind::Centroid { .. } => crate::Role::Structure,
            _ => crate::Role::Fluid,
        }
    }
}
