//! Verlet neighbour lists (Verlet 1967; the skin method of molecular dynamics, e.g. Allen &
//! Tildesley, *Computer Simulation of Liquids*, §5.3): the pair lists hold every pair within
//! r_e + skin at the last build and are reused while no particle has moved more than half the
//! skin since; then every pair closer than r_e now was closer than r_e + skin at the build, so
//! no interaction is missed. Kernel values are recomputed every step from the current
//! positions, and a pair beyond r_e contributes exactly 0 through the kernel's compact support,
//! so the physics is that of a fresh list. Between builds the particles are not re-sorted by
//! cell (the lists index them); the cells are edges r_e + skin, so the stale cell of a particle
//! is still within one cell of every point it interacts with (the 27-cell searches of the
//! sampling and the reactions stay exact, and so does the multigrid's 27-point stencil).
//! Wall images are recomputed every step (they depend on the current positions).

use rayon::prelude::*;

use super::periodic::Periodic;
use crate::linalg3::{norm2, sub};

/// Reference positions of the last build and whether the next build must search.
#[derive(Debug, Default)]
pub(crate) struct VerletState {
    /// Skin, m (0: search every step, the lists of radius r_e).
    pub skin: f64,
    x_ref: Vec<[f64; 3]>,
    search_next: bool,
    /// Pair searches so far.
    pub searches: u64,
}

/// Whether some particle has moved more than `half_skin` from its reference position.
pub(crate) fn moved_beyond(x: &[[f64; 3]], x_ref: &[[f64; 3]], half_skin: f64) -> bool {
    let h2 = half_skin * half_skin;
    x.len() != x_ref.len()
        || x.par_iter()
            .zip(x_ref.par_iter())
            .any(|(a, b)| norm2(sub(*a, *b)) > h2)
}

impl VerletState {
    /// State right after the particles were sorted into the cells at positions `x`.
    pub fn new(skin: f64, x: &[[f64; 3]]) -> VerletState {
        let mut v = VerletState {
            skin,
            ..Default::default()
        };
        v.sorted(x);
        v
    }

    /// Whether the particles must be re-sorted and the pairs searched again: always without a
    /// skin, else when a particle has moved more than skin/2 since the last build.
    pub fn needs_rebuild(&self, x: &[[f64; 3]]) -> bool {
        self.skin == 0.0 || moved_beyond(x, &self.x_ref, 0.5 * self.skin)
    }

    /// [`VerletState::needs_rebuild`] with periodic axes: a particle wrapped across the seam
    /// has moved by the minimum image of its displacement, not by a period.
    pub fn needs_rebuild_periodic(&self, x: &[[f64; 3]], per: &Periodic) -> bool {
        if !per.any {
            return self.needs_rebuild(x);
        }
        let h2 = 0.25 * self.skin * self.skin;
        self.skin == 0.0
            || x.len() != self.x_ref.len()
            || x.par_iter()
                .zip(self.x_ref.par_iter())
                .any(|(a, b)| norm2(per.min_image(sub(*a, *b))) > h2)
    }

    /// The particles were just sorted into the cells at positions `x`: the next build searches.
    pub fn sorted(&mut self, x: &[[f64; 3]]) {
        if self.skin > 0.0 {
            self.x_ref.clear();
            self.x_ref.extend_from_slice(x);
        }
        self.search_next = true;
    }

    /// The state as saved by a checkpoint (`crate::checkpoint`): the positions of the last
    /// sort (empty without a skin) and whether the next build must search.
    pub fn saved(&self) -> (&[[f64; 3]], bool) {
        (&self.x_ref, self.search_next)
    }

    /// The state of a checkpoint ([`VerletState::saved`] and the search count).
    pub fn restored(
        skin: f64,
        x_ref: Vec<[f64; 3]>,
        search_next: bool,
        searches: u64,
    ) -> VerletState {
        VerletState {
            skin,
            x_ref,
            search_next,
            searches,
        }
    }

    /// Called by a build: returns whether it may reuse the pairs (and records a search
    /// otherwise).
    pub fn take_reuse(&mut self) -> bool {
        let search = std::mem::replace(&mut self.search_next, false);
        if search {
            self.searches += 1;
        }
        !search
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The trigger: a particle displaced by 0.11 d from its reference with a 0.2 d skin
    /// (half-skin 0.1 d) forces a rebuild, 0.09 d does not; without a skin every step
    /// rebuilds; a build right after a sort searches, the next one reuses.
    #[test]
    fn rebuild_triggered_beyond_half_the_skin() {
        let d = 0.01;
        let x0: Vec<[f64; 3]> = (0..1000).map(|i| [i as f64 * d, 0.0, 0.0]).collect();
        let mut v = VerletState::new(0.2 * d, &x0);
        assert!(!v.take_reuse());
        assert!(v.take_reuse());
        let mut x = x0.clone();
        assert!(!v.needs_rebuild(&x));
        x[617][2] += 0.09 * d;
        assert!(!v.needs_rebuild(&x));
        x[617][2] += 0.02 * d;
        assert!(v.needs_rebuild(&x));
        v.sorted(&x);
        assert!(!v.needs_rebuild(&x));
        assert!(!v.take_reuse());
        assert_eq!(v.searches, 2);
        let v0 = VerletState::new(0.0, &x0);
        assert!(v0.needs_rebuild(&x0));
    }
}
