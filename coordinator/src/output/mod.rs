//! Everything a run writes into its output folder.
//!
//! | file | what |
//! |---|---|
//! | `summary.json` | status, steps, times, timing split, counts, events, the case used |
//! | `forces.csv` | per step and original member (those `output.forces_members` selects): drag, buoyancy, total force, mean sampled velocity |
//! | `probes.csv` | `time_s` and one column per probe |
//! | `coupling.csv` | per step: sub-members, wet sub-members, total drag, reactions sent and applied, total force on the members |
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

use std::collections::HashMap;
use std::io::BufRead;
use std::path::{Path, PathBuf};

use protocol::case::{Case, Component, Probe, ProbeKind};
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
            "induced_vx_m_s",
            "induced_vy_m_s",
            "induced_vz_m_s",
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
        "fx_n",
        "fy_n",
        "fz_n",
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

/// Members drawn one by one in `plots/forces_x.png` (those of the largest peak |fx|), beside
/// the total over all members.
pub const PLOTTED_MEMBERS: usize = 5;

/// The members of a run and which of them get rows in `forces.csv` (`output.forces_members`).
#[derive(Debug, Clone, PartialEq)]
pub struct MemberOutputs {
    /// Names, in case order.
    pub names: Vec<String>,
    /// Whether each gets rows in `forces.csv`.
    pub written: Vec<bool>,
}

impl MemberOutputs {
    /// The members of `case`, selected by `output.forces_members`.
    pub fn of(case: &Case) -> MemberOutputs {
        MemberOutputs {
            names: case.members.iter().map(|m| m.name.clone()).collect(),
            written: case
                .members
                .iter()
                .map(|m| case.output.writes_forces_of(&m.name))
                .collect(),
        }
    }
}

/// The open output files of a run.
pub struct Outputs {
    /// The output folder.
    pub dir: PathBuf,
    forces: CsvFile,
    probes: CsvFile,
    coupling: CsvFile,
    members: MemberOutputs,
    probe_names: Vec<String>,
    /// y-axis label of each probe's plot.
    probe_labels: Vec<String>,
    /// Largest |fx| so far of each member written to `forces.csv` (0 for the others), N.
    peak_fx: Vec<f64>,
    /// (t, Σ fx over every member), as in `coupling.csv`, for the plot.
    total_fx: Vec<(f64, f64)>,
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
    /// Σ force on the members (drag and buoyancy of every member), N.
    pub force: V3,
}

impl Outputs {
    /// Creates the folders and opens the CSV files with their headers.
    pub fn create(
        dir: &Path,
        members: MemberOutputs,
        probe_names: Vec<String>,
    ) -> Result<Outputs, String> {
        Outputs::open(dir, members, probe_names, |path, header| {
            CsvFile::create(path, header)
        })
    }

