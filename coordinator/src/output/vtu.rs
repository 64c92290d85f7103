//! VTK XML unstructured-grid files (`.vtu`) and their time index (`.pvd`) for ParaView.
//!
//! Hand-written (about a hundred lines): the format needs only an XML header and raw appended
//! binary arrays, and the Rust VTK crates are either unmaintained or pre-release. Arrays are
//! little-endian with UInt64 size headers (`header_type="UInt64"`), which ParaView reads
//! natively; the `.pvd` collection carries the simulated time of each file.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use protocol::wire::{
    BEAM_MEMBER_FRACTURED, BEAM_PLASTIC_HINGE, BeamRecord, PARTICLE_FREE_SURFACE, PARTICLE_SOLID,
    ParticleRecord,
};

/// VTK cell types used here.
const VTK_VERTEX: u8 = 1;
const VTK_LINE: u8 = 3;

/// Where an array goes.
#[derive(Clone, Copy, PartialEq)]
enum Section {
    Point,
    Cell,
    Points,
    Cells,
}

struct Array {
    section: Section,
    name: &'static str,
    vtk_type: &'static str,
    components: usize,
    bytes: Vec<u8>,
}

fn f64s(values: impl Iterator<Item = f64>) -> Vec<u8> {
    values.flat_map(f64::to_le_bytes).collect()
}

fn i64s(values: impl Iterator<Item = i64>) -> Vec<u8> {
    values.flat_map(i64::to_le_bytes).collect()
}

/// An unstructured grid assembled array by array.
struct Grid {
    points: usize,
    cells: usize,
    arrays: Vec<Array>,
}

impl Grid {
    fn add(
        &mut self,
        section: Section,
        name: &'static str,
        vtk_type: &'static str,
        components: usize,
        bytes: Vec<u8>,
    ) {
        self.arrays.push(Array {
            section,
            name,
            vtk_type,
            components,
            bytes,
        });
    }

    fn write(&self, path: &Path) -> std::io::Result<()> {
        let mut out = BufWriter::new(File::create(path)?);
        writeln!(out, "<?xml version=\"1.0\"?>")?;
        writeln!(
            out,
            "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
        )?;
        writeln!(out, "<UnstructuredGrid>")?;
        writeln!(
            out,
            "<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
            self.points, self.cells
        )?;
        let mut offset = 0usize;
        for (section, open, close) in [
            (Section::Point, "<PointData>", "</PointData>"),
            (Section::Cell, "<CellData>", "</CellData>"),
            (Section::Points, "<Points>", "</Points>"),
            (Section::Cells, "<Cells>", "</Cells>"),
        ] {
            writeln!(out, "{open}")?;
            for a in self.arrays.iter().filter(|a| a.section == section) {
                writeln!(
                    out,
                    "<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"appended\" offset=\"{offset}\"/>",
                    a.vtk_type, a.name, a.components
                )?;
                offset += 8 + a.bytes.len();
            }
            writeln!(out, "{close}")?;
        }
        writeln!(out, "</Piece>\n</UnstructuredGrid>")?;
        write!(out, "<AppendedData encoding=\"raw\">\n_")?;
        for section in [
            Section::Point,
            Section::Cell,
            Section::Points,
            Section::Cells,
        ] {
            for a in self.arrays.iter().filter(|a| a.section == section) {
                out.write_all(&(a.bytes.len() as u64).to_le_bytes())?;
                out.write_all(&a.bytes)?;
            }
        }
        writeln!(out, "\n</AppendedData>\n</VTKFile>")?;
        out.flush()
    }
}

/// Writes fluid particles as vertices with the point fields `velocity`, `pressure`,
/// `lambda_min`, `free_surface`, `solid` and `id`.
pub fn write_particles(path: &Path, particles: &[ParticleRecord]) -> std::io::Result<()> {
    let n = particles.len();
    let mut g = Grid {
        points: n,
        cells: n,
        arrays: Vec::new(),
    };
    let p = particles;
    g.add(
        Section::Point,
        "velocity",
        "Float64",
        3,
        f64s(p.iter().flat_map(|r| r.velocity_m_s)),
    );
    g.add(
        Section::Point,
        "pressure",
        "Float64",
        1,
        f64s(p.iter().map(|r| r.pressure_pa)),
    );
    g.add(
        Section::Point,
        "lambda_min",
        "Float64",
        1,
        f64s(p.iter().map(|r| r.lambda_min)),
    );
    let flag = |bit: u64| {
        p.iter()
            .map(move |r| u8::from(r.flags & bit != 0))
            .collect::<Vec<u8>>()
    };
    g.add(
        Section::Point,
        "free_surface",
        "UInt8",
        1,
        flag(PARTICLE_FREE_SURFACE),
    );
    g.add(Section::Point, "solid", "UInt8", 1, flag(PARTICLE_SOLID));
    g.add(
        Section::Point,
        "id",
        "Int64",
        1,
        i64s(p.iter().map(|r| r.id as i64)),
    );
    g.add(
        Section::Points,
        "Points",
        "Float64",
        3,
        f64s(p.iter().flat_map(|r| r.position_m)),
    );
    g.add(
        Section::Cells,
        "connectivity",
        "Int64",
        1,
        i64s(0..n as i64),
    );
    g.add(Section::Cells, "offsets", "Int64", 1, i64s(1..=n as i64));
    g.add(Section::Cells, "types", "UInt8", 1, vec![VTK_VERTEX; n]);
    g.write(path)
}

