//! Checkpoint and restart of the fluid, bit for bit: [`Fluid::save_state`] encodes the state
//! after the steps done so far, [`Fluid::restore`] builds the fluid of the same case again and
//! puts that state back, so that stepping the restored fluid gives results bitwise identical to
//! stepping the original (the same particle arrays, [`crate::StepStats`] but the timings, body
//! forces and probes). The bytes are encoded with `protocol::codec` (serde); the runtime frames
//! and checksums them (`protocol::checkpoint`).
//!
//! # What is saved, what is rebuilt
//!
//! Saved ([`FluidState`]), because the next step reads it and nothing else gives it back:
//! - the particle arrays in their current (cell-sorted, changing) order: x, v, p, p_prev (the
//!   history of the extrapolated PPE guess), λ, the free-surface flags, id, kind, ρ̂, and the
//!   pending point-reaction forces (`body_force`, as the list of its non-zero entries: it is
//!   zero between steps unless reactions were set before the save);
//! - the clock (time, step), the resolved bodies' forces of the last step (read by the probes),
//!   the initial volume, and the number of sample points skipped since the last step (reported
//!   by the next step's statistics);
//! - the Verlet state (`neighbours::verlet`): the positions of the last sort and search (x_ref),
//!   whether the next step must search, and the search count;
//! - the reaction-induced field (`crate::self_induced`: δv, δx, δp in the particle order),
//!   when the run keeps them.
//!
//! Rebuilt by [`Fluid::new`] from the case: walls, grid, kernel, parameters, the lattice sums,
//! the face quadratures of walled bodies, the body names.
//!
//! Rebuilt exactly from the saved state (so the file holds no lists):
//! - the cells: between two sorts the particle order does not change, and the last sort was at
//!   the positions x_ref (x itself without a skin, where every step sorts), so the stable
//!   counting sort of x_ref is the identity and gives the cells of that sort
//!   (`CellList::rebuild_sorted`; a payload whose particles are not in that order is refused);
//! - the Verlet candidates (`NeighbourLists`' cand_ptr/cand_col), reused by the steps until the
//!   next search: if the next step does not search, they are searched again with the
//!   positions temporarily set to x_ref, which regenerates the same candidates (the candidate
//!   pass reads only the positions, the cells and the walls); the next step searches anyway
//!   when the save came right after a sort;
//! - the walls near each particle (`near`), from the cells and the current positions, as after
//!   every step; the particles' bounding box for the sampling shortcut.
//!
//! Not saved, because each step recomputes it before reading it: the neighbour rows and images
//! (`NeighbourLists::build` rewrites every row at the start of each step), the `Workspace`
//! arrays (moment matrices, ∇²v, v*, the Dirichlet flags, the assembled PPE, the collision
//! buffers: resized and overwritten by each step), the `BlobGuard` buffers (reset by each call),
//! the `PpeSolver` CG vectors and the multigrid hierarchy (`Multigrid::setup` rebuilds it from the
//! step's matrix; the V-cycle writes its corrections before reading them), and the probes'
//! water labelling (`ProbeWork`, kept for one step only: keyed by the step count, so a fresh one
//! is labelled again with the same result).

use std::borrow::Cow;

use serde::{Deserialize, Serialize};

use crate::error::FluidError;
use crate::fluid::Fluid;
use crate::neighbours::verlet::VerletState;
use crate::particles::ParticleKind;
use crate::self_induced::InducedField;
use crate::setup::FluidSetup;

/// Version of the payload layout; bumped when [`FluidState`] changes.
const FORMAT: u32 = 2;

