//! `forces.csv` and `probes.csv`: plain CSV, flushed after every window so that a run that fails
//! or is killed leaves every finished step readable.
//!
//! Hand-written: the files hold numbers and validated names only (no quoting is ever needed),
//! which a general CSV crate would not simplify.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// One cell of a row.
#[derive(Debug, Clone, Copy)]
pub enum Cell<'a> {
    /// A number, written in Rust's shortest round-trip form.
    Num(f64),
    /// A name (validated: no commas, quotes or line breaks).
    Text(&'a str),
}

/// A CSV file being written.
pub struct CsvFile {
    out: BufWriter<File>,
    columns: usize,
    path: PathBuf,
}

impl CsvFile {
    /// Creates the file and writes the header line.
    pub fn create(path: &Path, header: &[String]) -> std::io::Result<CsvFile> {
        let mut out = BufWriter::new(File::create(path)?);
        writeln!(out, "{}", header.join(","))?;
        out.flush()?;
        Ok(CsvFile {
            out,
            columns: header.len(),
            path: path.to_path_buf(),
        })
    }

    /// Writes one row (buffered; see [`CsvFile::flush`]); its length must match the header.
    pub fn row(&mut self, cells: &[Cell<'_>]) -> std::io::Result<()> {
        if cells.len() != self.columns {
            return Err(std::io::Error::other(format!(
                "{}: row with {} cells for {} columns",
                self.path.display(),
                cells.len(),
                self.columns
            )));
        }
        for (i, c) in cells.iter().enumerate() {
            if i > 0 {
                self.out.write_all(b",")?;
            }
            match c {
                Cell::Num(v) => write!(self.out, "{v}")?,
                Cell::Text(t) => self.out.write_all(t.as_bytes())?,
            }
        }
        self.out.write_all(b"\n")
    }

    /// Pushes the buffered rows to the file.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flushed_rows_are_readable_while_the_file_is_still_open() {
        let path = std::env::temp_dir().join(format!("cosim-csv-{}.csv", std::process::id()));
        let mut f =
            CsvFile::create(&path, &["time_s".into(), "member".into(), "fx_n".into()]).unwrap();
        f.row(&[Cell::Num(0.0005), Cell::Text("prism"), Cell::Num(-1.25e-3)])
            .unwrap();
        f.flush().unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text, "time_s,member,fx_n\n0.0005,prism,-0.00125\n");
        assert!(f.row(&[Cell::Num(1.0)]).is_err());
        drop(f);
        let _ = std::fs::remove_file(&path);
    }
}
