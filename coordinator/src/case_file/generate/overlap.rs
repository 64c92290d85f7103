//! Generated members that overlap: two generated members whose axes come closer than half the
//! sum of their section sizes (the larger of `width_m` and `depth_m`: their sections touch)
//! somewhere along their lengths, or two members of one array that start at the same point.
//!
//! Members that share an end point (within `structure.options.joint_merge_tolerance_m`,
//! default 1e-6 m, the distance at which `structure-proc` joins two ends into one joint) are
//! joined, not overlapping, unless they run along each other: the far end of one lies within
//! the sections of the other.
//!
//! The pairs are found by sweep and prune: the members' bounding boxes (grown by their half
//! size) sorted along the axis that spreads them most, so that a grid of members costs
//! O(n log n), not O(n²).

use protocol::case::{Case, Member};

use super::{Generated, Origin};
use crate::case_file::CaseError;

/// Overlapping pairs described one by one; the rest are counted.
const PAIRS_SHOWN: usize = 5;
/// Pairs counted at most (a grid of coincident members has n² of them).
const PAIRS_COUNTED: usize = 10_000;

/// The joint tolerance `structure-proc` uses (its `joint_merge_tolerance_m`, default 1e-6 m).
fn joint_tolerance(case: &Case) -> f64 {
    case.structure
        .as_ref()
        .and_then(|s| s.options.get("joint_merge_tolerance_m"))
        .and_then(toml::Value::as_float)
        .filter(|t| *t > 0.0 && t.is_finite())
        .unwrap_or(1e-6)
}

/// One generated member as the sweep sees it.
struct Item {
    index: usize,
    a: [f64; 3],
    b: [f64; 3],
    /// Half the section size, m.
    r: f64,
    lo: [f64; 3],
    hi: [f64; 3],
}

/// The overlapping generated members of a valid case, as problems.
pub fn check(case: &Case, generated: &Generated, file: &str) -> Vec<CaseError> {
    if generated.is_empty() {
        return Vec::new();
    }
    let tol = joint_tolerance(case);
    let items: Vec<Item> = case
        .members
        .iter()
        .enumerate()
        .skip(generated.first())
        .map(|(index, m)| item(index, m))
        .collect();
    let k = sweep_axis(&items);
    let mut order: Vec<usize> = (0..items.len()).collect();
    order.sort_by(|x, y| items[*x].lo[k].total_cmp(&items[*y].lo[k]));
    let mut found: Vec<(String, String)> = Vec::new();
    let mut counted = 0usize;
    'sweep: for (n, &x) in order.iter().enumerate() {
        let p = &items[x];
        for &y in &order[n + 1..] {
            let q = &items[y];
            if q.lo[k] > p.hi[k] {
                break;
            }
            if (0..3).any(|c| q.lo[c] > p.hi[c] || p.lo[c] > q.hi[c]) {
                continue;
            }
            let (first, second) = if p.index < q.index { (p, q) } else { (q, p) };
            if let Some(problem) = pair(case, generated, first, second, tol) {
                counted += 1;
                if found.len() < PAIRS_SHOWN {
                    found.push(problem);
                }
                if counted >= PAIRS_COUNTED {
                    break 'sweep;
                }
            }
        }
    }
    let mut errors: Vec<CaseError> = found
        .into_iter()
        .map(|(key, reason)| CaseError {
            file: file.to_string(),
            key,
            reason,
        })
        .collect();
    if counted > PAIRS_SHOWN {
        let more = counted - PAIRS_SHOWN;
        let key = errors.last().map(|e| e.key.clone()).unwrap_or_default();
        errors.push(CaseError {
            file: file.to_string(),
            key,
            reason: format!(
                "and {}{more} more overlapping pairs of generated members",
                if counted >= PAIRS_COUNTED {
                    "at least "
                } else {
                    ""
                }
            ),
        });
    }
    errors
}

fn item(index: usize, m: &Member) -> Item {
    let r = 0.5 * m.section.width_m.max(m.section.depth_m);
    let mut lo = [0.0; 3];
    let mut hi = [0.0; 3];
    for c in 0..3 {
        lo[c] = m.start_m[c].min(m.end_m[c]) - r;
        hi[c] = m.start_m[c].max(m.end_m[c]) + r;
    }
    Item {
        index,
        a: m.start_m,
        b: m.end_m,
        r,
        lo,
        hi,
    }
}

