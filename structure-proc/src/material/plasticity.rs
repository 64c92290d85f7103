//! Plastic-hinge theory in section forces (`structure-asigauss.md` §2.5): the yield function, the
//! elasto-plastic section stiffness D_ep, the plastic-multiplier test for unloading, and the return to
//! the yield surface.
//!
//! Yield function (Isobe-group resultant form, §2.5, tag K: recollection; the seed does not print it):
//! f(sigma) = (N/N_0)^2 + (M_x/M_x0)^2 + (M_y/M_y0)^2 [+ (M_z/M_z0)^2] - 1.
//! It is a homogeneous quadratic g(sigma) - 1, so scaling the yielding components by 1/sqrt(g) returns a
//! state to the surface exactly (§2.5 "drift correction").

use crate::element::timoshenko::Mat6;

/// Components of the section-force vector that enter the yield function (N, M_x, M_y, M_z).
const YIELD_COMPONENTS: [usize; 4] = [0, 3, 4, 5];

/// The resultant yield function of one section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct YieldSurface {
    /// Capacities in section-force order (N_0, -, -, M_x0, M_y0, M_z0).
    pub capacities: [f64; 6],
    /// Whether the torsional term counts.
    pub include_torsion: bool,
}

impl YieldSurface {
    fn active(&self, k: usize) -> bool {
        k != 5 || self.include_torsion
    }

    /// g(sigma) = f + 1 (sum of squared capacity ratios).
    pub fn g(&self, sigma: &[f64; 6]) -> f64 {
        YIELD_COMPONENTS
            .iter()
            .filter(|&&k| self.active(k))
            .map(|&k| (sigma[k] / self.capacities[k]).powi(2))
            .sum()
    }

    /// f(sigma); >= 0 means yielding.
    pub fn f(&self, sigma: &[f64; 6]) -> f64 {
        self.g(sigma) - 1.0
    }

    /// Gradient phi = df/dsigma.
    pub fn gradient(&self, sigma: &[f64; 6]) -> [f64; 6] {
        let mut phi = [0.0; 6];
        for &k in &YIELD_COMPONENTS {
            if self.active(k) {
                phi[k] = 2.0 * sigma[k] / self.capacities[k].powi(2);
            }
        }
        phi
    }

    /// Scales the yielding components onto f = 0 when f > 0 (homogeneous quadratic: exact).
    pub fn return_to_surface(&self, sigma: &mut [f64; 6]) {
        let g = self.g(sigma);
        if g > 1.0 {
            let a = 1.0 / g.sqrt();
            for &k in &YIELD_COMPONENTS {
                if self.active(k) {
                    sigma[k] *= a;
                }
            }
        }
    }
}

/// Elasto-plastic section stiffness of perfect plasticity with associated flow:
/// D_ep = D - (D phi)(D phi)^T / (phi^T D phi) (`structure-asigauss.md` §2.5). `d` is the diagonal of D.
pub fn elasto_plastic_d(d: &[f64; 6], phi: &[f64; 6]) -> Mat6 {
    let mut out = Mat6::from_diagonal(&nalgebra::SVector::<f64, 6>::from(*d));
    let dphi: [f64; 6] = std::array::from_fn(|k| d[k] * phi[k]);
    let denom: f64 = (0..6).map(|k| phi[k] * dphi[k]).sum();
    if denom > 0.0 {
        for i in 0..6 {
            for j in 0..6 {
                out[(i, j)] -= dphi[i] * dphi[j] / denom;
            }
        }
    }
    out
}

/// Plastic multiplier rate sign: phi^T D de (§2.5: d lambda = phi^T D de / (phi^T D phi)); negative means
/// elastic unloading of the hinge.
pub fn plastic_multiplier_numerator(d: &[f64; 6], phi: &[f64; 6], de: &[f64; 6]) -> f64 {
    (0..6).map(|k| phi[k] * d[k] * de[k]).sum()
}

/// Section-force increment D_ep de for a plastic hinge (applied to the full vector).
pub fn plastic_increment(d: &[f64; 6], phi: &[f64; 6], de: &[f64; 6]) -> [f64; 6] {
    let dep = elasto_plastic_d(d, phi);
    let v = dep * nalgebra::SVector::<f64, 6>::from(*de);
    std::array::from_fn(|k| v[k])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn surface() -> YieldSurface {
        YieldSurface {
            capacities: [100.0, 0.0, 0.0, 10.0, 20.0, 5.0],
            include_torsion: true,
        }
    }

    #[test]
    fn return_map_lands_on_surface_and_keeps_shear() {
        let y = surface();
        let mut s = [80.0, 3.0, -4.0, 9.0, -15.0, 2.0];
        assert!(y.f(&s) > 0.0);
        y.return_to_surface(&mut s);
        assert!(y.f(&s).abs() < 1e-14);
        assert_eq!((s[1], s[2]), (3.0, -4.0));
    }

    /// D_ep maps any strain increment to a force increment tangent to the yield surface
    /// (phi . D_ep de = 0: perfect plasticity), and leaves the shear forces elastic.
    #[test]
    fn elasto_plastic_stiffness_is_tangent_to_surface() {
        let y = surface();
        let d = [1e4, 3e3, 3e3, 2e2, 3e2, 1e2];
        let sigma = [60.0, 0.0, 0.0, 6.0, 8.0, 1.0];
        let phi = y.gradient(&sigma);
        let de = [1e-3, 2e-3, -1e-3, 0.5e-2, -0.2e-2, 0.1e-2];
        let ds = plastic_increment(&d, &phi, &de);
        let along: f64 = (0..6).map(|k| phi[k] * ds[k]).sum();
        let scale: f64 = (0..6).map(|k| (phi[k] * d[k] * de[k]).abs()).sum();
        assert!(along.abs() < 1e-12 * scale);
        assert!((ds[1] - d[1] * de[1]).abs() < 1e-15 && (ds[2] - d[2] * de[2]).abs() < 1e-15);
    }
}
