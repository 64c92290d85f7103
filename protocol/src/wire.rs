//! Data-plane types: fixed-layout records carried as zero-copy iceoryx2 slices every window.
//!
//! Every type is `#[repr(C)]`, made of `u64`, `u32` and `f64` only, with no padding holes, so the
//! layout can be written down as a C header (`docs/protocol.md`) and read from any language. The
//! `type_name` carries the protocol major version: a peer built against another layout fails to
//! open the service with `IncompatibleTypes` instead of misreading bytes.
//!
//! Units are SI throughout (m, m/s, N, Pa, s). Vectors are in the global frame of the case.

use iceoryx2::prelude::ZeroCopySend;

/// Header carried with every data-plane sample (iceoryx2 user header).
///
/// A receiver checks `run_tag`, `step`, `topology_epoch` (where it applies) and that `n_items`
/// equals the slice length; any mismatch is a protocol error that stops the run.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[type_name("cosim::StepHeader/v2")]
pub struct StepHeader {
    /// Numeric tag of the run (see [`crate::naming::RunId::tag`]).
    pub run_tag: u64,
    /// Window index n of the coupled step t_n -> t_n+1 this sample belongs to.
    pub step: u64,
    /// Simulated time t_n at the start of the window, s.
    pub time_s: f64,
    /// Window length, s.
    pub dt_s: f64,
    /// Structural topology epoch; bumps when fracture changes the element set.
    pub topology_epoch: u64,
    /// Number of items in the slice that follows.
    pub n_items: u64,
}

/// Bit in [`ElementSegment::flags`]: the original member this element belongs to has fractured,
/// so the coupling model may switch on axial drag (paper section 6).
pub const SEGMENT_MEMBER_FRACTURED: u64 = 1;

/// One structural element as the structure reports it to the coordinator at t_n (structure → C).
///
/// The coupling model splits it into sub-members of length ≈ d (paper section 4 (1)) and loads it
/// back at (element_id, ξ).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[type_name("cosim::ElementSegment/v2")]
pub struct ElementSegment {
    /// Element id, unique over the whole run (never reused after fracture).
    pub element_id: u64,
    /// Index of the original member in the case's `[[member]]` list.
    pub member_index: u64,
    /// `SEGMENT_*` bit flags.
    pub flags: u64,
    /// Position of end 1 (ξ = −1), m.
    pub x0_m: [f64; 3],
    /// Position of end 2 (ξ = +1), m.
    pub x1_m: [f64; 3],
    /// Velocity of end 1, m/s.
    pub v0_m_s: [f64; 3],
    /// Velocity of end 2, m/s.
    pub v1_m_s: [f64; 3],
    /// Unit vector of the section's local x' axis in the global frame (normal to the element axis).
    pub section_axis_x: [f64; 3],
    /// Section extent along local x' and local y', m.
    pub section_size_m: [f64; 2],
}

/// A point where the coordinator asks the fluid for velocity and λ_min (C → fluid).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[type_name("cosim::SamplePoint/v2")]
pub struct SamplePoint {
    /// Position of the point (the upstream point i^upper of paper eq. (19)), m.
    pub position_m: [f64; 3],
    /// Caller's tag, echoed nowhere; kept for diagnostics (sub-member index in the window).
    pub tag: u64,
}

/// The fluid's answer at one [`SamplePoint`], same order (fluid → C).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[type_name("cosim::Sample/v2")]
pub struct Sample {
    /// Interpolated fluid velocity at the point, m/s.
    pub velocity_m_s: [f64; 3],
    /// Smallest eigenvalue of the moment matrix centred on the point (paper eq. (10)); 0 outside.
    pub lambda_min: f64,
    /// Number of particles inside the kernel support of the point (diagnostic).
    pub n_neighbours: u64,
    /// The velocity the point reactions have induced at the point (a fluid that keeps the
    /// reaction-induced field for `coupling.sampled_velocity = "induced"`; zero otherwise, and
    /// from a fluid that ignores the reactions), m/s.
    pub induced_velocity_m_s: [f64; 3],
}

/// A point load on the structure at (element, ξ) (C → structure), applied by paper eqs. (22)–(23).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[type_name("cosim::PointLoad/v2")]
pub struct PointLoad {
    /// Element id as reported in [`ElementSegment::element_id`].
    pub element_id: u64,
    /// Element natural coordinate of the load point, in [−1, 1].
    pub xi: f64,
    /// Force, N.
    pub force_n: [f64; 3],
}

impl PointLoad {
    /// The load's nodal forces on a two-node element, paper eqs. (22)–(23):
    /// F1 = ½(1 − ξ) f, F2 = ½(1 + ξ) f.
    ///
    /// This is what a structure does with a [`PointLoad`]; it is the consistent load of a linear
    /// element, so it preserves the force and (about any point, for a straight element) the
    /// moment, and introduces no nodal moments.
    pub fn nodal_split(&self) -> ([f64; 3], [f64; 3]) {
        let w1 = 0.5 * (1.0 - self.xi);
        let w2 = 0.5 * (1.0 + self.xi);
        let f = self.force_n;
        (
            [w1 * f[0], w1 * f[1], w1 * f[2]],
            [w2 * f[0], w2 * f[1], w2 * f[2]],
        )
    }
}

