//! `[[member_array]]`: `rows × columns` straight members on a rectangular or staggered grid,
//! each a copy of the `member` template placed at its grid point, optionally moved and tilted by
//! a seeded random jitter.
//!
//! Member (r, c) is named `<name>_r<r:02>_c<c:02>` and starts at
//! `origin_m + r row_spacing_m + (c + s) column_spacing_m` (s = ½ on the odd rows of a
//! staggered array, else 0); it ends at its start plus `axis_m`.
//!
//! Jitter (docs/case-format.md, `[[member_array]]`): a ChaCha8 stream (`rand_chacha`, RFC 7539
//! with 8 rounds, platform-independent) seeded with `seed_from_u64(seed)` gives every member, row
//! by row, four standard normal numbers, two Box–Muller pairs: (n1, n2) move its start by
//! `position_m · (n1 e1 + n2 e2)` and (n3, n4) tilt its axis by `tilt_deg · |(n3, n4)|` about
//! `n3 e1 + n4 e2`, where e1, e2 are unit vectors normal to `axis_m` (e1: global x, or global y
//! for an axis within 25° of x, made normal to the axis; e2 = axis × e1). The four numbers are
//! drawn whether or not a σ is zero, so that one jitter does not change with the other.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};
use serde::Deserialize;

use super::{Made, Origin, Problem, forbid, vector};

/// Largest standard deviation of the tilt, degrees (beyond it a "jitter" lays members down).
pub const MAX_TILT_DEG: f64 = 45.0;

/// How the rows sit against each other.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(super) enum Layout {
    /// Every row at the same column positions.
    #[default]
    Rectangular,
    /// The odd rows (r = 1, 3, …) shifted by half a column spacing.
    Staggered,
}

/// `member_array.jitter`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Jitter {
    /// Standard deviation of the start point's offset in each of the two directions normal to
    /// the axis, m.
    #[serde(default)]
    pub position_m: f64,
    /// Standard deviation of the tilt about each of the two directions normal to the axis,
    /// degrees.
    #[serde(default)]
    pub tilt_deg: f64,
    /// Seed of the ChaCha8 stream.
    pub seed: u64,
}

/// `[[member_array]]` as written.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ArraySpec {
    /// Prefix of the member names.
    pub name: String,
    /// Start point of member r00_c00, m.
    pub origin_m: [f64; 3],
    /// From a member's start to its end, m.
    pub axis_m: [f64; 3],
    /// Number of rows.
    pub rows: u64,
    /// Number of columns.
    pub columns: u64,
    /// From one row to the next, m (needed with more than one row).
    pub row_spacing_m: Option<[f64; 3]>,
    /// From one column to the next, m (needed with more than one column, and for a staggered
    /// array of more than one row).
    pub column_spacing_m: Option<[f64; 3]>,
    /// Rectangular or staggered.
    #[serde(default)]
    pub layout: Layout,
    /// Every other `[[member]]` key, shared by all members of the array.
    pub member: toml::Table,
    /// Seeded random offsets and tilts.
    pub jitter: Option<Jitter>,
}

impl ArraySpec {
    /// Reads and checks the table at `key` (`member_array[0]`).
    pub fn read(value: toml::Value, key: &str) -> Result<ArraySpec, Vec<Problem>> {
        let spec: ArraySpec = protocol::case::from_value_at(value, key).map_err(|e| vec![e])?;
        let mut p = Vec::new();
        if spec.name.is_empty() {
            p.push((
                format!("{key}.name"),
                "must not be empty (it prefixes the member names)".into(),
            ));
        }
        for (what, n) in [("rows", spec.rows), ("columns", spec.columns)] {
            if n == 0 {
                p.push((
                    format!("{key}.{what}"),
                    "must be at least 1 (an array of no members)".into(),
                ));
            }
        }
        let needs_columns = spec.columns > 1 || (spec.layout == Layout::Staggered && spec.rows > 1);
        for (what, needed, value, why) in [
            (
                "row_spacing_m",
                spec.rows > 1,
                spec.row_spacing_m,
                format!("rows = {}", spec.rows),
            ),
            (
                "column_spacing_m",
                needs_columns,
                spec.column_spacing_m,
                if spec.columns > 1 {
                    format!("columns = {}", spec.columns)
                } else {
                    "a staggered layout of more than one row".into()
                },
            ),
        ] {
            match value {
                None if needed => p.push((
                    format!("{key}.{what}"),
                    format!("required key is missing (with {why})"),
                )),
                Some(v) if needed && v.iter().all(|x| *x == 0.0) => p.push((
                    format!("{key}.{what}"),
                    format!("must be a non-zero vector (with {why} the members would coincide)"),
                )),
                _ => {}
            }
        }
        if let Some(j) = spec.jitter {
            if j.position_m < 0.0 {
                p.push((
                    format!("{key}.jitter.position_m"),
                    format!("must be zero or positive, m, got {}", j.position_m),
                ));
            }
            if !(0.0..=MAX_TILT_DEG).contains(&j.tilt_deg) {
                p.push((
                    format!("{key}.jitter.tilt_deg"),
                    format!(
                        "must lie in [0, {MAX_TILT_DEG}] degrees (a standard deviation), got {}",
                        j.tilt_deg
                    ),
                ));
            }
        }
        forbid(
            &spec.member,
            &format!("{key}.member"),
            &[
                ("name", "the array names its members <name>_rRR_cCC"),
                (
                    "start_m",
                    "the array places its members (origin_m and the spacings)",
                ),
                ("end_m", "the array places its members (axis_m)"),
            ],
            &mut p,
        );
        if p.is_empty() { Ok(spec) } else { Err(p) }
    }

