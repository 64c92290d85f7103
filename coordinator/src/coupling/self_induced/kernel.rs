//! The fluid's reaction kernel as the undisturbed-velocity estimate uses it: the radial profile,
//! its enclosed mass, chord integrals and the streamwise response of one spread reaction
//! (docs/coupling.md, "The estimate").

use crate::coupling::hydrodynamics::V3;

/// Radial profile of the kernel with which the fluid spreads a point reaction (paper eq. (24):
/// V_k W(c − x_k) / Σ_j V_j W(c − x_j), which for a filled support is the continuous kernel
/// normalised to unit integral), tabulated on equal steps of r.
#[derive(Debug, Clone, PartialEq)]
pub struct SpreadKernel {
    radius: f64,
    step: f64,
    /// W(r_j), normalised so that ∫ W dV = 1, 1/m³.
    w: Vec<f64>,
    /// M(r_j) = ∫_{|y| < r_j} W dV (0 at the centre, 1 at the radius).
    mass: Vec<f64>,
}

/// Points of the Gauss–Legendre rule used for the line integrals of the kernel.
const GAUSS_12: [(f64, f64); 6] = [
    (0.125_233_408_511_468_9, 0.249_147_045_813_402_8),
    (0.367_831_498_998_180_2, 0.233_492_536_538_354_8),
    (0.587_317_954_286_617_4, 0.203_167_426_723_065_9),
    (0.769_902_674_194_304_7, 0.160_078_328_543_346_2),
    (0.904_117_256_370_474_9, 0.106_939_325_995_318_4),
    (0.981_560_634_246_719_3, 0.047_175_336_386_511_8),
];