    /// Creates the folders and opens `forces.csv`, `probes.csv` and `coupling.csv` with
    /// `open(path, header)`.
    fn open(
        dir: &Path,
        members: MemberOutputs,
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
            peak_fx: vec![0.0; members.names.len()],
            total_fx: Vec::new(),
            probe_history: vec![Vec::new(); probe_names.len()],
            probe_labels: probe_names.iter().map(|n| probe_label(n, None)).collect(),
            members,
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

    /// Labels the plots of the case's probes by their kind (`pressure (Pa)`); the columns the
    /// participants add keep the label their unit suffix gives (`_n`: force (N)).
    pub fn describe_probes(&mut self, probes: &[Probe]) {
        for (name, label) in self.probe_names.iter().zip(&mut self.probe_labels) {
            if let Some(p) = probes.iter().find(|p| p.name == *name) {
                *label = probe_label(name, Some(&p.kind));
            }
        }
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

    /// Appends the rows of one window to `forces.csv` (one per member that
    /// `output.forces_members` selects).
    pub fn force_rows(&mut self, time_s: f64, totals: &[MemberTotals]) -> Result<(), String> {
        for (i, t) in totals.iter().enumerate() {
            if !self.members.written[i] {
                continue;
            }
            let f = t.drag + t.buoyancy;
            let v = t.mean_velocity();
            let vs = t.mean_sampled_velocity();
            let vi = t.mean_induced_velocity();
            let cells = [
                Cell::Num(time_s),
                Cell::Text(&self.members.names[i]),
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
                Cell::Num(vi.x),
                Cell::Num(vi.y),
                Cell::Num(vi.z),
            ];
            self.forces
                .row(&cells)
                .map_err(|e| io_error(&self.dir.join("forces.csv"), e))?;
            self.note_peak(i, f.x);
        }
        Ok(())
    }

    /// Member `i`'s |fx| of a written row enters its peak (NaN does not).
    fn note_peak(&mut self, i: usize, fx: f64) {
        if fx.abs() > self.peak_fx[i] {
            self.peak_fx[i] = fx.abs();
        }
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
            Cell::Num(r.force.x),
            Cell::Num(r.force.y),
            Cell::Num(r.force.z),
        ];
        self.coupling
            .row(&cells)
            .map_err(|e| io_error(&self.dir.join("coupling.csv"), e))?;
        self.total_fx.push((r.time_s, r.force.x));
        Ok(())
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

    /// The members drawn in `plots/forces_x.png`: of those written to `forces.csv`, the
    /// [`PLOTTED_MEMBERS`] of the largest peak |fx| (in case order on a tie).
    fn plotted_members(&self) -> Vec<usize> {
        let mut order: Vec<usize> = (0..self.members.names.len())
            .filter(|i| self.members.written[*i])
            .collect();
        order.sort_by(|a, b| self.peak_fx[*b].total_cmp(&self.peak_fx[*a]).then(a.cmp(b)));
        order.truncate(PLOTTED_MEMBERS);
        order
    }

    /// The (t, fx) histories of `members` read back from `forces.csv` (the rows are written in
    /// Rust's shortest round-trip form, so these are the values written); the file is read a
    /// line at a time, whatever its size.
    fn force_histories(&self, members: &[usize]) -> Result<Vec<Vec<(f64, f64)>>, String> {
        let path = self.dir.join("forces.csv");
        let wanted: HashMap<&str, usize> = members
            .iter()
            .enumerate()
            .map(|(k, i)| (self.members.names[*i].as_str(), k))
            .collect();
        let mut out = vec![Vec::new(); members.len()];
        let fx = FORCE_COLUMNS
            .iter()
            .position(|c| *c == "fx_n")
            .expect("fx_n column");
        for_each_row(&path, |line, cells| {
            if let Some(k) = wanted.get(cells[1]) {
                let (Ok(t), Ok(f)) = (cells[0].parse(), cells[fx].parse()) else {
                    return Err(format!("{}:{line}: not a number", path.display()));
                };
                out[*k].push((t, f));
            }
            Ok(())
        })?;
        Ok(out)
    }

    /// Writes the PNG plots: the x-force on the members (their total and the few largest), and
    /// one plot per probe.
    pub fn plots(&self) -> Result<Vec<PathBuf>, String> {
        let mut written = Vec::new();
        if !self.members.names.is_empty() && !self.total_fx.is_empty() {
            let path = self.dir.join("plots").join("forces_x.png");
            let n = self.members.names.len();
            let shown = self.plotted_members();
            let histories = self.force_histories(&shown)?;
            let mut series = Vec::new();
            if n > 1 {
                series.push(plots::Series {
                    label: format!("total of all {n} members"),
                    points: &self.total_fx,
                    markers: false,
                });
            }
            for (i, h) in shown.iter().zip(&histories) {
                series.push(plots::Series {
                    label: self.members.names[*i].clone(),
                    points: h,
                    markers: false,
                });
            }
            let title = if n > shown.len() && !shown.is_empty() {
                format!(
                    "x-force on members: the total, and the {} of largest peak |fx|",
                    shown.len()
                )
            } else {
                "x-force on members".to_string()
            };
            plots::line_plot(&path, &title, "time (s)", "x-force on members (N)", &series)?;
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
            plots::line_plot(&path, name, "time (s)", &self.probe_labels[k], &series)?;
            written.push(path);
        }
        Ok(written)
    }
}

/// Calls `row(line number, cells)` for each data row of a CSV file written by [`CsvFile`]
/// (header skipped), reading a line at a time; a row with another number of cells than the
/// header is an error.
pub(crate) fn for_each_row(
    path: &Path,
    mut row: impl FnMut(usize, &[&str]) -> Result<(), String>,
) -> Result<(), String> {
    let file =
        std::fs::File::open(path).map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let mut lines = std::io::BufReader::new(file).lines();
    let columns = match lines.next() {
        Some(Ok(header)) => header.split(',').count(),
        Some(Err(e)) => return Err(format!("{}: cannot read: {e}", path.display())),
        None => return Err(format!("{}: has no header", path.display())),
    };
    for (k, line) in lines.enumerate() {
        let line = line.map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != columns {
            return Err(format!(
                "{}:{}: {} cells for {columns} columns",
                path.display(),
                k + 2,
                cells.len()
            ));
        }
        row(k + 2, &cells)?;
    }
    Ok(())
}

/// The y-axis label of a probe's plot: the quantity and its unit, by the probe's kind where the
/// case declares it, else by the unit suffix of the column name (`_n`, `_m`, `_pa`, `_m_s`).
pub fn probe_label(name: &str, kind: Option<&ProbeKind>) -> String {
    let c = |c: &Component| match c {
        Component::X => "x",
        Component::Y => "y",
        Component::Z => "z",
        Component::Magnitude => "magnitude",
    };
    match kind {
        Some(ProbeKind::SurgeFront) => "surge front position x (m)".into(),
        Some(ProbeKind::ColumnHeight { .. }) => "water column height (m)".into(),
        Some(ProbeKind::WaterLevel { .. }) => "water level z (m)".into(),
        Some(ProbeKind::Pressure { .. }) => "pressure (Pa)".into(),
        Some(ProbeKind::FacePressure { .. }) => "pressure on the body face (Pa)".into(),
        Some(ProbeKind::Velocity { component, .. }) => {
            format!("fluid velocity, {} (m/s)", c(component))
        }
        Some(ProbeKind::Displacement { component, .. }) => {
            format!("displacement, {} (m)", c(component))
        }
        Some(ProbeKind::Centroid { component, .. }) => {
            format!("member centre of mass, {} (m)", c(component))
        }
        None => {
            let units = [
                ("_m_s", "velocity", "m/s"),
                ("_pa", "pressure", "Pa"),
                ("_n", "force", "N"),
                ("_m", "length", "m"),
                ("_s", "time", "s"),
                ("_j", "energy", "J"),
            ];
            match units.iter().find(|(suffix, _, _)| name.ends_with(suffix)) {
                Some((_, quantity, unit)) => format!("{name}: {quantity} ({unit})"),
                None => format!("{name} (as reported)"),
            }
        }
    }
}
