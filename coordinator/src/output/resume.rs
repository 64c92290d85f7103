//! The outputs across a checkpoint: the cursor a checkpoint keeps (how far each file was
//! written), and the files reopened at it by a resumed run, so that its outputs equal those of
//! a run that was never stopped.
//!
//! The histories the plots and the reference comparisons read are taken back from the CSV
//! files themselves: their numbers are written in Rust's shortest round-trip form, so parsing
//! them gives the very values that were written.

use std::collections::HashMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::csv::CsvFile;
use super::{MemberOutputs, Outputs, SnapshotSeries, for_each_row, headers, io_error, vtu};

/// How far the outputs were written at a checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutputCursor {
    /// Bytes of `forces.csv`.
    pub forces_bytes: u64,
    /// Bytes of `probes.csv`.
    pub probes_bytes: u64,
    /// Bytes of `coupling.csv`.
    pub coupling_bytes: u64,
    /// The entries of `vtk/fluid.pvd`: (time, file).
    pub fluid_vtk: Vec<(f64, String)>,
    /// The entries of `vtk/structure.pvd`.
    pub structure_vtk: Vec<(f64, String)>,
}

impl Outputs {
    /// Forces every file to disk and says how far each is written.
    pub fn cursor(&mut self) -> Result<OutputCursor, String> {
        let dir = self.dir.clone();
        let sync = |f: &mut CsvFile, name: &str| f.sync().map_err(|e| io_error(&dir.join(name), e));
        Ok(OutputCursor {
            forces_bytes: sync(&mut self.forces, "forces.csv")?,
            probes_bytes: sync(&mut self.probes, "probes.csv")?,
            coupling_bytes: sync(&mut self.coupling, "coupling.csv")?,
            fluid_vtk: self.fluid_vtk.entries.clone(),
            structure_vtk: self.structure_vtk.entries.clone(),
        })
    }

    /// Reopens the outputs of a run at a checkpoint's `cursor`: each CSV file cut to its
    /// length there and written on from it, the histories read back from them, the VTU index
    /// files rewritten with the checkpoint's entries and the VTU files written after it removed.
    pub fn resume(
        dir: &Path,
        members: MemberOutputs,
        probe_names: Vec<String>,
        cursor: &OutputCursor,
    ) -> Result<Outputs, String> {
        let lengths = [
            ("forces.csv", cursor.forces_bytes),
            ("probes.csv", cursor.probes_bytes),
            ("coupling.csv", cursor.coupling_bytes),
        ];
        let mut out = Outputs::open(dir, members, probe_names, |path, header| {
            let len = lengths
                .iter()
                .find(|(name, _)| path.ends_with(name))
                .map_or(0, |(_, len)| *len);
            CsvFile::resume(path, header, len)
        })?;
        out.read_histories()?;
        for (series, entries) in [
            (&mut out.fluid_vtk, &cursor.fluid_vtk),
            (&mut out.structure_vtk, &cursor.structure_vtk),
        ] {
            series.entries = entries.clone();
            series.forget_later(dir)?;
        }
        Ok(out)
    }

    /// What the plots and the reference comparisons read, from the files as far as written:
    /// the members' peak |fx| from `forces.csv`, the total force from `coupling.csv`, the probe
    /// histories from `probes.csv` (each read a line at a time).
    fn read_histories(&mut self) -> Result<(), String> {
        let [force_header, _, coupling_header] = headers(&self.probe_names);
        let column = |header: &[String], name: &str| {
            header
                .iter()
                .position(|c| c == name)
                .expect("a column of the header")
        };
        let fx = column(&force_header, "fx_n");
        let forces = self.dir.join("forces.csv");
        let index: HashMap<String, usize> = self
            .members
            .names
            .iter()
            .enumerate()
            .filter(|(i, _)| self.members.written[*i])
            .map(|(i, n)| (n.clone(), i))
            .collect();
        let mut peaks = Vec::new();
        for_each_row(&forces, |line, cells| {
            let member = index.get(cells[1]).copied();
            let (Some(i), Ok(_), Ok(f)) = (member, cells[0].parse::<f64>(), cells[fx].parse())
            else {
                return Err(format!(
                    "{}:{line}: not a row this run wrote",
                    forces.display()
                ));
            };
            peaks.push((i, f));
            Ok(())
        })?;
        for (i, f) in peaks {
            self.note_peak(i, f);
        }
        let total = column(&coupling_header, "fx_n");
        let coupling = self.dir.join("coupling.csv");
        let mut totals = Vec::new();
        for_each_row(&coupling, |line, cells| {
            let (Ok(t), Ok(f)) = (cells[0].parse(), cells[total].parse()) else {
                return Err(format!("{}:{line}: not a number", coupling.display()));
            };
            totals.push((t, f));
            Ok(())
        })?;
        self.total_fx = totals;
        let probes = self.dir.join("probes.csv");
        let history = &mut self.probe_history;
        for_each_row(&probes, |line, cells| {
            let values: Result<Vec<f64>, _> = cells.iter().map(|c| c.parse::<f64>()).collect();
            let values = values.map_err(|e| format!("{}:{line}: {e}", probes.display()))?;
            for (h, v) in history.iter_mut().zip(&values[1..]) {
                h.push((values[0], *v));
            }
            Ok(())
        })
    }
}