/// The saved state (module docs). Borrowed on save (no copy of the arrays), owned on restore.
/// bincode is not self-describing: fields are only ever appended, with a new [`FORMAT`].
#[derive(Debug, Serialize, Deserialize)]
struct FluidState<'a> {
    format: u32,
    /// What the state must fit: particle diameter (m), cell grid, Verlet skin (m), bodies.
    particle_diameter_m: f64,
    grid_dims: [u64; 3],
    skin_m: f64,
    n_bodies: u64,
    time_s: f64,
    step: u64,
    initial_volume_m3: f64,
    samples_skipped: u64,
    x: Cow<'a, [[f64; 3]]>,
    v: Cow<'a, [[f64; 3]]>,
    p: Cow<'a, [f64]>,
    p_prev: Cow<'a, [f64]>,
    lambda: Cow<'a, [f64]>,
    free_surface: Cow<'a, [bool]>,
    id: Cow<'a, [u64]>,
    kind: Cow<'a, [ParticleKind]>,
    rho_hat: Cow<'a, [f64]>,
    /// The non-zero entries (by bits) of the pending point-reaction forces: (index, force).
    reactions: Vec<(u32, [f64; 3])>,
    /// Per body: primary, secondary, contact force of the last step, N.
    body_forces: Vec<[[f64; 3]; 3]>,
    /// Positions of the last sort (empty without a skin).
    x_ref: Cow<'a, [[f64; 3]]>,
    search_next: bool,
    searches: u64,
    /// The reaction-induced field (δv, δx, δp), when kept (format 2).
    induced: Option<InducedState<'a>>,
}

/// The reaction-induced field of [`FluidState`].
#[derive(Debug, Serialize, Deserialize)]
struct InducedState<'a> {
    v: Cow<'a, [[f64; 3]]>,
    x: Cow<'a, [[f64; 3]]>,
    p: Cow<'a, [f64]>,
}

/// A checkpoint error.
fn refused(reason: impl Into<String>) -> FluidError {
    FluidError::Checkpoint {
        reason: reason.into(),
    }
}

impl Fluid {
    /// Appends the fluid's full state after the steps done so far to `out` (module docs: what
    /// is saved), for [`Fluid::restore`]. The particle arrays are encoded from where they are.
    pub fn save_state(&self, out: &mut Vec<u8>) -> Result<(), FluidError> {
        let p = &self.parts;
        let (x_ref, search_next) = self.verlet.saved();
        let state = FluidState {
            format: FORMAT,
            particle_diameter_m: self.d,
            grid_dims: self.grid.dims.map(|n| n as u64),
            skin_m: self.verlet.skin,
            n_bodies: self.body_forces.len() as u64,
            time_s: self.time,
            step: self.step,
            initial_volume_m3: self.initial_volume,
            samples_skipped: self.sample_bounds.pending_skipped() as u64,
            x: Cow::Borrowed(&p.x),
            v: Cow::Borrowed(&p.v),
            p: Cow::Borrowed(&p.p),
            p_prev: Cow::Borrowed(&p.p_prev),
            lambda: Cow::Borrowed(&p.lambda),
            free_surface: Cow::Borrowed(&p.free_surface),
            id: Cow::Borrowed(&p.id),
            kind: Cow::Borrowed(&p.kind),
            rho_hat: Cow::Borrowed(&p.rho_hat),
            reactions: p
                .body_force
                .iter()
                .enumerate()
                .filter(|(_, f)| f.iter().any(|c| c.to_bits() != 0))
                .map(|(i, f)| (i as u32, *f))
                .collect(),
            body_forces: self
                .body_forces
                .iter()
                .map(|b| [b.primary_n, b.secondary_n, b.contact_n])
                .collect(),
            x_ref: Cow::Borrowed(x_ref),
            search_next,
            searches: self.verlet.searches,
            induced: p.induced.as_ref().map(|f| InducedState {
                v: Cow::Borrowed(&f.v),
                x: Cow::Borrowed(&f.x),
                p: Cow::Borrowed(&f.p),
            }),
        };
        protocol::codec::append_bytes(&state, out)
            .map_err(|e| refused(format!("cannot encode the fluid state: {e}")))
    }

