//! Where a sub-member's reaction −f_D enters the fluid: the point(s) at which the fluid spreads
//! it with the kernel (paper eq. (24)).
//!
//! The paper applies eq. (24) at the sub-member's centroid. For a member wider than the
//! particle diameter d (the paper's own 0.05 m prism is 10 d wide at d = 5 mm) that puts the
//! drag of a d-long slice of the whole section onto the few particles within r_e = 2.4 d of
//! the axis; at d = 5 mm it stops and reverses the fluid there, which slows the sampled flow
//! one width upstream and cuts the 5.1 force to a quarter (docs/paper-reproduction.md).
//! [`ReactionSpread::Section`] applies eq. (24) instead at points tiling the cross-section, so
//! the momentum leaves the fluid where the member is; a member thinner than d keeps the single
//! centroid point, as in the paper.

use protocol::case::ReactionSpread;
use protocol::wire::PointReaction;

use super::hydrodynamics::V3;
use super::sub_members::SubMember;

/// Number of tiles across a width w at spacing at most `spacing` (at least 1).
fn tiles(w: f64, spacing: f64) -> usize {
    // The small margin keeps w = k · spacing at k tiles despite round-off.
    ((w / spacing) * (1.0 - 1e-9)).ceil().max(1.0) as usize
}

/// The points at which one sub-member's reaction enters the fluid, each taking an equal share:
/// the centroid (`Centroid`, or a section no wider than `spacing`), or the centres of n_x × n_y
/// equal tiles of the section (widths along e_x, e_y).
pub(super) fn reaction_points(
    spread: ReactionSpread,
    sub: &SubMember,
    spacing: f64,
) -> impl Iterator<Item = V3> + '_ {
    let (nx, ny) = match spread {
        ReactionSpread::Centroid => (1, 1),
        ReactionSpread::Section => (tiles(sub.widths[0], spacing), tiles(sub.widths[1], spacing)),
    };
    (0..nx).flat_map(move |a| {
        let sx = ((a as f64 + 0.5) / nx as f64 - 0.5) * sub.widths[0];
        (0..ny).map(move |b| {
            let sy = ((b as f64 + 0.5) / ny as f64 - 0.5) * sub.widths[1];
            // One tile: sx = sy = 0 exactly, so the point is the centroid itself.
            sub.centroid + sub.e_x * sx + sub.e_y * sy
        })
    })
}

/// Appends the reaction points of one sub-member whose drag is `drag`, each with
/// −drag/(number of points) ([`reaction_points`]).
/// Each point's fallback (where the fluid spreads it if no particle is near the point) is the
/// sub-member's sampling point, which is wet whenever there is a drag (λ > λ_surface there,
/// eq. (20)), so every share reaches the fluid and the applied reactions sum to −drag up to
/// round-off of the division (the momentum bookkeeping of the paper-reproduction issue; a
/// tile's own upstream counterpart can be dry at the surge's toe).
pub(super) fn push_reaction_points(
    spread: ReactionSpread,
    sub: &SubMember,
    drag: V3,
    spacing: f64,
    out: &mut Vec<PointReaction>,
) {
    let start = out.len();
    let u = sub.upstream;
    out.extend(
        reaction_points(spread, sub, spacing).map(|c| PointReaction {
            centroid_m: [c.x, c.y, c.z],
            force_n: [0.0; 3],
            fallback_m: [u.x, u.y, u.z],
        }),
    );
    let f = -drag / (out.len() - start) as f64;
    for p in &mut out[start..] {
        p.force_n = [f.x, f.y, f.z];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn prism_slice(width: f64) -> SubMember {
        SubMember {
            element_id: 0,
            member_index: 0,
            k: 0,
            xi: 0.0,
            centroid: V3::new(0.4, 0.1, 0.0025),
            velocity: V3::zeros(),
            axis: V3::new(0.0, 0.0, 1.0),
            e_x: V3::new(1.0, 0.0, 0.0),
            e_y: V3::new(0.0, 1.0, 0.0),
            widths: [width, width],
            length: 0.005,
            axial: false,
            upstream: V3::new(0.4 - width, 0.1, 0.0025),
        }
    }

    /// The paper's prism at d = 5 mm: 10 × 10 points 5 mm apart covering the 0.05 m section,
    /// centred on the centroid, summing to −drag (tolerance: round-off of 100 additions).
    #[test]
    fn section_points_tile_the_prism_and_sum_to_the_reaction() {
        let drag = V3::new(1.39, -0.02, 0.0);
        let mut pts = Vec::new();
        push_reaction_points(
            ReactionSpread::Section,
            &prism_slice(0.05),
            drag,
            0.005,
            &mut pts,
        );
        assert_eq!(pts.len(), 100);
        let mut sum = V3::zeros();
        let (mut lo, mut hi) = (V3::repeat(f64::MAX), V3::repeat(f64::MIN));
        for p in &pts {
            sum += V3::from(p.force_n);
            let c = V3::from(p.centroid_m);
            lo = lo.inf(&c);
            hi = hi.sup(&c);
            // The fallback is the sub-member's sampling point (wet whenever there is drag).
            assert!((V3::from(p.fallback_m) - V3::new(0.35, 0.1, 0.0025)).norm() < 1e-12);
        }
        assert!((sum + drag).norm() < 1e-12, "sum {sum:?}");
        // Tile centres: 2.5 mm inside the section's faces.
        assert!(
            (lo - V3::new(0.3775, 0.0775, 0.0025)).norm() < 1e-12,
            "{lo:?}"
        );
        assert!(
            (hi - V3::new(0.4225, 0.1225, 0.0025)).norm() < 1e-12,
            "{hi:?}"
        );
    }

    /// A member no wider than d keeps the paper's single point at the centroid, and so does
    /// every member with `centroid`.
    #[test]
    fn thin_members_and_centroid_mode_use_the_centroid_alone() {
        let drag = V3::new(0.5, 0.0, 0.0);
        for (spread, width) in [
            (ReactionSpread::Section, 0.005),
            (ReactionSpread::Section, 0.0005),
            (ReactionSpread::Centroid, 0.05),
        ] {
            let mut pts = Vec::new();
            let sub = prism_slice(width);
            push_reaction_points(spread, &sub, drag, 0.005, &mut pts);
            assert_eq!(pts.len(), 1, "{spread:?}, width {width}");
            assert_eq!(pts[0].centroid_m, [0.4, 0.1, 0.0025]);
            assert_eq!(pts[0].force_n, [-0.5, -0.0, -0.0]);
        }
    }
}
