//! Sub-stepping inside one coupling window: when a step is refused because a node would rotate by
//! more than `params.rotation_increment_limit_rad` (the one-step Newmark update of
//! `structure-asigauss.md` §3.1 moves nodes along the tangent of a rotation and gains spurious
//! strain energy when the increment is large, see [`crate::AsiGaussParams`]), the window is
//! advanced in halved steps instead, with the window's loads held. A piece that snaps back after a
//! fracture spins fast for a few steps; halving the step there keeps the run going where a fixed
//! step would have to stop it.

use crate::error::StructureError;
use crate::setup::PointLoad;
use crate::structure::Structure;
use crate::views::StepStats;

/// What [`Structure::step_subdivided`] did in one window.
#[derive(Debug, Clone)]
pub struct WindowStats {
    /// The stats of the window's last step, with the phase times summed over all its steps and
    /// the largest increments over all its steps.
    pub last: StepStats,
    /// Steps taken (1 when the window needed no halving).
    pub steps: u32,
    /// The smallest step taken, s.
    pub min_dt_s: f64,
}

impl Structure {
    /// Advances by `dt` (t_n → t_n + dt) with the window's point loads: one step, or, where a step
    /// is refused with [`StructureError::RotationIncrement`] (the state is unchanged then), steps
    /// halved up to `max_halvings` times until the window is covered. Any other error, or a
    /// rotation increment still too large at the smallest step, is returned.
    pub fn step_subdivided(
        &mut self,
        dt: f64,
        loads: &[PointLoad],
        max_halvings: u32,
    ) -> Result<WindowStats, StructureError> {
        let first_step = self.step;
        let invalid = move || StructureError::InvalidArgument {
            quantity: "dt".into(),
            value: dt.to_string(),
            reason: "time step must be finite and positive".into(),
            step: first_step,
        };
        if !(dt.is_finite() && dt > 0.0) {
            return Err(invalid());
        }
        let min_h = dt / f64::from(1u32 << max_halvings.min(20));
        let end = self.time_s() + dt;
        let mut h = dt;
        let mut acc: Option<WindowStats> = None;
        while end - self.time_s() > 1e-9 * dt {
            let step_h = h.min(end - self.time_s());
            match self.step(step_h, loads) {
                Ok(s) => {
                    acc = Some(match acc {
                        None => WindowStats {
                            last: s,
                            steps: 1,
                            min_dt_s: step_h,
                        },
                        Some(w) => WindowStats {
                            steps: w.steps + 1,
                            min_dt_s: w.min_dt_s.min(step_h),
                            last: StepStats {
                                wall_s: w.last.wall_s + s.wall_s,
                                assembly_s: w.last.assembly_s + s.assembly_s,
                                factorization_s: w.last.factorization_s + s.factorization_s,
                                solve_s: w.last.solve_s + s.solve_s,
                                update_s: w.last.update_s + s.update_s,
                                contact_s: w.last.contact_s + s.contact_s,
                                fractures: w.last.fractures + s.fractures,
                                hinges_formed: w.last.hinges_formed + s.hinges_formed,
                                hinges_unloaded: w.last.hinges_unloaded + s.hinges_unloaded,
                                max_increment_m: w.last.max_increment_m.max(s.max_increment_m),
                                max_rotation_increment_rad: w
                                    .last
                                    .max_rotation_increment_rad
                                    .max(s.max_rotation_increment_rad),
                                ..s
                            },
                        },
                    });
                }
                Err(StructureError::RotationIncrement { .. }) if step_h > min_h * (1.0 + 1e-9) => {
                    h = 0.5 * step_h;
                }
                Err(e) => return Err(e),
            }
        }
        // dt > 0, so at least one step ran
        acc.ok_or_else(invalid)
    }
}
