//! Everything a run writes into its output folder.
//!
//! | file | what |
//! |---|---|
//! | `summary.json` | status, steps, times, timing split, counts, events, the case used |
//! | `forces.csv` | per step and original member: drag, buoyancy, total force, mean sampled velocity |
//! | `probes.csv` | `time_s` and one column per probe |
//! | `coupling.csv` | per step: sub-members, wet sub-members, total drag, reactions sent and applied |
//! | `vtk/fluid_<step>.vtu`, `vtk/structure_<step>.vtu`, `vtk/*.pvd` | snapshots for ParaView |
//! | `plots/*.png` | force and probe histories |
//! | `logs/<role>.log` | what each participant printed |
//! | `checkpoints/step_<n>/` | the last checkpoints, when asked for (`resume`) |

pub mod csv;
pub mod plots;
pub mod reference;
pub mod resume;
pub mod summary;
pub mod vtu;

use std::path::{Path, PathBuf};

use protocol::wire::{BeamRecord, ParticleRecord};

use crate::coupling::MemberTotals;
use crate::coupling::hydrodynamics::V3;
use csv::{Cell, CsvFile};

/// Columns of `forces.csv` required by the case format (more may follow).
pub const FORCE_COLUMNS: [&str; 14] = [
    "time_s",
    "member",
    "drag_x_n",
    "drag_y_n",
    "drag_z_n",
    "buoy_x_n",
    "buoy_y_n",
    "buoy_z_n",
    "fx_n",
    "fy_n",
    "fz_n",
    "mean_vx_m_s",
    "mean_vy_m_s",
    "mean_vz_m_s",
];

/// Error writing an output file.
pub fn io_error(path: &Path, e: impl std::fmt::Display) -> String {
    format!("writing {}: {e}", path.display())
}

/// The header lines of `forces.csv`, `probes.csv` and `coupling.csv`.
fn headers(probe_names: &[String]) -> [Vec<String>; 3] {
    let mut force_header: Vec<String> = FORCE_COLUMNS.iter().map(|s| s.to_string()).collect();
    force_header.extend(
        [
            "wet_length_m",
            "wet_sub_members",
            "sampled_vx_m_s",
            "sampled_vy_m_s",
            "sampled_vz_m_s",
            "self_slowing_m_s",
        ]
        .map(String::from),
    );
    let mut probe_header = vec!["time_s".to_string()];
    probe_header.extend(probe_names.iter().cloned());
    let coupling_header: Vec<String> = [
        "time_s",
        "sub_members",
        "wet_sub_members",
        "drag_x_n",
        "drag_y_n",
        "drag_z_n",
        "reaction_sent_x_n",
        "reaction_sent_y_n",
        "reaction_sent_z_n",
        "reaction_applied_x_n",
        "reaction_applied_y_n",
        "reaction_applied_z_n",
    ]
    .map(String::from)
    .to_vec();
    [force_header, probe_header, coupling_header]
}

/// A series of snapshots of one participant.
struct SnapshotSeries {
    prefix: &'static str,
    entries: Vec<(f64, String)>,
}

impl SnapshotSeries {
    fn new(prefix: &'static str) -> SnapshotSeries {
        SnapshotSeries {
            prefix,
            entries: Vec::new(),
        }
    }

    /// Writes `vtk/<prefix>_<step>.vtu` with `write_vtu` and rewrites `vtk/<prefix>.pvd`.
    fn write(
        &mut self,
        dir: &Path,
        step: u64,
        time_s: f64,
        write_vtu: impl FnOnce(&Path) -> std::io::Result<()>,
    ) -> Result<(), String> {
        let file = format!("{}_{step:06}.vtu", self.prefix);
        self.entries.push((time_s, file.clone()));
        let path = dir.join("vtk").join(file);
        write_vtu(&path).map_err(|e| io_error(&path, e))?;
        let index = dir.join("vtk").join(format!("{}.pvd", self.prefix));
        vtu::write_pvd(&index, &self.entries).map_err(|e| io_error(&index, e))
    }
}

/// The open output files of a run.
pub struct Outputs {
    /// The output folder.
    pub dir: PathBuf,
    forces: CsvFile,
    probes: CsvFile,
    coupling: CsvFile,
    member_names: Vec<String>,
    probe_names: Vec<String>,
    /// (t, fx) per member, for the plot.
    force_history: Vec<Vec<(f64, f64)>>,
    /// (t, value) per probe, for the plots.
    probe_history: Vec<Vec<(f64, f64)>>,
    fluid_vtk: SnapshotSeries,
    structure_vtk: SnapshotSeries,
    /// Reference data of the probes.
    references: Vec<ProbeReference>,
}