/// Writes beam elements as lines: point field `displacement`; cell fields `element_id`,
/// `member_index`, `section_size`, `axial_force`, `shear_force`, `bending_moment`, `torque`,
/// `plastic_hinge`, `fractured`.
pub fn write_beams(path: &Path, beams: &[BeamRecord]) -> std::io::Result<()> {
    let n = beams.len();
    let mut g = Grid {
        points: 2 * n,
        cells: n,
        arrays: Vec::new(),
    };
    let b = beams;
    g.add(
        Section::Point,
        "displacement",
        "Float64",
        3,
        f64s(b.iter().flat_map(|r| r.u0_m.into_iter().chain(r.u1_m))),
    );
    g.add(
        Section::Cell,
        "element_id",
        "Int64",
        1,
        i64s(b.iter().map(|r| r.element_id as i64)),
    );
    g.add(
        Section::Cell,
        "member_index",
        "Int64",
        1,
        i64s(b.iter().map(|r| r.member_index as i64)),
    );
    g.add(
        Section::Cell,
        "section_size",
        "Float64",
        2,
        f64s(b.iter().flat_map(|r| r.section_size_m)),
    );
    g.add(
        Section::Cell,
        "axial_force",
        "Float64",
        1,
        f64s(b.iter().map(|r| r.section_forces[0])),
    );
    g.add(
        Section::Cell,
        "shear_force",
        "Float64",
        2,
        f64s(
            b.iter()
                .flat_map(|r| [r.section_forces[1], r.section_forces[2]]),
        ),
    );
    g.add(
        Section::Cell,
        "bending_moment",
        "Float64",
        2,
        f64s(
            b.iter()
                .flat_map(|r| [r.section_forces[3], r.section_forces[4]]),
        ),
    );
    g.add(
        Section::Cell,
        "torque",
        "Float64",
        1,
        f64s(b.iter().map(|r| r.section_forces[5])),
    );
    let flag = |bit: u64| {
        b.iter()
            .map(move |r| u8::from(r.flags & bit != 0))
            .collect::<Vec<u8>>()
    };
    g.add(
        Section::Cell,
        "plastic_hinge",
        "UInt8",
        1,
        flag(BEAM_PLASTIC_HINGE),
    );
    g.add(
        Section::Cell,
        "fractured",
        "UInt8",
        1,
        flag(BEAM_MEMBER_FRACTURED),
    );
    g.add(
        Section::Points,
        "Points",
        "Float64",
        3,
        f64s(b.iter().flat_map(|r| r.x0_m.into_iter().chain(r.x1_m))),
    );
    g.add(
        Section::Cells,
        "connectivity",
        "Int64",
        1,
        i64s(0..2 * n as i64),
    );
    g.add(
        Section::Cells,
        "offsets",
        "Int64",
        1,
        i64s((1..=n as i64).map(|k| 2 * k)),
    );
    g.add(Section::Cells, "types", "UInt8", 1, vec![VTK_LINE; n]);
    g.write(path)
}

/// Writes a `.pvd` collection of (time, file) entries; rewritten after every snapshot so the
/// index always matches the files on disk.
pub fn write_pvd(path: &Path, entries: &[(f64, String)]) -> std::io::Result<()> {
    let mut out = BufWriter::new(File::create(path)?);
    writeln!(out, "<?xml version=\"1.0\"?>")?;
    writeln!(
        out,
        "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">"
    )?;
    writeln!(out, "<Collection>")?;
    for (t, file) in entries {
        writeln!(
            out,
            "<DataSet timestep=\"{t}\" group=\"\" part=\"0\" file=\"{file}\"/>"
        )?;
    }
    writeln!(out, "</Collection>\n</VTKFile>")?;
    out.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The appended block sizes and offsets line up: each offset in the header points at an
    /// 8-byte size followed by exactly that many bytes.
    #[test]
    fn appended_offsets_match_the_data() {
        let path = std::env::temp_dir().join(format!("cosim-vtu-{}.vtu", std::process::id()));
        let particles = vec![
            ParticleRecord {
                id: 3,
                flags: PARTICLE_FREE_SURFACE,
                position_m: [0.1, 0.2, 0.3],
                velocity_m_s: [1.0, 0.0, 0.0],
                pressure_pa: 12.5,
                lambda_min: 0.4,
            };
            5
        ];
        write_particles(&path, &particles).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let text = String::from_utf8_lossy(&bytes);
        let start = text.find("<AppendedData encoding=\"raw\">\n_").unwrap() + 31;
        let offsets: Vec<usize> = text
            .match_indices("offset=\"")
            .map(|(i, _)| {
                let rest = &text[i + 8..];
                rest[..rest.find('"').unwrap()].parse().unwrap()
            })
            .collect();
        assert_eq!(offsets.len(), 10);
        for w in offsets.windows(2) {
            let at = start + w[0];
            let size = u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()) as usize;
            assert_eq!(w[0] + 8 + size, w[1]);
        }
        // the pressure block holds 5 × 12.5
        let at = start + offsets[1];
        let p = f64::from_le_bytes(bytes[at + 8..at + 16].try_into().unwrap());
        assert_eq!(p, 12.5);
        let _ = std::fs::remove_file(&path);
    }
}
