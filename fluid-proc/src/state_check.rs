//! Checks of the particle state before a step, and fault injection for tests
//! (`protocol::fault`, `COSIM_FAULT=velocity_nan@<step>`).

use rayon::prelude::*;

use crate::error::FluidError;
use crate::fluid::Fluid;

impl Fluid {
    /// Refuses to step from a state with a non-finite position or velocity, naming the particle:
    /// a NaN must be reported where it is, not as the failure of the pressure solve it would
    /// cause a few operations later.
    pub(crate) fn check_finite(&self, step: u64) -> Result<(), FluidError> {
        let p = &self.parts;
        let bad = (0..p.len())
            .into_par_iter()
            .find_first(|&i| !(p.x[i].iter().chain(p.v[i].iter()).all(|c| c.is_finite())));
        match bad {
            Some(i) => Err(FluidError::NonFinite {
                step,
                quantity: "velocity or position",
                particle_id: p.id[i],
            }),
            None => Ok(()),
        }
    }

    /// Sets the velocity of the particle stored first to NaN, so that the next step must stop
    /// with [`FluidError::NonFinite`]. For fault-injection tests only.
    pub fn inject_nan_velocity(&mut self) {
        if let Some(v) = self.parts.v.first_mut() {
            v[0] = f64::NAN;
        }
    }
}
