//! Quasi-static solution for the verification cases: Newton iterations on the same element kinematics,
//! plasticity and geometric nonlinearity as the dynamic step (`structure-asigauss.md` §3.3 "optional:
//! ... iterations ... for static/benchmark runs"), and a plastic-collapse search by load control with
//! bisection (the collapse load is the largest load factor with an equilibrium state; hinge formations
//! are bracketed the same way).
//!
//! The static load of factor lambda is: self-weight (full) + lambda * (sum of the prescribed loads' force
//! vectors, their time histories ignored). Contact and fracture are not evaluated in the static solver.

use crate::error::StructureError;
use crate::integration::kinematics::{advance, refresh_integration_points};
use crate::loads::{add_gravity, add_prescribed};
use crate::params::{CollapseSearchParams, StaticSolveParams};
use crate::solve::assembly::{assemble_internal_force, compute_element_matrices};
use crate::structure::Structure;

/// Result of one static load level.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticReport {
    /// Load factor reached.
    pub load_factor: f64,
    /// Newton iterations used.
    pub iterations: usize,
    /// Final |r| / max(|F|, 1 N).
    pub relative_residual: f64,
    /// Plastic hinges in the equilibrium state.
    pub plastic_hinges: usize,
}

/// A hinge formation found by [`Structure::find_collapse_load_factor`].
#[derive(Debug, Clone, PartialEq)]
pub struct HingeEvent {
    /// Load factor at which the hinge was present first (bracketed to `min_increment`).
    pub load_factor: f64,
    /// Element id carrying the hinge.
    pub element_id: u64,
    /// Original member index.
    pub member: usize,
    /// Position of the hinge (element end node), m.
    pub position_m: [f64; 3],
}

/// Result of a collapse search.
#[derive(Debug, Clone, PartialEq)]
pub struct CollapseReport {
    /// Largest load factor with an equilibrium state (within `min_increment` of the collapse load).
    pub collapse_load_factor: f64,
    /// Load factor of the first hinge, if any formed.
    pub first_hinge_load_factor: Option<f64>,
    /// Hinge formations in order.
    pub hinges: Vec<HingeEvent>,
    /// Accepted load levels.
    pub levels: usize,
}

impl Structure {
    fn static_load(&self, load_factor: f64, out: &mut [f64]) {
        out.iter_mut().for_each(|x| *x = 0.0);
        add_gravity(&self.model, &self.gravity, out);
        add_prescribed(&self.model, &self.prescribed, 0.0, Some(load_factor), out);
    }

    /// Newton iterations to the equilibrium at `load_factor`, starting from the current state. On success
    /// the state is replaced (velocities and accelerations set to zero); on failure it is unchanged.
    pub fn solve_static(
        &mut self,
        load_factor: f64,
        params: &StaticSolveParams,
    ) -> Result<StaticReport, StructureError> {
        let n = 6 * self.model.nodes.len();
        let mut f = vec![0.0; n];
        self.static_load(load_factor, &mut f);
        let f_norm = (0..n)
            .filter(|&i| !self.system.is_fixed(i))
            .map(|i| f[i] * f[i])
            .sum::<f64>()
            .sqrt();
        let scale = f_norm.max(1.0);
        let conv = self.state.clone();
        let mut trial = conv.clone();
        let mut total = vec![0.0; n];
        let mut r = vec![0.0; n];
        let mut mats = std::mem::take(&mut self.mats);
        let mut rel = f64::INFINITY;
        let mut small_correction = false;
        let result = (|| {
            for iter in 0..=params.max_iterations {
                trial.clone_from(&conv);
                advance(
                    &self.model,
                    &self.params,
                    &conv,
                    &total,
                    &mut trial,
                    &mut self.scratch,
                );
                compute_element_matrices(
                    &self.model,
                    &trial,
                    self.params.geometric_nonlinearity,
                    false,
                    &mut mats,
                );
                assemble_internal_force(&self.model, &mats, &mut r);
                let mut rn = 0.0;
                for i in 0..n {
                    r[i] = if self.system.is_fixed(i) {
                        0.0
                    } else {
                        f[i] - r[i]
                    };
                    rn += r[i] * r[i];
                }
                rel = rn.sqrt() / scale;
                if !rel.is_finite() {
                    break;
                }
                if rel <= params.relative_tolerance || small_correction {
                    return Ok(iter);
                }
                if iter == params.max_iterations {
                    break;
                }
                let r0 = r.clone();
                self.tangent_solve(&mats, &mut r, load_factor)?;
                if iter == 0 {
                    // Predictor with unloading (structure-asigauss.md §2.5): the tangent of the converged
                    // state keeps every hinge plastic, so an unloading step would rotate the hinges
                    // freely and overshoot into reversed yielding. Hinges that unload under the predicted
                    // increment get their elastic ASI-Gauss stiffness (as in `advance`), and the
                    // predictor is solved again.
                    let mut pred = conv.clone();
                    for _ in 0..3 {
                        advance(
                            &self.model,
                            &self.params,
                            &conv,
                            &r,
                            &mut trial,
                            &mut self.scratch,
                        );
                        let mut changed = false;
                        for (e, &u) in self.scratch.unloaded.iter().enumerate() {
                            if u && pred.elems[e].hinge.is_some() {
                                pred.elems[e].hinge = None;
                                changed = true;
                            }
                        }
                        if !changed {
                            break;
                        }
                        refresh_integration_points(&self.model, &mut pred);
                        compute_element_matrices(
                            &self.model,
                            &pred,
                            self.params.geometric_nonlinearity,
                            false,
                            &mut mats,
                        );
                        r.copy_from_slice(&r0);
                        self.tangent_solve(&mats, &mut r, load_factor)?;
                    }
                }
                if !r.iter().all(|x| x.is_finite()) {
                    break;
                }
                let mut corr = 0.0f64;
                let mut acc = 0.0f64;
                for i in 0..n {
                    total[i] += r[i];
                    corr = corr.max(r[i].abs());
                    acc = acc.max(total[i].abs());
                }
                small_correction = corr <= params.correction_tolerance * acc;
            }
            Err(StructureError::StaticNonConvergence {
                load_factor,
                iterations: params.max_iterations,
                relative_residual: rel,
            })
        })();
        self.mats = mats;
        let iterations = match result {
            Ok(iterations) => iterations,
            Err(e) => {
                // the element matrices were overwritten by the trial states: back to the unchanged
                // state's, as a step after the failed solve (or a checkpoint) expects
                self.refresh_element_matrices();
                return Err(e);
            }
        };
        self.state = trial;
        self.v.iter_mut().for_each(|x| *x = 0.0);
        self.a.iter_mut().for_each(|x| *x = 0.0);
        self.refresh_element_matrices();
        self.rebase_energy();
        Ok(StaticReport {
            load_factor,
            iterations,
            relative_residual: rel,
            plastic_hinges: self.plastic_hinge_count(),
        })
    }

