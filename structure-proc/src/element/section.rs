//! Section constants of a solid rectangle and the resulting elastic section stiffness and plastic
//! capacities (`structure-asigauss.md` §2.1, §2.5, §6.5).

use crate::setup::{Material, RectSection};

/// Derived properties of one member's section and material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionProps {
    /// Side along local x', m.
    pub width_m: f64,
    /// Side along local y', m.
    pub depth_m: f64,
    /// Area A, m^2.
    pub area_m2: f64,
    /// Second moment about local x' (bending in the y'z' plane), I_x = w d^3 / 12, m^4.
    pub i_x_m4: f64,
    /// Second moment about local y', I_y = d w^3 / 12, m^4.
    pub i_y_m4: f64,
    /// Saint-Venant torsion constant J, m^4.
    pub j_m4: f64,
    /// Shear correction factor k (both directions).
    pub shear_correction: f64,
    /// Young's modulus, Pa.
    pub e_pa: f64,
    /// Shear modulus G = E / (2 (1 + nu)), Pa.
    pub g_pa: f64,
    /// Density, kg/m^3.
    pub density_kg_m3: f64,
    /// Full plastic capacities (N_0, -, -, M_x0, M_y0, M_z0) in the order of the section-force vector;
    /// `None` for an elastic member.
    pub capacities: Option<[f64; 6]>,
}

impl SectionProps {
    /// Derives the section constants.
    ///
    /// * J of a solid rectangle, a >= b: J = a b^3 [1/3 - 0.21 (b/a)(1 - b^4 / (12 a^4))] (Roark's formula,
    ///   within 0.2 % of the series solution; square: 0.1408 a^4 vs 0.1406 a^4 of `structure-asigauss.md` §2.5).
    /// * Plastic capacities (`structure-asigauss.md` §2.5): N_0 = sigma_y A, M_x0 = sigma_y w d^2 / 4,
    ///   M_y0 = sigma_y d w^2 / 4, torsion by the sand-heap analogy M_z0 = tau_y b^2 (3a - b) / 6 with
    ///   tau_y = sigma_y / sqrt(3) (square: tau_y B^3 / 3).
    pub fn new(section: &RectSection, material: &Material) -> SectionProps {
        let w = section.width_m;
        let d = section.depth_m;
        let a = w.max(d);
        let b = w.min(d);
        let area = w * d;
        let i_x = w * d.powi(3) / 12.0;
        let i_y = d * w.powi(3) / 12.0;
        let j =
            a * b.powi(3) * (1.0 / 3.0 - 0.21 * (b / a) * (1.0 - b.powi(4) / (12.0 * a.powi(4))));
        let g = material.youngs_modulus_pa / (2.0 * (1.0 + material.poisson_ratio));
        let capacities = material.yield_stress_pa.map(|sy| {
            let tau_y = sy / 3f64.sqrt();
            [
                sy * area,
                0.0,
                0.0,
                sy * w * d * d / 4.0,
                sy * d * w * w / 4.0,
                tau_y * b * b * (3.0 * a - b) / 6.0,
            ]
        });
        SectionProps {
            width_m: w,
            depth_m: d,
            area_m2: area,
            i_x_m4: i_x,
            i_y_m4: i_y,
            j_m4: j,
            shear_correction: section.shear_correction.unwrap_or(5.0 / 6.0),
            e_pa: material.youngs_modulus_pa,
            g_pa: g,
            density_kg_m3: material.density_kg_m3,
            capacities,
        }
    }

    /// Diagonal of the elastic section stiffness D = diag(EA, k G A, k G A, E I_x, E I_y, G J)
    /// (`structure-asigauss.md` §2.1).
    pub fn elastic_d(&self) -> [f64; 6] {
        let kga = self.shear_correction * self.g_pa * self.area_m2;
        [
            self.e_pa * self.area_m2,
            kga,
            kga,
            self.e_pa * self.i_x_m4,
            self.e_pa * self.i_y_m4,
            self.g_pa * self.j_m4,
        ]
    }

    /// Mass per unit length, kg/m.
    pub fn mass_per_length(&self) -> f64 {
        self.density_kg_m3 * self.area_m2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The seed's section and material (Table 2; `structure-asigauss.md` §6.9 derived values:
    /// A = 2.5e-3 m^2, I = 5.208e-7 m^4, EI = 41.3 N m^2, M_0 = 186.9 N m, N_0 = 14 950 N, G = 2.832e7 Pa).
    #[test]
    fn seed_prism_section_constants() {
        let s = SectionProps::new(
            &RectSection {
                width_m: 0.05,
                depth_m: 0.05,
                shear_correction: None,
            },
            &Material::seed_table2(),
        );
        assert!((s.area_m2 - 2.5e-3).abs() < 1e-15);
        assert!((s.i_x_m4 / 5.2083e-7 - 1.0).abs() < 1e-4);
        assert!((s.e_pa * s.i_x_m4 - 41.3).abs() < 0.05);
        let c = s.capacities.unwrap();
        assert!((c[3] - 186.875).abs() < 1e-9);
        assert!((c[0] - 14950.0).abs() < 1e-9);
        assert!((s.g_pa / 2.832e7 - 1.0).abs() < 1e-3);
        // J of a square: 0.1406 B^4 (series solution); Roark's fit is within 0.2 %.
        assert!((s.j_m4 / (0.1406 * 0.05f64.powi(4)) - 1.0).abs() < 2e-3);
    }
}