impl SnapshotSeries {
    /// Rewrites the index with the entries kept and removes this series' VTU files that are
    /// not among them (written after the checkpoint).
    fn forget_later(&self, dir: &Path) -> Result<(), String> {
        let vtk = dir.join("vtk");
        if let Ok(files) = std::fs::read_dir(&vtk) {
            for f in files.flatten() {
                let name = f.file_name().to_string_lossy().into_owned();
                let ours = name.starts_with(&format!("{}_", self.prefix)) && name.ends_with(".vtu");
                if ours && !self.entries.iter().any(|(_, e)| *e == name) {
                    std::fs::remove_file(f.path()).map_err(|e| io_error(&f.path(), e))?;
                }
            }
        }
        let index = vtk.join(format!("{}.pvd", self.prefix));
        if self.entries.is_empty() && !index.exists() {
            return Ok(());
        }
        vtu::write_pvd(&index, &self.entries).map_err(|e| io_error(&index, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coupling::MemberTotals;
    use crate::coupling::hydrodynamics::V3;
    use crate::output::CouplingRow;

    /// Rows after the cursor are cut, the histories come back bit for bit, and rows written
    /// after the resume follow the cursor.
    #[test]
    fn a_resumed_output_equals_one_written_straight_through() {
        let base = std::env::temp_dir().join(format!("cosim-out-resume-{}", std::process::id()));
        let (a, b) = (base.join("straight"), base.join("resumed"));
        let _ = std::fs::remove_dir_all(&base);
        // Three members, the middle one not written to forces.csv.
        let members = MemberOutputs {
            names: vec!["post".into(), "quiet".into(), "pile".into()],
            written: vec![true, false, true],
        };
        let probes = vec!["front".to_string()];
        let totals = |k: u32| {
            let mut t = MemberTotals::default();
            t.drag.x = 0.1 * f64::from(k) + 1e-17;
            t.buoyancy.z = -1.0 / 3.0;
            let mut quiet = t;
            quiet.drag.x = 7.0;
            let mut pile = t;
            pile.drag.x = -0.3 * (f64::from(k) - 2.5).powi(2);
            vec![t, quiet, pile]
        };
        let write = |o: &mut Outputs, k: u32| {
            let t = f64::from(k) * 1e-3;
            let totals = totals(k);
            o.force_rows(t, &totals).unwrap();
            let force = totals
                .iter()
                .fold(V3::zeros(), |a, m| a + m.drag + m.buoyancy);
            o.coupling_row(&CouplingRow {
                time_s: t,
                sub_members: 3,
                wet: 3,
                drag: totals.iter().fold(V3::zeros(), |a, m| a + m.drag),
                reaction_sent: -force,
                reaction_applied: V3::repeat(f64::NAN),
                force,
            })
            .unwrap();
            o.probe_row(t, &[f64::from(k).sqrt()]).unwrap();
            o.flush().unwrap();
        };
        let mut straight = Outputs::create(&a, members.clone(), probes.clone()).unwrap();
        (0..6).for_each(|k| write(&mut straight, k));
        let mut first = Outputs::create(&b, members.clone(), probes.clone()).unwrap();
        (0..3).for_each(|k| write(&mut first, k));
        let cursor = first.cursor().unwrap();
        write(&mut first, 3);
        drop(first);
        let mut resumed = Outputs::resume(&b, members, probes, &cursor).unwrap();
        assert_eq!(resumed.total_fx.len(), 3);
        assert_eq!(
            resumed.peak_fx[1], 0.0,
            "the member not written has no peak"
        );
        (3..6).for_each(|k| write(&mut resumed, k));
        for f in ["forces.csv", "probes.csv", "coupling.csv"] {
            assert_eq!(
                std::fs::read(a.join(f)).unwrap(),
                std::fs::read(b.join(f)).unwrap(),
                "{f}"
            );
        }
        let bits = |h: &[Vec<(f64, f64)>]| -> Vec<(u64, u64)> {
            h.iter()
                .flatten()
                .map(|(t, v)| (t.to_bits(), v.to_bits()))
                .collect()
        };
        assert_eq!(
            bits(std::slice::from_ref(&straight.total_fx)),
            bits(std::slice::from_ref(&resumed.total_fx))
        );
        // `quiet` has no rows, but its 7 N are in the total
        let forces = std::fs::read_to_string(b.join("forces.csv")).unwrap();
        assert!(!forces.contains("quiet"), "{forces}");
        assert_eq!(forces.lines().count(), 1 + 2 * 6);
        let first = totals(0)
            .iter()
            .fold(0.0, |a, m| a + m.drag.x + m.buoyancy.x);
        assert_eq!(resumed.total_fx[0], (0.0, first));
        let peaks = |o: &Outputs| o.peak_fx.iter().map(|p| p.to_bits()).collect::<Vec<_>>();
        assert_eq!(peaks(&straight), peaks(&resumed));
        assert_eq!(bits(&straight.probe_history), bits(&resumed.probe_history));
        // `pile` (peak 0.3 × 2.5² at k = 0) comes before `post` (0.5 at k = 5).
        assert_eq!(resumed.plotted_members(), [2, 0]);
        let _ = std::fs::remove_dir_all(&base);
    }
}