/// A point reaction on the fluid (C → fluid): paper eq. (24) spreads `force_n` over the particles
/// in the kernel support of `centroid_m`; if there are none, around `fallback_m` (the sampling
/// point whose fluid produced the drag), so that the fluid always receives −f_D.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[type_name("cosim::PointReaction/v2")]
pub struct PointReaction {
    /// Sub-member centroid, m.
    pub centroid_m: [f64; 3],
    /// Force on the fluid (= −f_D of the sub-member), N.
    pub force_n: [f64; 3],
    /// Where to spread the force if no fluid lies within the kernel support of the centroid, m.
    pub fallback_m: [f64; 3],
}

/// Bit in [`ParticleRecord::flags`]: the particle is on the free surface (p = 0).
pub const PARTICLE_FREE_SURFACE: u64 = 1;
/// Bit in [`ParticleRecord::flags`]: the particle belongs to a resolved solid body.
pub const PARTICLE_SOLID: u64 = 2;

/// One fluid particle in a snapshot (fluid → C, at the output interval), written to VTU.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[type_name("cosim::ParticleRecord/v2")]
pub struct ParticleRecord {
    /// Stable particle id.
    pub id: u64,
    /// `PARTICLE_*` bit flags.
    pub flags: u64,
    /// Position, m.
    pub position_m: [f64; 3],
    /// Velocity, m/s.
    pub velocity_m_s: [f64; 3],
    /// Pressure, Pa.
    pub pressure_pa: f64,
    /// λ_min of the particle's moment matrix (paper eq. (10)).
    pub lambda_min: f64,
}

/// Bit in [`BeamRecord::flags`]: the element carries a plastic hinge.
pub const BEAM_PLASTIC_HINGE: u64 = 1;
/// Bit in [`BeamRecord::flags`]: the element's member has fractured.
pub const BEAM_MEMBER_FRACTURED: u64 = 2;

/// One structural element in a snapshot (structure → C, at the output interval), written to VTU.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[type_name("cosim::BeamRecord/v2")]
pub struct BeamRecord {
    /// Element id.
    pub element_id: u64,
    /// Index of the original member.
    pub member_index: u64,
    /// `BEAM_*` bit flags.
    pub flags: u64,
    /// End 1 position, m.
    pub x0_m: [f64; 3],
    /// End 2 position, m.
    pub x1_m: [f64; 3],
    /// Displacement of end 1 from the initial configuration, m.
    pub u0_m: [f64; 3],
    /// Displacement of end 2 from the initial configuration, m.
    pub u1_m: [f64; 3],
    /// Section extent along local x' and y', m.
    pub section_size_m: [f64; 2],
    /// Section forces in element axes: N_z, Q_x, Q_y (N), M_x, M_y, M_z (N m).
    pub section_forces: [f64; 6],
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    }

    proptest! {
        /// Eqs. (22)–(23) preserve the force and the moment about the origin for any ξ in
        /// [−1, 1], element and force (tolerance: round-off relative to the magnitudes).
        #[test]
        fn nodal_split_preserves_force_and_moment(
            xi in -1.0f64..=1.0,
            x0 in prop::array::uniform3(-10.0f64..10.0),
            x1 in prop::array::uniform3(-10.0f64..10.0),
            f in prop::array::uniform3(-1e3f64..1e3),
        ) {
            let load = PointLoad { element_id: 1, xi, force_n: f };
            let (f1, f2) = load.nodal_split();
            let p: Vec<f64> = (0..3).map(|k| 0.5 * (1.0 - xi) * x0[k] + 0.5 * (1.0 + xi) * x1[k]).collect();
            let m_point = cross([p[0], p[1], p[2]], f);
            let (m1, m2) = (cross(x0, f1), cross(x1, f2));
            for k in 0..3 {
                prop_assert!((f1[k] + f2[k] - f[k]).abs() <= 1e-12 * (1.0 + f[k].abs()));
                prop_assert!((m1[k] + m2[k] - m_point[k]).abs() <= 1e-10 * (1.0 + m_point[k].abs() + 1e4));
            }
        }
    }

    /// The wire layouts are part of the contract (docs/protocol.md gives them as a C header):
    /// a size change is a protocol change and must bump the `/vN` type names.
    #[test]
    fn wire_layouts_have_documented_sizes() {
        assert_eq!(size_of::<StepHeader>(), 48);
        assert_eq!(size_of::<ElementSegment>(), 8 * 3 + 8 * 3 * 5 + 16);
        assert_eq!(size_of::<SamplePoint>(), 32);
        assert_eq!(size_of::<Sample>(), 64);
        assert_eq!(size_of::<PointLoad>(), 40);
        assert_eq!(size_of::<PointReaction>(), 72);
        assert_eq!(size_of::<ParticleRecord>(), 80);
        assert_eq!(size_of::<BeamRecord>(), 24 + 96 + 16 + 48);
        assert_eq!(align_of::<ElementSegment>(), 8);
    }
}