    /// Solves K_t x = r in place with the element tangents `mats` (fixed DOFs: zero).
    fn tangent_solve(
        &mut self,
        mats: &crate::solve::assembly::ElementMatrices,
        r: &mut [f64],
        load_factor: f64,
    ) -> Result<(), StructureError> {
        self.system.clear();
        for e in 0..self.model.elements.len() {
            self.system.add_element(e, &mats.tangent[e], 1.0);
        }
        self.system.set_fixed_diagonal();
        self.system
            .factorize()
            .map_err(|reason| StructureError::Mechanism {
                load_factor,
                reason,
            })?;
        self.system.solve_in_place(r);
        Ok(())
    }

    /// Load-controlled search for the plastic collapse load factor: increments that fail to converge (no
    /// equilibrium beyond the collapse load; or a singular tangent: a mechanism) are halved until they are below
    /// `min_increment`; increments that form hinges are halved the same way, so every hinge formation is
    /// bracketed to `min_increment`. Starts from the current state (usually unloaded).
    pub fn find_collapse_load_factor(
        &mut self,
        params: &CollapseSearchParams,
    ) -> Result<CollapseReport, StructureError> {
        let mut lambda = 0.0;
        let mut inc = params.initial_increment;
        let mut hinges: Vec<HingeEvent> = Vec::new();
        let mut levels = 0;
        loop {
            if lambda + inc > params.max_load_factor {
                return Err(StructureError::StaticNonConvergence {
                    load_factor: lambda + inc,
                    iterations: 0,
                    relative_residual: f64::NAN,
                });
            }
            let snapshot = self.state.clone();
            match self.solve_static(lambda + inc, &params.newton) {
                Ok(_) => {
                    let new: Vec<usize> = (0..self.state.elems.len())
                        .filter(|&e| {
                            self.state.elems[e].hinge.is_some() && snapshot.elems[e].hinge.is_none()
                        })
                        .collect();
                    if !new.is_empty() && inc > params.min_increment {
                        self.state = snapshot;
                        self.refresh_element_matrices();
                        self.rebase_energy();
                        inc *= 0.5;
                        continue;
                    }
                    lambda += inc;
                    levels += 1;
                    for e in new {
                        let el = &self.model.elements[e];
                        let h = self.state.elems[e].hinge.expect("new hinge");
                        hinges.push(HingeEvent {
                            load_factor: lambda,
                            element_id: el.id,
                            member: el.member,
                            position_m: self.state.nodes[el.nodes[h.node_slot()]].pos.into(),
                        });
                    }
                    inc = (inc * 2.0).min(params.initial_increment);
                }
                Err(_) if inc > params.min_increment => inc *= 0.5,
                Err(_) => break,
            }
        }
        Ok(CollapseReport {
            collapse_load_factor: lambda,
            first_hinge_load_factor: hinges.first().map(|h| h.load_factor),
            hinges,
            levels,
        })
    }
}
