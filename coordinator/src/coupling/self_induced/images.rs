//! Mirror images of a reaction's disturbance pressure: free-slip walls (Neumann, same sign)
//! and the free surface (Dirichlet, opposite sign), docs/coupling.md.

use crate::coupling::hydrodynamics::V3;

/// One mirror plane of the disturbance pressure, normal to a coordinate axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mirror {
    /// Axis the plane is normal to (0, 1, 2).
    pub axis: usize,
    /// Position of the plane on that axis, m.
    pub at: f64,
    /// +1 for a free-slip wall (Neumann, ∂p'/∂n = 0), −1 for a free surface (Dirichlet, p' = 0).
    pub sign: f64,
}

/// A composition of mirror reflections: x → (flip ? −x : x) + offset per axis, with the sign of
/// the image (product of the planes' signs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Image {
    flip: [bool; 3],
    offset: [f64; 3],
    /// +1 or −1: the product of the reflecting planes' signs.
    pub sign: f64,
}

impl Image {
    pub(super) fn point(&self, p: &V3) -> V3 {
        V3::from_fn(|k, _| if self.flip[k] { -p[k] } else { p[k] } + self.offset[k])
    }

    /// The mirror of a vector (forces are mirrored with the point).
    pub(super) fn vector(&self, v: &V3) -> V3 {
        V3::from_fn(|k, _| if self.flip[k] { -v[k] } else { v[k] })
    }
}

/// Chains of alternating reflections across the (up to two) planes of one axis, up to `order`
/// reflections, as 1-D maps (flip, offset, sign); the identity first.
fn axis_images(planes: &[Mirror], order: usize) -> Vec<(bool, f64, f64)> {
    let mut out = vec![(false, 0.0, 1.0)];
    for first in 0..planes.len() {
        let (mut flip, mut offset, mut sign) = (false, 0.0, 1.0);
        let mut next = first;
        for _ in 0..order {
            let m = planes[next];
            // x → 2a − x applied after (flip, offset): −(±x + o) + 2a.
            flip = !flip;
            offset = 2.0 * m.at - offset;
            sign *= m.sign;
            out.push((flip, offset, sign));
            if planes.len() < 2 {
                break;
            }
            next = 1 - next;
        }
    }
    out
}

/// Every image of the scene's planes: the product of the per-axis chains, without the identity.
/// `orders[k]` bounds the reflections along axis k.
pub fn images(mirrors: &[Mirror], orders: [usize; 3]) -> Vec<Image> {
    let per_axis: Vec<Vec<(bool, f64, f64)>> = (0..3)
        .map(|k| {
            let planes: Vec<Mirror> = mirrors.iter().copied().filter(|m| m.axis == k).collect();
            axis_images(&planes, orders[k])
        })
        .collect();
    let mut out = Vec::new();
    for a in &per_axis[0] {
        for b in &per_axis[1] {
            for c in &per_axis[2] {
                let img = Image {
                    flip: [a.0, b.0, c.0],
                    offset: [a.1, b.1, c.1],
                    sign: a.2 * b.2 * c.2,
                };
                if img.flip != [false; 3] {
                    out.push(img);
                }
            }
        }
    }
    out
}