impl SpreadKernel {
    /// From W at r_j = radius · j/(n − 1), j = 0..n (any positive scale; normalised here).
    pub fn from_profile(radius: f64, profile: &[f64]) -> Result<SpreadKernel, String> {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(format!("kernel radius {radius} m is not a positive length"));
        }
        if profile.len() < 8 {
            return Err(format!(
                "kernel profile has {} values, at least 8 are needed",
                profile.len()
            ));
        }
        if profile.iter().any(|w| !(w.is_finite() && *w >= 0.0)) || profile[0] <= 0.0 {
            return Err("kernel profile must be finite, non-negative and positive at r = 0".into());
        }
        let n = profile.len();
        let step = radius / (n - 1) as f64;
        // M(r) by the trapezoidal rule on 4π r² W(r).
        let mut mass = vec![0.0; n];
        for j in 1..n {
            let (r0, r1) = ((j - 1) as f64 * step, j as f64 * step);
            let f0 = 4.0 * std::f64::consts::PI * r0 * r0 * profile[j - 1];
            let f1 = 4.0 * std::f64::consts::PI * r1 * r1 * profile[j];
            mass[j] = mass[j - 1] + 0.5 * step * (f0 + f1);
        }
        let total = mass[n - 1];
        Ok(SpreadKernel {
            radius,
            step,
            w: profile.iter().map(|w| w / total).collect(),
            mass: mass.iter().map(|m| m / total).collect(),
        })
    }

    /// Wendland C2 of support `radius` (h = radius/2; fluid-proc's default kernel, docs/isph.md
    /// §2.1), tabulated on 257 points.
    pub fn wendland_c2(radius: f64) -> SpreadKernel {
        let n = 257;
        let profile: Vec<f64> = (0..n)
            .map(|j| {
                let q = 2.0 * j as f64 / (n - 1) as f64;
                (1.0 - 0.5 * q).powi(4) * (1.0 + 2.0 * q)
            })
            .collect();
        SpreadKernel::from_profile(radius, &profile).expect("a valid built-in profile")
    }

    /// Support radius, m.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    fn lookup(table: &[f64], step: f64, r: f64, beyond: f64) -> f64 {
        let u = r / step;
        let j = u.floor() as usize;
        if j + 1 >= table.len() {
            return beyond;
        }
        let a = u - j as f64;
        table[j] * (1.0 - a) + table[j + 1] * a
    }

    /// W(r), 1/m³.
    pub(super) fn w(&self, r: f64) -> f64 {
        Self::lookup(&self.w, self.step, r, 0.0)
    }

    /// M(r): the share of the kernel within distance r of its centre.
    pub(super) fn enclosed(&self, r: f64) -> f64 {
        Self::lookup(&self.mass, self.step, r, 1.0)
    }

    /// ∫ W(√(b² + σ²)) dσ over σ ∈ (−∞, upper], 1/m².
    pub(super) fn ray(&self, b2: f64, upper: f64) -> f64 {
        let r2 = self.radius * self.radius;
        if b2 >= r2 {
            return 0.0;
        }
        let a = (r2 - b2).sqrt();
        let hi = upper.min(a);
        if hi <= -a {
            return 0.0;
        }
        let (mid, half) = (0.5 * (hi - a), 0.5 * (hi + a));
        let mut s = 0.0;
        for (x, wt) in GAUSS_12 {
            for sg in [-1.0, 1.0] {
                let sigma = mid + sg * half * x;
                s += wt * self.w((b2 + sigma * sigma).sqrt());
            }
        }
        s * half
    }

    /// The streamwise response vector g of a reaction at `c` seen at `x` for a stream along the
    /// unit `e`: ρ U u'(x)·e = g·R (module docs). `direct` adds the force met along the
    /// upstream ray (the real reaction; its mirror images have only the pressure part).
    pub(super) fn response(&self, x: &V3, c: &V3, e: &V3, direct: bool) -> V3 {
        let rel = x - c;
        let r2 = rel.norm_squared();
        let r = r2.sqrt();
        // −p'/R: −r̂ M(r)/(4π r²) = −rel M(r)/(4π r³), finite (→ 0) at r → 0.
        let mut g = if r > 1e-12 * self.radius {
            rel * (-self.enclosed(r) / (4.0 * std::f64::consts::PI * r2 * r))
        } else {
            V3::zeros()
        };
        if direct {
            let s_par = rel.dot(e);
            g += e * self.ray((r2 - s_par * s_par).max(0.0), s_par);
        }
        g
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PI: f64 = std::f64::consts::PI;

    /// The tabulated Wendland kernel integrates to one and its enclosed mass is monotone.
    #[test]
    fn wendland_table_is_normalised() {
        let k = SpreadKernel::wendland_c2(0.024);
        assert!((k.enclosed(0.024) - 1.0).abs() < 1e-12);
        assert_eq!(k.enclosed(1.0), 1.0);
        // Analytic W(0) = 21/(16π h³), h = 0.012 m; trapezoid error of the normalisation only.
        let w0 = 21.0 / (16.0 * PI * 0.012f64.powi(3));
        assert!((k.w(0.0) / w0 - 1.0).abs() < 1e-4, "{}", k.w(0.0) / w0);
        let mut last = 0.0;
        for j in 0..100 {
            let m = k.enclosed(0.024 * j as f64 / 99.0);
            assert!(m >= last);
            last = m;
        }
    }

    /// The 12-point Gauss rule on chords of the kernel against a fine midpoint sum (tolerance
    /// 2e-3: the linear interpolation of the 257-point table), and the half chord up to the
    /// closest approach against half of it.
    #[test]
    fn ray_integrals_match_a_fine_sum() {
        let k = SpreadKernel::wendland_c2(0.024);
        for b in [0.0, 0.005, 0.015, 0.023] {
            let b2: f64 = b * b;
            let n = 200_000;
            let a = (0.024f64 * 0.024 - b2).sqrt();
            let h = 2.0 * a / n as f64;
            let fine: f64 = (0..n)
                .map(|j| {
                    let s = -a + (j as f64 + 0.5) * h;
                    k.w((b2 + s * s).sqrt()) * h
                })
                .sum();
            let full = k.ray(b2, 1.0);
            assert!((full / fine - 1.0).abs() < 2e-3, "b {b}: {full} vs {fine}");
            let half = k.ray(b2, 0.0);
            // 3e-3: at b = 0.023 m the chord is short and the table's interpolation error
            // relatively larger (2.1e-3 measured).
            assert!(
                (half / (0.5 * fine) - 1.0).abs() < 3e-3,
                "b {b}: {half} vs {fine}"
            );
        }
        assert_eq!(k.ray(0.03f64.powi(2), 0.0), 0.0);
        assert_eq!(k.ray(0.0, -0.03), 0.0);
    }
}
