//! Disordered start: the stability suite's "particles jittered by 0.2 d" (docs/isph.md §2.6).
//!
//! Every fluid particle of the lattice is displaced by a uniform random vector in the cube
//! ±j·d per axis, drawn from a ChaCha8 stream seeded with `initial_jitter_seed` in the order
//! the particles are generated (block by block, x fastest), so a run is reproducible on every
//! platform. A particle that lands closer to a wall than the wall safety distance
//! (`wall_min_distance_over_d`, fluid-isph.md §4.3 item 8) is put back at that distance by the
//! same safety net the step uses ([`Walls::enforce_min_distance`]); its initial velocity is not
//! touched. Resolved-body particles stay on their lattice (they are a fixed solid).
//!
//! The reference density is not changed: ρ̂ stays normalised by the perfect-lattice kernel sum
//! (fluid-isph.md §2.3, the ρ0 trap), so the jittered set is a perturbation of the rest state
//! that the PPE and the density relaxation remove, not a new rest state. (Normalising by the
//! mean kernel sum of the jittered set would make the disorder's spurious compression the
//! reference, and a later return toward order would read as expansion.)

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};

use crate::error::{FluidError, invalid};
use crate::setup::NewParticle;
use crate::walls::Walls;

/// Uniform sample in [−1, 1) from the top 53 bits of one 64-bit draw (exact in f64, the
/// same on every platform).
fn symmetric_unit(rng: &mut ChaCha8Rng) -> f64 {
    let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    2.0 * u - 1.0
}

/// Displaces the fluid particles of `particles` by up to ±`jitter_over_d`·`d` per axis (see the
/// module doc). Returns how many were moved back to the wall safety distance. Refuses (naming
/// `initial_jitter_over_d`) a displacement that would leave a particle inside solid after
/// that correction.
pub(crate) fn apply(
    particles: &mut [NewParticle],
    d: f64,
    jitter_over_d: f64,
    seed: u64,
    walls: &Walls,
) -> Result<usize, FluidError> {
    if jitter_over_d == 0.0 {
        return Ok(0);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let amp = jitter_over_d * d;
    let mut clamped = 0;
    for (i, p) in particles.iter_mut().enumerate() {
        if p.body.is_some() {
            continue;
        }
        let mut x = p.x;
        for c in &mut x {
            *c += amp * symmetric_unit(&mut rng);
        }
        let mut v = p.v;
        if walls.enforce_min_distance(&mut x, &mut v).acted {
            clamped += 1;
        }
        if walls.in_solid(x) {
            return Err(invalid(
                "initial_jitter_over_d",
                jitter_over_d,
                &format!(
                    "puts fluid particle {i} (lattice position {:?} m) inside a wall at {x:?} m",
                    p.x
                ),
            ));
        }
        p.x = x;
    }
    Ok(clamped)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stream is ChaCha8 (RFC 7539 core, 8 rounds) seeded through `seed_from_u64`: the same
    /// seed gives the same samples, another seed others, and the samples are uniform on
    /// [−1, 1): mean 0 ± 4σ/√n and variance 1/3 within 1 % for n = 100 000.
    #[test]
    fn chacha_samples_are_reproducible_and_uniform() {
        let draw = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            (0..100_000)
                .map(|_| symmetric_unit(&mut rng))
                .collect::<Vec<_>>()
        };
        let a = draw(7);
        assert_eq!(a, draw(7));
        assert_ne!(a[..10], draw(8)[..10]);
        let n = a.len() as f64;
        let mean = a.iter().sum::<f64>() / n;
        let var = a.iter().map(|u| (u - mean).powi(2)).sum::<f64>() / n;
        assert!(a.iter().all(|u| (-1.0..1.0).contains(u)));
        assert!(mean.abs() < 4.0 * (1.0f64 / 3.0 / n).sqrt(), "{mean}");
        assert!((var - 1.0 / 3.0).abs() < 0.01 / 3.0, "{var}");
    }
}
