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

    /// Opens a file written by [`CsvFile::create`] to go on writing after its first `len` bytes
    /// (a resumed run: what came after the checkpoint is cut off); the header must match.
    pub fn resume(path: &Path, header: &[String], len: u64) -> std::io::Result<CsvFile> {
        let file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .open(path)?;
        let size = file.metadata()?.len();
        let first = header.join(",") + "\n";
        let mut head = vec![0u8; first.len()];
        std::io::Read::read_exact(&mut &file, &mut head).map_err(|_| {
            std::io::Error::other(format!("{}: shorter than its header", path.display()))
        })?;
        if head != first.as_bytes() || len < first.len() as u64 || len > size {
            return Err(std::io::Error::other(format!(
                "{}: does not match the checkpoint ({size} bytes, header {}; the checkpoint has \
                 {len} bytes with header `{}`)",
                path.display(),
                if head == first.as_bytes() {
                    "equal"
                } else {
                    "different"
                },
                header.join(",")
            )));
        }
        file.set_len(len)?;
        let mut out = BufWriter::new(file);
        std::io::Seek::seek(&mut out, std::io::SeekFrom::Start(len))?;
        Ok(CsvFile {
            out,
            columns: header.len(),
            path: path.to_path_buf(),
        })
    }

    /// Flushes, forces the file to disk and returns its length (a checkpoint's cursor).
    pub fn sync(&mut self) -> std::io::Result<u64> {
        self.out.flush()?;
        let file = self.out.get_ref();
        file.sync_data()?;
        Ok(file.metadata()?.len())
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

    /// A resumed file goes on from the cursor: rows after it are cut off; a cursor beyond the
    /// end or another header is refused.
    #[test]
    fn a_resumed_file_goes_on_from_the_cursor() {
        let path =
            std::env::temp_dir().join(format!("cosim-csv-resume-{}.csv", std::process::id()));
        let header = ["time_s".to_string(), "x".to_string()];
        let mut f = CsvFile::create(&path, &header).unwrap();
        f.row(&[Cell::Num(0.0), Cell::Num(1.0)]).unwrap();
        let cursor = f.sync().unwrap();
        f.row(&[Cell::Num(0.1), Cell::Num(2.0)]).unwrap();
        f.flush().unwrap();
        drop(f);
        let mut g = CsvFile::resume(&path, &header, cursor).unwrap();
        g.row(&[Cell::Num(0.1), Cell::Num(3.0)]).unwrap();
        g.flush().unwrap();
        drop(g);
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text, "time_s,x\n0,1\n0.1,3\n");
        let len = text.len() as u64;
        assert!(CsvFile::resume(&path, &header, len + 1).is_err());
        assert!(CsvFile::resume(&path, &["time_s".to_string(), "y".to_string()], len).is_err());
        let _ = std::fs::remove_file(&path);
    }
}