/// Reference data attached to a probe column.
struct ProbeReference {
    probe: usize,
    label: String,
    points: Vec<(f64, f64)>,
    window: reference::Window,
}

/// One row of `coupling.csv`.
pub struct CouplingRow {
    /// t_n, s.
    pub time_s: f64,
    /// Sub-members planned.
    pub sub_members: usize,
    /// Wet sub-members.
    pub wet: u32,
    /// Σ drag on the structure, N.
    pub drag: V3,
    /// Σ reactions sent to the fluid, N.
    pub reaction_sent: V3,
    /// Σ reactions the fluid says it applied, N (NaN if not reported).
    pub reaction_applied: V3,
}

impl Outputs {
    /// Creates the folders and opens the CSV files with their headers.
    pub fn create(
        dir: &Path,
        member_names: Vec<String>,
        probe_names: Vec<String>,
    ) -> Result<Outputs, String> {
        Outputs::open(dir, member_names, probe_names, |path, header| {
            CsvFile::create(path, header)
        })
    }

    /// Creates the folders and opens `forces.csv`, `probes.csv` and `coupling.csv` with
    /// `open(path, header)`.
    fn open(
        dir: &Path,
        member_names: Vec<String>,
        probe_names: Vec<String>,
        mut open: impl FnMut(&Path, &[String]) -> std::io::Result<CsvFile>,
    ) -> Result<Outputs, String> {
        for sub in ["vtk", "plots", "logs"] {
            let p = dir.join(sub);
            std::fs::create_dir_all(&p).map_err(|e| io_error(&p, e))?;
        }
        let [force_header, probe_header, coupling_header] = headers(&probe_names);
        let mut open = |name: &str, header: &[String]| {
            let p = dir.join(name);
            open(&p, header).map_err(|e| io_error(&p, e))
        };
        let forces = open("forces.csv", &force_header)?;
        let probes = open("probes.csv", &probe_header)?;
        let coupling = open("coupling.csv", &coupling_header)?;
        Ok(Outputs {
            dir: dir.to_path_buf(),
            forces,
            probes,
            coupling,
            force_history: vec![Vec::new(); member_names.len()],
            probe_history: vec![Vec::new(); probe_names.len()],
            member_names,
            probe_names,
            fluid_vtk: SnapshotSeries::new("fluid"),
            structure_vtk: SnapshotSeries::new("structure"),
            references: Vec::new(),
        })
    }

    /// Attaches reference data to a probe column (ignored if there is no such column).
    pub fn add_reference(
        &mut self,
        probe: &str,
        label: &str,
        points: Vec<(f64, f64)>,
        window: reference::Window,
    ) {
        if let Some(k) = self.probe_names.iter().position(|n| n == probe) {
            self.references.push(ProbeReference {
                probe: k,
                label: label.to_string(),
                points,
                window,
            });
        }
    }

    /// The probe columns, in the order of `probes.csv`.
    pub fn probe_names(&self) -> &[String] {
        &self.probe_names
    }

    /// How each probe with reference data compares with it.
    pub fn reference_comparisons(&self) -> Vec<reference::Comparison> {
        self.references
            .iter()
            .map(|r| {
                let k = r.probe;
                reference::compare(
                    &self.probe_names[k],
                    &r.label,
                    &self.probe_history[k],
                    &r.points,
                    r.window,
                )
            })
            .collect()
    }

    /// Appends the rows of one window to `forces.csv` (one per original member).
    pub fn force_rows(&mut self, time_s: f64, totals: &[MemberTotals]) -> Result<(), String> {
        for (i, t) in totals.iter().enumerate() {
            let f = t.drag + t.buoyancy;
            let v = t.mean_velocity();
            let vs = t.mean_sampled_velocity();
            let cells = [
                Cell::Num(time_s),
                Cell::Text(&self.member_names[i]),
                Cell::Num(t.drag.x),
                Cell::Num(t.drag.y),
                Cell::Num(t.drag.z),
                Cell::Num(t.buoyancy.x),
                Cell::Num(t.buoyancy.y),
                Cell::Num(t.buoyancy.z),
                Cell::Num(f.x),
                Cell::Num(f.y),
                Cell::Num(f.z),
                Cell::Num(v.x),
                Cell::Num(v.y),
                Cell::Num(v.z),
                Cell::Num(t.wet_length),
                Cell::Num(f64::from(t.wet)),
                Cell::Num(vs.x),
                Cell::Num(vs.y),
                Cell::Num(vs.z),
                Cell::Num(t.mean_self_slowing()),
            ];
            self.forces
                .row(&cells)
                .map_err(|e| io_error(&self.dir.join("forces.csv"), e))?;
            self.force_history[i].push((time_s, f.x));
        }
        Ok(())
    }