    /// `rows × columns` (saturating).
    pub fn count(&self) -> u64 {
        self.rows.saturating_mul(self.columns)
    }

    /// The key to name for a count over the limit, and how the count is made.
    pub fn count_keys(&self, key: &str) -> (String, String) {
        let larger = if self.rows >= self.columns {
            "rows"
        } else {
            "columns"
        };
        (
            format!("{key}.{larger}"),
            format!(
                "{key}.rows × {key}.columns = {} × {}",
                self.rows, self.columns
            ),
        )
    }

    /// The members, row by row.
    pub fn expand(&self, key: &str) -> Result<Made, Vec<Problem>> {
        let zero = [0.0; 3];
        let row = self.row_spacing_m.unwrap_or(zero);
        let col = self.column_spacing_m.unwrap_or(zero);
        let (e1, e2) = normal_basis(self.axis_m);
        let mut rng = self.jitter.map(|j| ChaCha8Rng::seed_from_u64(j.seed));
        let (sigma_p, sigma_t) = self
            .jitter
            .map_or((0.0, 0.0), |j| (j.position_m, j.tilt_deg.to_radians()));
        let mut members = Vec::with_capacity(self.count() as usize);
        for r in 0..self.rows {
            let shift = if self.layout == Layout::Staggered && r % 2 == 1 {
                0.5
            } else {
                0.0
            };
            for c in 0..self.columns {
                let column = c as f64 + shift;
                let mut start = [0.0; 3];
                for k in 0..3 {
                    start[k] = self.origin_m[k] + r as f64 * row[k] + column * col[k];
                }
                let mut axis = self.axis_m;
                if let Some(rng) = rng.as_mut() {
                    let (n1, n2) = normal_pair(rng);
                    let (n3, n4) = normal_pair(rng);
                    for k in 0..3 {
                        start[k] += sigma_p * (n1 * e1[k] + n2 * e2[k]);
                    }
                    axis = tilt(axis, e1, e2, sigma_t * n3, sigma_t * n4);
                }
                let mut end = [0.0; 3];
                for k in 0..3 {
                    end[k] = start[k] + axis[k];
                }
                let name = format!("{}_r{r:02}_c{c:02}", self.name);
                let origin = Origin::Array {
                    key: key.to_string(),
                    row: r,
                    column,
                    moved: sigma_p > 0.0,
                    tilted: sigma_t > 0.0,
                };
                if !start.iter().chain(&end).all(|x| x.is_finite()) {
                    return Err(vec![(
                        format!("{key}.origin_m"),
                        format!(
                            "{} lands at a point that is not a finite number",
                            origin.describe(&name)
                        ),
                    )]);
                }
                let mut table = self.member.clone();
                let _ = table.insert("name".into(), toml::Value::String(name.clone()));
                let _ = table.insert("start_m".into(), vector(start));
                let _ = table.insert("end_m".into(), vector(end));
                members.push((table, origin, name));
            }
        }
        Ok(Made { members })
    }
}

/// Two unit vectors normal to `axis` and to each other: e1 is global x (global y for an axis
/// within about 25° of x) made normal to the axis, e2 = axis × e1 (normalised). A zero axis
/// gives x and y (the validation refuses the member).
pub(super) fn normal_basis(axis: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let len = norm(axis);
    if !(len > 0.0 && len.is_finite()) {
        return ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
    }
    let a = axis.map(|x| x / len);
    let reference = if a[0].abs() > 0.9 {
        [0.0, 1.0, 0.0]
    } else {
        [1.0, 0.0, 0.0]
    };
    let along = dot(reference, a);
    let e1 = unit([
        reference[0] - along * a[0],
        reference[1] - along * a[1],
        reference[2] - along * a[2],
    ]);
    let e2 = unit(cross(a, e1));
    (e1, e2)
}

/// `axis` turned by the angle |(t1, t2)| (radians) about the unit vector along t1 e1 + t2 e2
/// (normal to the axis); its length is kept.
pub(super) fn tilt(axis: [f64; 3], e1: [f64; 3], e2: [f64; 3], t1: f64, t2: f64) -> [f64; 3] {
    let angle = t1.hypot(t2);
    let len = norm(axis);
    if angle == 0.0 || !(len > 0.0 && len.is_finite()) {
        return axis;
    }
    let a = axis.map(|x| x / len);
    let u = [
        (t1 * e1[0] + t2 * e2[0]) / angle,
        (t1 * e1[1] + t2 * e2[1]) / angle,
        (t1 * e1[2] + t2 * e2[2]) / angle,
    ];
    // Rodrigues with u ⟂ a: a cos φ + (u × a) sin φ.
    let ua = cross(u, a);
    let (s, c) = angle.sin_cos();
    [
        len * (a[0] * c + ua[0] * s),
        len * (a[1] * c + ua[1] * s),
        len * (a[2] * c + ua[2] * s),
    ]
}

/// Two independent standard normal numbers from two draws of the stream (Box–Muller:
/// u1 in (0, 1], u2 in [0, 1), each from the upper 53 bits of a `next_u64`).
pub(super) fn normal_pair(rng: &mut ChaCha8Rng) -> (f64, f64) {
    const SCALE: f64 = 1.0 / (1u64 << 53) as f64;
    let u1 = ((rng.next_u64() >> 11) as f64 + 1.0) * SCALE;
    let u2 = (rng.next_u64() >> 11) as f64 * SCALE;
    let r = (-2.0 * u1.ln()).sqrt();
    let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
    (r * c, r * s)
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = norm(a);
    a.map(|x| x / n)
}