/// The axis along which the boxes are spread most against their own size.
fn sweep_axis(items: &[Item]) -> usize {
    let score = |c: usize| {
        let (mut min, mut max, mut size) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
        for it in items {
            let centre = 0.5 * (it.lo[c] + it.hi[c]);
            min = min.min(centre);
            max = max.max(centre);
            size += it.hi[c] - it.lo[c];
        }
        (max - min) / (size / items.len().max(1) as f64 + f64::MIN_POSITIVE)
    };
    (0..3)
        .max_by(|x, y| score(*x).total_cmp(&score(*y)))
        .unwrap_or(0)
}

/// The problem with members `p` and `q` (`p` first in case order), if they overlap.
fn pair(
    case: &Case,
    generated: &Generated,
    p: &Item,
    q: &Item,
    tol: f64,
) -> Option<(String, String)> {
    let (op, name_p) = generated.origin(p.index)?;
    let (oq, name_q) = generated.origin(q.index)?;
    let reach = p.r + q.r;
    let same_array =
        matches!((op, oq), (Origin::Array { key: a, .. }, Origin::Array { key: b, .. }) if a == b);
    let shared = [
        (p.a, p.b, q.a, q.b),
        (p.a, p.b, q.b, q.a),
        (p.b, p.a, q.a, q.b),
        (p.b, p.a, q.b, q.a),
    ]
    .into_iter()
    .find(|(pe, _, qe, _)| distance(*pe, *qe) <= tol);
    let key = pair_key(op, oq);
    let who = || format!("{} and {}", op.describe(name_p), oq.describe(name_q));
    if same_array && distance(p.a, q.a) <= tol {
        return Some((
            key,
            format!(
                "{} start at the same point {:?}: they coincide",
                who(),
                case.members[q.index].start_m
            ),
        ));
    }
    if let Some((joint, p_far, _, q_far)) = shared {
        let along = point_segment(q_far, p.a, p.b).min(point_segment(p_far, q.a, q.b));
        return (along < reach).then(|| {
            (
                key,
                format!(
                    "{} are joined at {joint:?} but run along each other: the far end of one is \
                     {} m from the other's axis, within their sections ({} m); they overlap",
                    who(),
                    short(along),
                    short(reach)
                ),
            )
        });
    }
    let d = segment_segment(p.a, p.b, q.a, q.b);
    (d < reach).then(|| {
        (
            key,
            format!(
                "{} come {} m close (axis to axis), closer than their sections allow ({} m: half \
                 the section size of each): they overlap",
                who(),
                short(d),
                short(reach)
            ),
        )
    })
}

/// The key an overlap is reported at: for two members of one array the spacing that separates
/// them, else the later member's own key.
fn pair_key(p: &Origin, q: &Origin) -> String {
    match (p, q) {
        (
            Origin::Array {
                key: a, row: ra, ..
            },
            Origin::Array {
                key: b, row: rb, ..
            },
        ) if a == b => {
            if ra == rb {
                format!("{a}.column_spacing_m")
            } else {
                format!("{a}.row_spacing_m")
            }
        }
        (_, Origin::Array { key, .. }) => key.clone(),
        (_, Origin::Frame { key, entry, .. }) => format!("{key}.members[{entry}]"),
    }
}

fn short(v: f64) -> String {
    format!("{:.4e}", v)
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = sub(a, b);
    dot(d, d).sqrt()
}

fn at(p: [f64; 3], d: [f64; 3], s: f64) -> [f64; 3] {
    [p[0] + s * d[0], p[1] + s * d[1], p[2] + s * d[2]]
}

/// Distance from point `x` to the segment `a`–`b`.
pub(crate) fn point_segment(x: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = sub(b, a);
    let len2 = dot(d, d);
    let s = if len2 > 0.0 {
        (dot(sub(x, a), d) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    distance(x, at(a, d, s))
}

/// Shortest distance between the segments `p1`–`q1` and `p2`–`q2` (Ericson, *Real-Time
/// Collision Detection*, 5.1.9).
pub(crate) fn segment_segment(p1: [f64; 3], q1: [f64; 3], p2: [f64; 3], q2: [f64; 3]) -> f64 {
    let d1 = sub(q1, p1);
    let d2 = sub(q2, p2);
    let r = sub(p1, p2);
    let (a, e, f) = (dot(d1, d1), dot(d2, d2), dot(d2, r));
    if a == 0.0 && e == 0.0 {
        return distance(p1, p2);
    }
    let (s, t);
    if a == 0.0 {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = dot(d1, r);
        if e == 0.0 {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = dot(d1, d2);
            let denom = a * e - b * b;
            let s0 = if denom > 0.0 {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            } else {
                t = t0;
                s = s0;
            }
        }
    }
    distance(at(p1, d1, s), at(p2, d2, t))
}