    /// Appends one row to `probes.csv`.
    pub fn probe_row(&mut self, time_s: f64, values: &[f64]) -> Result<(), String> {
        let mut cells = Vec::with_capacity(values.len() + 1);
        cells.push(Cell::Num(time_s));
        cells.extend(values.iter().map(|v| Cell::Num(*v)));
        self.probes
            .row(&cells)
            .map_err(|e| io_error(&self.dir.join("probes.csv"), e))?;
        for (h, v) in self.probe_history.iter_mut().zip(values) {
            h.push((time_s, *v));
        }
        Ok(())
    }

    /// Appends one row to `coupling.csv`.
    pub fn coupling_row(&mut self, r: &CouplingRow) -> Result<(), String> {
        let cells = [
            Cell::Num(r.time_s),
            Cell::Num(r.sub_members as f64),
            Cell::Num(f64::from(r.wet)),
            Cell::Num(r.drag.x),
            Cell::Num(r.drag.y),
            Cell::Num(r.drag.z),
            Cell::Num(r.reaction_sent.x),
            Cell::Num(r.reaction_sent.y),
            Cell::Num(r.reaction_sent.z),
            Cell::Num(r.reaction_applied.x),
            Cell::Num(r.reaction_applied.y),
            Cell::Num(r.reaction_applied.z),
        ];
        self.coupling
            .row(&cells)
            .map_err(|e| io_error(&self.dir.join("coupling.csv"), e))
    }

    /// Flushes the CSV files (once per window, so every finished window is on disk).
    pub fn flush(&mut self) -> Result<(), String> {
        let dir = &self.dir;
        self.forces
            .flush()
            .map_err(|e| io_error(&dir.join("forces.csv"), e))?;
        self.probes
            .flush()
            .map_err(|e| io_error(&dir.join("probes.csv"), e))?;
        self.coupling
            .flush()
            .map_err(|e| io_error(&dir.join("coupling.csv"), e))
    }

    /// Writes `vtk/fluid_<step>.vtu` and rewrites `vtk/fluid.pvd`.
    pub fn fluid_snapshot(
        &mut self,
        step: u64,
        time_s: f64,
        particles: &[ParticleRecord],
    ) -> Result<(), String> {
        self.fluid_vtk.write(&self.dir, step, time_s, |path| {
            vtu::write_particles(path, particles)
        })
    }

    /// Writes `vtk/structure_<step>.vtu` and rewrites `vtk/structure.pvd`.
    pub fn structure_snapshot(
        &mut self,
        step: u64,
        time_s: f64,
        beams: &[BeamRecord],
    ) -> Result<(), String> {
        self.structure_vtk.write(&self.dir, step, time_s, |path| {
            vtu::write_beams(path, beams)
        })
    }

    /// Writes the PNG plots: the x-force of every member, and one plot per probe.
    pub fn plots(&self) -> Result<Vec<PathBuf>, String> {
        let mut written = Vec::new();
        if !self.member_names.is_empty() && self.force_history.iter().any(|h| !h.is_empty()) {
            let path = self.dir.join("plots").join("forces_x.png");
            let series: Vec<plots::Series<'_>> = self
                .member_names
                .iter()
                .zip(&self.force_history)
                .map(|(n, h)| plots::Series {
                    label: n.clone(),
                    points: h,
                    markers: false,
                })
                .collect();
            plots::line_plot(
                &path,
                "fluid force on members (x)",
                "time (s)",
                "fx (N)",
                &series,
            )?;
            written.push(path);
        }
        for (k, (name, history)) in self.probe_names.iter().zip(&self.probe_history).enumerate() {
            if history.is_empty() {
                continue;
            }
            let path = self.dir.join("plots").join(format!("probe_{name}.png"));
            let mut series = vec![plots::Series {
                label: name.clone(),
                points: history,
                markers: false,
            }];
            for r in self.references.iter().filter(|r| r.probe == k) {
                series.push(plots::Series {
                    label: r.label.clone(),
                    points: &r.points,
                    markers: true,
                });
            }
            plots::line_plot(&path, name, "time (s)", name, &series)?;
            written.push(path);
        }
        Ok(written)
    }
}
