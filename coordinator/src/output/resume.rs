//! The outputs across a checkpoint: the cursor a checkpoint keeps (how far each file was
//! written), and the files reopened at it by a resumed run, so that its outputs equal those of
//! a run that was never stopped.
//!
//! The histories the plots and the reference comparisons read are taken back from the CSV
//! files themselves: their numbers are written in Rust's shortest round-trip form, so parsing
//! them gives the very values that were written.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::csv::CsvFile;
use super::{Outputs, SnapshotSeries, headers, io_error, vtu};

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
        member_names: Vec<String>,
        probe_names: Vec<String>,
        cursor: &OutputCursor,
    ) -> Result<Outputs, String> {
        let lengths = [
            ("forces.csv", cursor.forces_bytes),
            ("probes.csv", cursor.probes_bytes),
            ("coupling.csv", cursor.coupling_bytes),
        ];
        let mut out = Outputs::open(dir, member_names, probe_names, |path, header| {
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

    /// The force and probe histories, from `forces.csv` and `probes.csv` as far as written.
    fn read_histories(&mut self) -> Result<(), String> {
        let [force_header, probe_header, _] = headers(&self.probe_names);
        let fx = force_header
            .iter()
            .position(|c| c == "fx_n")
            .expect("fx_n column");
        let forces = self.dir.join("forces.csv");
        for (line, cells) in rows(&forces, force_header.len())? {
            let member = self.member_names.iter().position(|m| *m == cells[1]);
            let (Some(i), Ok(t), Ok(f)) = (member, cells[0].parse(), cells[fx].parse()) else {
                return Err(format!(
                    "{}:{line}: not a row this run wrote",
                    forces.display()
                ));
            };
            self.force_history[i].push((t, f));
        }
        let probes = self.dir.join("probes.csv");
        for (line, cells) in rows(&probes, probe_header.len())? {
            let values: Result<Vec<f64>, _> = cells.iter().map(|c| c.parse::<f64>()).collect();
            let values = values.map_err(|e| format!("{}:{line}: {e}", probes.display()))?;
            for (h, v) in self.probe_history.iter_mut().zip(&values[1..]) {
                h.push((values[0], *v));
            }
        }
        Ok(())
    }
}

/// The data rows of a CSV file (header skipped) with their line numbers, split at commas; each
/// must have `columns` cells.
fn rows(path: &Path, columns: usize) -> Result<Vec<(usize, Vec<String>)>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate().skip(1) {
        let cells: Vec<String> = line.split(',').map(str::to_string).collect();
        if cells.len() != columns {
            return Err(format!(
                "{}:{}: {} cells for {columns} columns",
                path.display(),
                k + 1,
                cells.len()
            ));
        }
        out.push((k + 1, cells));
    }
    Ok(out)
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

    /// Rows after the cursor are cut, the histories come back bit for bit, and rows written
    /// after the resume follow the cursor.
    #[test]
    fn a_resumed_output_equals_one_written_straight_through() {
        let base = std::env::temp_dir().join(format!("cosim-out-resume-{}", std::process::id()));
        let (a, b) = (base.join("straight"), base.join("resumed"));
        let _ = std::fs::remove_dir_all(&base);
        let members = vec!["post".to_string()];
        let probes = vec!["front".to_string()];
        let totals = |k: u32| {
            let mut t = MemberTotals::default();
            t.drag.x = 0.1 * f64::from(k) + 1e-17;
            t.buoyancy.z = -1.0 / 3.0;
            vec![t]
        };
        let write = |o: &mut Outputs, k: u32| {
            let t = f64::from(k) * 1e-3;
            o.force_rows(t, &totals(k)).unwrap();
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
        assert_eq!(resumed.force_history[0].len(), 3);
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
        assert_eq!(bits(&straight.force_history), bits(&resumed.force_history));
        assert_eq!(bits(&straight.probe_history), bits(&resumed.probe_history));
        let _ = std::fs::remove_dir_all(&base);
    }
}