    /// Builds the fluid of `setup` ([`Fluid::new`]: walls, grid, kernel, parameters) and
    /// replaces its dynamic state by `state`, written by [`Fluid::save_state`] for the same
    /// case; stepping it continues bit for bit. A payload that does not decode (truncated,
    /// corrupt) or does not fit the case (particle diameter, grid, skin, bodies, particle count,
    /// ids, kinds, array lengths) is refused with [`FluidError::Checkpoint`].
    pub fn restore(setup: FluidSetup, state: &[u8]) -> Result<Fluid, FluidError> {
        let s: FluidState<'static> = protocol::codec::from_bytes(state)
            .map_err(|e| refused(format!("the fluid state does not decode: {e}")))?;
        if s.format != FORMAT {
            return Err(refused(format!(
                "fluid state format {} (this build reads format {FORMAT})",
                s.format
            )));
        }
        let mut f = Fluid::new(setup)?;
        s.check_fits(&f)?;
        let n = f.parts.len();
        let FluidState {
            x,
            v,
            p,
            p_prev,
            lambda,
            free_surface,
            id,
            kind,
            rho_hat,
            reactions,
            body_forces,
            x_ref,
            search_next,
            searches,
            induced,
            ..
        } = s;
        let parts = &mut f.parts;
        parts.x = x.into_owned();
        parts.v = v.into_owned();
        parts.p = p.into_owned();
        parts.p_prev = p_prev.into_owned();
        parts.lambda = lambda.into_owned();
        parts.free_surface = free_surface.into_owned();
        parts.id = id.into_owned();
        parts.kind = kind.into_owned();
        parts.rho_hat = rho_hat.into_owned();
        parts.induced = induced.map(|f| InducedField {
            v: f.v.into_owned(),
            x: f.x.into_owned(),
            p: f.p.into_owned(),
        });
        parts.body_force.fill([0.0; 3]);
        for (i, force) in reactions {
            let slot = parts.body_force.get_mut(i as usize).ok_or_else(|| {
                refused(format!(
                    "a point-reaction force of particle index {i} (of {n} particles)"
                ))
            })?;
            *slot = force;
        }
        for (b, [primary, secondary, contact]) in f.body_forces.iter_mut().zip(body_forces) {
            b.primary_n = primary;
            b.secondary_n = secondary;
            b.contact_n = contact;
        }
        f.time = s.time_s;
        // The pistons where they were (the walls of `Fluid::new` stand at t = 0).
        f.walls.move_to(f.time);
        f.step = s.step;
        f.initial_volume = s.initial_volume_m3;
        f.sample_bounds
            .set_pending_skipped(s.samples_skipped as usize);
        // The cells of the last sort: at x_ref with a skin, at x without one (every step sorts).
        let mut x_ref = x_ref.into_owned();
        let skin = f.verlet.skin;
        let sorted_at: &[[f64; 3]] = if skin > 0.0 { &x_ref } else { &f.parts.x };
        if !f.cells.rebuild_sorted(&f.grid, sorted_at) {
            return Err(refused(
                "the particles are not in the cell order of their last sort",
            ));
        }
        if skin > 0.0 && !search_next {
            // The next step reuses the candidates of the last search, made at x_ref on these
            // cells: search them again there (the rows and images built with them are rebuilt
            // by the next step).
            std::mem::swap(&mut f.parts.x, &mut x_ref);
            f.update_near_planes();
            f.search_neighbours(true);
            std::mem::swap(&mut f.parts.x, &mut x_ref);
        }
        f.verlet = VerletState::restored(skin, x_ref, search_next, searches);
        f.update_near_planes();
        f.update_sample_bounds();
        Ok(f)
    }
}

