//! Drag coefficient of a square section against the attack angle (paper Fig. 1; after Seyhan,
//! Sarioglu & Akansu 2018, whose numbers are not in the paper's text).
//!
//! The default table is the synthesis of structure-asigauss.md §5.2 (Lee 1975, Norberg 1993,
//! Igarashi 1984, Knisely 1990 and handbook diamond values; smooth flow, Re 1e4–1e6,
//! accuracy about ±10 %): C_D = 2.10 face-on, a minimum of about 1.55 near 13°, and 2.10 again at
//! 45° when normalised with the side B. Coefficients are always applied with the projected width
//! D_p(α) of the section normal to the flow; a side-based table is converted with
//! C_D,P = C_D,B / (|cos α| + |sin α|), so the force per length is the same either way and the
//! √2 over-prediction at 45° from mixing the two normalisations cannot happen.

use protocol::case::{CdReference, DragTable};

/// Default attack angles, degrees (structure-asigauss.md §5.2).
const DEFAULT_ANGLES_DEG: [f64; 11] = [
    0.0, 5.0, 10.0, 13.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0,
];
/// Default C_D based on the side B (structure-asigauss.md §5.2).
const DEFAULT_CD_SIDE: [f64; 11] = [
    2.10, 1.95, 1.70, 1.55, 1.57, 1.66, 1.76, 1.86, 1.96, 2.05, 2.10,
];

/// C_D(α) of a square section, normalised with the projected width.
#[derive(Debug, Clone, PartialEq)]
pub struct DragCoefficient {
    angles_rad: Vec<f64>,
    cd_projected: Vec<f64>,
    /// Where the table came from, for the run summary.
    pub source: String,
}

impl DragCoefficient {
    /// The default table (see the module docs).
    pub fn default_square() -> Self {
        Self::from_side_based(
            &DEFAULT_ANGLES_DEG,
            &DEFAULT_CD_SIDE,
            "default square-section table, structure-asigauss.md §5.2 (side-based)",
        )
    }

    /// From a case table (already validated: same lengths, increasing angles in [0, 45]).
    pub fn from_table(table: &DragTable) -> Self {
        match table.reference {
            CdReference::Side => Self::from_side_based(
                &table.attack_angle_deg,
                &table.cd,
                "user table from the case (side-based)",
            ),
            CdReference::Projected => DragCoefficient {
                angles_rad: table
                    .attack_angle_deg
                    .iter()
                    .map(|a| a.to_radians())
                    .collect(),
                cd_projected: table.cd.clone(),
                source: "user table from the case (projected-width based)".into(),
            },
        }
    }

    fn from_side_based(angles_deg: &[f64], cd_side: &[f64], source: &str) -> Self {
        let angles_rad: Vec<f64> = angles_deg.iter().map(|a| a.to_radians()).collect();
        let cd_projected = angles_rad
            .iter()
            .zip(cd_side)
            .map(|(a, cd)| cd / (a.cos().abs() + a.sin().abs()))
            .collect();
        DragCoefficient {
            angles_rad,
            cd_projected,
            source: source.into(),
        }
    }

    /// C_D,P at attack angle `alpha_rad` in [0, π/2]: folded onto [0, π/4] by the square's
    /// symmetry (C_D(α) = C_D(90° − α)), then interpolated linearly; held at the table ends.
    pub fn projected(&self, alpha_rad: f64) -> f64 {
        let quarter = std::f64::consts::FRAC_PI_2;
        let a = alpha_rad.abs() % quarter;
        let a = a.min(quarter - a);
        let (xs, ys) = (&self.angles_rad, &self.cd_projected);
        if a <= xs[0] {
            return ys[0];
        }
        for k in 1..xs.len() {
            if a <= xs[k] {
                let w = (a - xs[k - 1]) / (xs[k] - xs[k - 1]);
                return ys[k - 1] + w * (ys[k] - ys[k - 1]);
            }
        }
        ys[ys.len() - 1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Face-on, C_D,P = C_D,B = 2.10 (§5.2 table, α = 0).
    #[test]
    fn face_on_default_is_2_10() {
        let cd = DragCoefficient::default_square();
        assert!((cd.projected(0.0) - 2.10).abs() < 1e-12);
    }

    /// The §5.2 table's third row: C_D,P(45°) = 2.10 / √2 = 1.485, C_D,P(15°) = 1.57 / 1.2247.
    #[test]
    fn side_based_table_converts_to_projected_width() {
        let cd = DragCoefficient::default_square();
        let c45 = cd.projected(45f64.to_radians());
        assert!((c45 - 2.10 / 2f64.sqrt()).abs() < 1e-12, "{c45}");
        let a15 = 15f64.to_radians();
        let c15 = cd.projected(a15);
        assert!(
            (c15 - 1.57 / (a15.cos() + a15.sin())).abs() < 1e-12,
            "{c15}"
        );
    }

    /// The square's symmetry: C_D(α) = C_D(90° − α) = C_D(α + 90°).
    #[test]
    fn square_symmetry_folds_angles() {
        let cd = DragCoefficient::default_square();
        for deg in [3.0, 12.0, 27.0, 41.0] {
            let a = f64::to_radians(deg);
            let b = f64::to_radians(90.0 - deg);
            let c = f64::to_radians(90.0 + deg);
            assert!((cd.projected(a) - cd.projected(b)).abs() < 1e-12);
            assert!((cd.projected(a) - cd.projected(c)).abs() < 1e-12);
        }
    }

    /// The force per unit length C_D,P · D_p is the same whichever normalisation the table uses.
    #[test]
    fn user_tables_in_either_reference_give_the_same_force() {
        let angles = vec![0.0, 20.0, 45.0];
        let side = vec![2.0, 1.6, 2.2];
        let t_side = DragTable {
            attack_angle_deg: angles.clone(),
            cd: side.clone(),
            reference: CdReference::Side,
        };
        let proj: Vec<f64> = angles
            .iter()
            .zip(&side)
            .map(|(a, c)| c / (f64::to_radians(*a).cos() + f64::to_radians(*a).sin()))
            .collect();
        let t_proj = DragTable {
            attack_angle_deg: angles,
            cd: proj,
            reference: CdReference::Projected,
        };
        let (a, b) = (
            DragCoefficient::from_table(&t_side),
            DragCoefficient::from_table(&t_proj),
        );
        for deg in [0.0, 20.0, 45.0] {
            let x = f64::to_radians(deg);
            assert!((a.projected(x) - b.projected(x)).abs() < 1e-12);
        }
    }
}
