//! The side-view PNGs of a run (`output.images_at_s`): particles and members at snapshot times.

use crate::case_file::LoadedCase;

/// The side-view images the case asks for (`output.images_at_s`).
pub(super) struct Images {
    /// Windows completed at each image time.
    steps: Vec<u64>,
    dt: f64,
    x_range: (f64, f64),
    z_range: (f64, f64),
    speed_scale: f64,
    particle_diameter_m: f64,
    title: String,
}

impl Images {
    pub(super) fn of(loaded: &LoadedCase) -> Images {
        let case = &loaded.case;
        let dt = case.run.dt_s;
        let (lo, hi) = (case.tank.min_m, case.tank.max_m);
        // colour scale: a dam-break front runs at 2 √(g H) (Ritter), H the tallest water
        let g = case
            .physics
            .gravity_m_s2
            .iter()
            .map(|c| c * c)
            .sum::<f64>()
            .sqrt();
        let h = case
            .fluid
            .iter()
            .flat_map(|f| &f.water)
            .map(|w| w.max_m[2] - lo[2])
            .fold(0.0, f64::max);
        Images {
            steps: case
                .output
                .images_at_s
                .iter()
                .map(|t| (t / dt).round() as u64)
                .collect(),
            dt,
            x_range: (lo[0], hi[0]),
            z_range: (lo[2], hi[2]),
            speed_scale: (2.0 * (g * h).sqrt()).max(0.1),
            particle_diameter_m: case.fluid.as_ref().map_or(0.005, |f| f.particle_diameter_m),
            title: case.title.clone(),
        }
    }

    /// Draws `plots/snapshot_<t>.png` if `completed` is an image time.
    pub(super) fn draw(
        &self,
        completed: u64,
        dir: &std::path::Path,
        particles: &[protocol::wire::ParticleRecord],
        beams: &[protocol::wire::BeamRecord],
    ) -> Result<(), String> {
        if !self.steps.contains(&completed) {
            return Ok(());
        }
        let t = completed as f64 * self.dt;
        let path = dir.join("plots").join(format!("snapshot_{t:.4}s.png"));
        crate::output::plots::side_view(
            &path,
            &crate::output::plots::SideView {
                title: format!("{}  t = {t:.3} s", self.title),
                x_range: self.x_range,
                z_range: self.z_range,
                speed_scale: self.speed_scale,
                particle_diameter_m: self.particle_diameter_m,
                particles,
                beams,
            },
        )
    }
}