impl FluidState<'_> {
    /// Refuses a state that does not fit the freshly built fluid `f` of the case.
    fn check_fits(&self, f: &Fluid) -> Result<(), FluidError> {
        let mismatch = |what: &str, saved: String, case: String| {
            Err(refused(format!(
                "the fluid state is of another case: {what} {saved} in the checkpoint, {case} in \
                 the case"
            )))
        };
        if self.particle_diameter_m.to_bits() != f.d.to_bits() {
            return mismatch(
                "particle diameter (m)",
                format!("{:?}", self.particle_diameter_m),
                format!("{:?}", f.d),
            );
        }
        // The skin first: it sets the cells' edge, so the grid differs too.
        if self.skin_m.to_bits() != f.verlet.skin.to_bits() {
            return mismatch(
                "neighbour skin (m)",
                format!("{:?}", self.skin_m),
                format!("{:?}", f.verlet.skin),
            );
        }
        let dims = f.grid.dims.map(|n| n as u64);
        if self.grid_dims != dims {
            return mismatch(
                "cell grid",
                format!("{:?}", self.grid_dims),
                format!("{dims:?}"),
            );
        }
        let bodies = f.body_forces.len();
        if self.n_bodies != bodies as u64 || self.body_forces.len() != bodies {
            return mismatch(
                "resolved bodies",
                format!("{} ({} forces)", self.n_bodies, self.body_forces.len()),
                bodies.to_string(),
            );
        }
        let n = f.parts.len();
        if self.id.len() != n {
            return mismatch("particles", self.id.len().to_string(), n.to_string());
        }
        let refs = if f.verlet.skin > 0.0 { n } else { 0 };
        for (what, len, want) in [
            ("x", self.x.len(), n),
            ("v", self.v.len(), n),
            ("p", self.p.len(), n),
            ("p_prev", self.p_prev.len(), n),
            ("lambda", self.lambda.len(), n),
            ("free_surface", self.free_surface.len(), n),
            ("kind", self.kind.len(), n),
            ("rho_hat", self.rho_hat.len(), n),
            ("x_ref", self.x_ref.len(), refs),
        ]
        .into_iter()
        .chain(self.induced.iter().flat_map(|f| {
            [
                ("induced v", f.v.len(), n),
                ("induced x", f.x.len(), n),
                ("induced p", f.p.len(), n),
            ]
        })) {
            if len != want {
                return Err(refused(format!(
                    "corrupt fluid state: `{what}` has {len} entries, {want} expected"
                )));
            }
        }
        // Particle counts per kind (water, each body), then every id's kind.
        let slot = |k: ParticleKind| match k {
            ParticleKind::Fluid => 0,
            ParticleKind::Solid(b) => b as usize + 1,
        };
        let mut saved = vec![0usize; bodies + 1];
        for &k in self.kind.iter() {
            match saved.get_mut(slot(k)) {
                Some(c) => *c += 1,
                None => return Err(refused(format!("corrupt fluid state: particle kind {k:?}"))),
            }
        }
        let mut case = vec![0usize; bodies + 1];
        for &k in &f.parts.kind {
            case[slot(k)] += 1;
        }
        for (b, (s, c)) in saved.iter().zip(&case).enumerate() {
            if s != c {
                let what = match b {
                    0 => "water particles".to_string(),
                    b => format!("particles of body `{}`", f.body_names[b - 1]),
                };
                return mismatch(&what, s.to_string(), c.to_string());
            }
        }
        let mut kind_of = vec![None; n];
        for (&id, &k) in f.parts.id.iter().zip(&f.parts.kind) {
            kind_of[id as usize] = Some(k);
        }
        for (&id, &k) in self.id.iter().zip(self.kind.iter()) {
            let fresh = kind_of.get_mut(id as usize).and_then(Option::take);
            match fresh {
                Some(c) if c == k => {}
                Some(c) => {
                    return mismatch(
                        &format!("particle id {id} is"),
                        format!("{k:?}"),
                        format!("{c:?}"),
                    );
                }
                None => {
                    return Err(refused(format!(
                        "corrupt fluid state: particle id {id} is not one of the case's ids \
                         0..{n} or appears twice"
                    )));
                }
            }
        }
        Ok(())
    }
}
