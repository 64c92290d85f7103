//! Checkpoint files and folders (docs/protocol.md, "Checkpoints").
//!
//! A checkpoint is a folder `checkpoints/step_<n>` of the output folder, holding one file per
//! participant (`fluid.ckpt`, `structure.ckpt`) and the coordinator's (`coordinator.ckpt`), all
//! taken after the same `n` windows. It is written under a temporary name (`.step_<n>.partial`),
//! every file fsynced, and renamed when complete, so a folder named `step_<n>` is always whole;
//! a run killed while writing leaves a `.partial` folder that is ignored and removed.
//!
//! Each file is framed so that a corrupt, truncated or foreign file is refused by name:
//!
//! ```text
//! bytes  0..8   magic "FSICKPT" + format version 1
//!        8..12  header length H (u32 LE)     12..16  CRC-32 of the header (u32 LE)
//!       16..24  payload length P (u64 LE)    24..28  CRC-32 of the payload (u32 LE)
//!       28..28+H  header ([`FileHeader`], encoded with [`crate::codec`])
//!       then P bytes of payload (the state, encoded by its owner)
//! ```
//!
//! The header says what the file holds, after how many windows, and for which case (a CRC-32 of
//! the merged case text the run was started with), so a file of another case or another window is
//! refused before its payload is decoded.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// First 8 bytes of every checkpoint file: "FSICKPT" and the format version.
pub const MAGIC: [u8; 8] = *b"FSICKPT\x01";
/// Bytes before the header.
const PREFIX: usize = 28;
/// Longest header accepted (a header is a few dozen bytes; a larger length is corruption).
const MAX_HEADER: u32 = 1 << 16;

/// The sub-folder of the output folder that holds the checkpoints.
pub const FOLDER: &str = "checkpoints";

/// What a checkpoint file says about itself.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileHeader {
    /// Whose state: `fluid`, `structure` or `coordinator`.
    pub what: String,
    /// The solver that wrote it, e.g. `fluid-proc (ISPH) 0.1.0`.
    pub writer: String,
    /// Windows done when it was taken.
    pub step: u64,
    /// [`case_digest`] of the case text of the run.
    pub case_digest: u32,
}

/// The digest that ties a checkpoint to its case: CRC-32 of the merged case text.
pub fn case_digest(case_toml: &str) -> u32 {
    crc32fast::hash(case_toml.as_bytes())
}

/// What a reader expects of a file; a mismatch is refused naming the file.
#[derive(Debug, Clone, Copy)]
pub struct Expect<'a> {
    /// `fluid`, `structure` or `coordinator`.
    pub what: &'a str,
    /// Windows done, if known.
    pub step: Option<u64>,
    /// Digest of the case, if known.
    pub case_digest: Option<u32>,
}

/// The name of the folder of the checkpoint after `step` windows.
pub fn folder_name(step: u64) -> String {
    format!("step_{step:09}")
}

/// The window count of a complete checkpoint folder's name, if it is one.
fn step_of(name: &str) -> Option<u64> {
    let digits = name.strip_prefix("step_")?;
    (digits.len() == 9 && digits.bytes().all(|b| b.is_ascii_digit()))
        .then(|| digits.parse().ok())
        .flatten()
}

/// The temporary folder a checkpoint after `step` windows is written into.
pub fn partial_folder(out_dir: &Path, step: u64) -> PathBuf {
    out_dir
        .join(FOLDER)
        .join(format!(".{}.partial", folder_name(step)))
}

/// The file of `what` (`fluid`, `structure`, `coordinator`) in a checkpoint folder.
pub fn file_in(folder: &Path, what: &str) -> PathBuf {
    folder.join(format!("{what}.ckpt"))
}

/// The complete checkpoints in `out_dir`, oldest first: (windows done, folder).
pub fn complete(out_dir: &Path) -> Result<Vec<(u64, PathBuf)>, String> {
    let dir = out_dir.join(FOLDER);
    let entries = match std::fs::read_dir(&dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(format!("{}: cannot read: {e}", dir.display())),
    };
    let mut found = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| format!("{}: cannot read: {e}", dir.display()))?;
        if let Some(step) = entry.file_name().to_str().and_then(step_of)
            && entry.path().is_dir()
        {
            found.push((step, entry.path()));
        }
    }
    found.sort();
    Ok(found)
}

/// Writes one framed file at `path` (the folder must exist) and fsyncs it; returns its size.
pub fn write_file(path: &Path, header: &FileHeader, payload: &[u8]) -> Result<u64, String> {
    let fail = |e: &dyn std::fmt::Display| format!("{}: cannot write: {e}", path.display());
    let head = crate::codec::to_bytes(header).map_err(|e| fail(&e))?;
    let mut prefix = Vec::with_capacity(PREFIX + head.len());
    prefix.extend_from_slice(&MAGIC);
    prefix.extend_from_slice(&(head.len() as u32).to_le_bytes());
    prefix.extend_from_slice(&crc32fast::hash(&head).to_le_bytes());
    prefix.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    prefix.extend_from_slice(&crc32fast::hash(payload).to_le_bytes());
    prefix.extend_from_slice(&head);
    let mut file = std::fs::File::create(path).map_err(|e| fail(&e))?;
    file.write_all(&prefix).map_err(|e| fail(&e))?;
    file.write_all(payload).map_err(|e| fail(&e))?;
    file.sync_all().map_err(|e| fail(&e))?;
    Ok((prefix.len() + payload.len()) as u64)
}

/// Reads one framed file, checking its frame, checksums and header against `expect`; returns
/// the header and the payload. Every error names the file and says what is wrong.
pub fn read_file(path: &Path, expect: Expect<'_>) -> Result<(FileHeader, Vec<u8>), String> {
    let name = path.display();
    let mut file = std::fs::File::open(path).map_err(|e| format!("{name}: cannot read: {e}"))?;
    let mut prefix = [0u8; PREFIX];
    file.read_exact(&mut prefix)
        .map_err(|_| format!("{name}: not a checkpoint file (shorter than its frame)"))?;
    if prefix[..7] != MAGIC[..7] {
        return Err(format!("{name}: not a checkpoint file (no FSICKPT mark)"));
    }
    if prefix[7] != MAGIC[7] {
        return Err(format!(
            "{name}: checkpoint format {} (this build reads format {})",
            prefix[7], MAGIC[7]
        ));
    }
    let u32_at = |k: usize| u32::from_le_bytes(prefix[k..k + 4].try_into().expect("4 bytes"));
    let (head_len, head_crc) = (u32_at(8), u32_at(12));
    let payload_len = u64::from_le_bytes(prefix[16..24].try_into().expect("8 bytes"));
    let payload_crc = u32_at(24);
    if head_len > MAX_HEADER {
        return Err(format!("{name}: corrupt (header length {head_len} bytes)"));
    }
    let size = file
        .metadata()
        .map_err(|e| format!("{name}: cannot read: {e}"))?
        .len();
    let wanted = PREFIX as u64 + u64::from(head_len) + payload_len;
    if size != wanted {
        return Err(format!(
            "{name}: {} ({size} bytes; its frame says {wanted})",
            if size < wanted {
                "cut short"
            } else {
                "has bytes beyond its end"
            }
        ));
    }
    let mut head = vec![0u8; head_len as usize];
    file.read_exact(&mut head)
        .map_err(|e| format!("{name}: cannot read: {e}"))?;
    if crc32fast::hash(&head) != head_crc {
        return Err(format!("{name}: corrupt (header checksum mismatch)"));
    }
    let header: FileHeader =
        crate::codec::from_bytes(&head).map_err(|e| format!("{name}: corrupt header: {e}"))?;
    let mut payload = Vec::with_capacity(payload_len as usize);
    file.read_to_end(&mut payload)
        .map_err(|e| format!("{name}: cannot read: {e}"))?;
    if crc32fast::hash(&payload) != payload_crc {
        return Err(format!(
            "{name}: corrupt (checksum mismatch over its {payload_len} bytes of state)"
        ));
    }
    if header.what != expect.what {
        return Err(format!(
            "{name}: holds the {} state, the {} state was expected",
            header.what, expect.what
        ));
    }
    if let Some(step) = expect.step
        && header.step != step
    {
        return Err(format!(
            "{name}: taken after {} windows, but its checkpoint is after {step}",
            header.step
        ));
    }
    if let Some(digest) = expect.case_digest
        && header.case_digest != digest
    {
        return Err(format!(
            "{name}: written for another case (case digest {:08x}, this run's is {digest:08x})",
            header.case_digest
        ));
    }
    Ok((header, payload))
}

/// Makes the partial folder of `step` complete: fsyncs it and renames it to `step_<n>`.
pub fn seal(out_dir: &Path, step: u64) -> Result<PathBuf, String> {
    let partial = partial_folder(out_dir, step);
    let done = out_dir.join(FOLDER).join(folder_name(step));
    let sync = |p: &Path| {
        std::fs::File::open(p)
            .and_then(|f| f.sync_all())
            .map_err(|e| format!("{}: cannot sync: {e}", p.display()))
    };
    sync(&partial)?;
    if done.exists() {
        std::fs::remove_dir_all(&done)
            .map_err(|e| format!("{}: cannot replace: {e}", done.display()))?;
    }
    std::fs::rename(&partial, &done)
        .map_err(|e| format!("renaming {} to {}: {e}", partial.display(), done.display()))?;
    sync(&out_dir.join(FOLDER))?;
    Ok(done)
}

/// Removes every complete checkpoint but the newest `keep`, and every partial folder.
pub fn prune(out_dir: &Path, keep: usize) -> Result<(), String> {
    let all = complete(out_dir)?;
    let old = all.len().saturating_sub(keep);
    for (_, folder) in &all[..old] {
        std::fs::remove_dir_all(folder)
            .map_err(|e| format!("{}: cannot remove: {e}", folder.display()))?;
    }
    remove_partials(out_dir)
}

/// Removes the `.partial` folders a killed run left.
pub fn remove_partials(out_dir: &Path) -> Result<(), String> {
    let dir = out_dir.join(FOLDER);
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return Ok(());
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if name.starts_with('.') && name.ends_with(".partial") {
            std::fs::remove_dir_all(entry.path())
                .map_err(|e| format!("{}: cannot remove: {e}", entry.path().display()))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("cosim-ckpt-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn header(step: u64) -> FileHeader {
        FileHeader {
            what: "fluid".into(),
            writer: "test".into(),
            step,
            case_digest: case_digest("[run]\n"),
        }
    }

    fn expect(step: u64) -> Expect<'static> {
        Expect {
            what: "fluid",
            step: Some(step),
            case_digest: Some(case_digest("[run]\n")),
        }
    }

    /// A file reads back as written; a flipped byte anywhere, a cut, an appended byte, another
    /// case, another window and another role are each refused with the file's name.
    #[test]
    fn a_damaged_or_foreign_file_is_refused_by_name() {
        let dir = temp("frame");
        let path = dir.join("fluid.ckpt");
        let payload: Vec<u8> = (0..5000u32).map(|i| (i * 7 % 251) as u8).collect();
        let size = write_file(&path, &header(12), &payload).unwrap();
        let (h, p) = read_file(&path, expect(12)).unwrap();
        assert_eq!((h, p), (header(12), payload.clone()));
        let good = std::fs::read(&path).unwrap();
        assert_eq!(good.len() as u64, size);
        let name = path.display().to_string();
        let refused = |bytes: &[u8], what: &str| {
            std::fs::write(&path, bytes).unwrap();
            let e = read_file(&path, expect(12)).unwrap_err();
            assert!(e.starts_with(&name) && e.contains(what), "{e}");
        };
        for k in [0, 9, 13, 20, 25, 30, good.len() / 2, good.len() - 1] {
            let mut bad = good.clone();
            bad[k] ^= 0x10;
            refused(&bad, "");
        }
        refused(&good[..good.len() - 100], "cut short");
        refused(&good[..10], "shorter than its frame");
        let mut longer = good.clone();
        longer.push(1);
        refused(&longer, "beyond its end");
        std::fs::write(&path, &good).unwrap();
        let e = read_file(
            &path,
            Expect {
                case_digest: Some(case_digest("[run]\ndt_s = 1\n")),
                ..expect(12)
            },
        )
        .unwrap_err();
        assert!(e.contains("another case"), "{e}");
        assert!(
            read_file(&path, expect(13))
                .unwrap_err()
                .contains("after 12 windows")
        );
        let e = read_file(
            &path,
            Expect {
                what: "structure",
                ..expect(12)
            },
        )
        .unwrap_err();
        assert!(e.contains("holds the fluid state"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Only sealed folders count; pruning keeps the newest and removes partial folders.
    #[test]
    fn sealed_folders_are_listed_and_pruned_oldest_first() {
        let out = temp("folders");
        for step in [10, 30, 20] {
            let p = partial_folder(&out, step);
            std::fs::create_dir_all(&p).unwrap();
            write_file(&file_in(&p, "fluid"), &header(step), b"x").unwrap();
            seal(&out, step).unwrap();
        }
        std::fs::create_dir_all(partial_folder(&out, 40)).unwrap();
        let steps: Vec<u64> = complete(&out).unwrap().iter().map(|c| c.0).collect();
        assert_eq!(steps, vec![10, 20, 30]);
        prune(&out, 2).unwrap();
        let steps: Vec<u64> = complete(&out).unwrap().iter().map(|c| c.0).collect();
        assert_eq!(steps, vec![20, 30]);
        assert!(!partial_folder(&out, 40).exists());
        assert!(complete(&out.join("nowhere")).unwrap().is_empty());
        let _ = std::fs::remove_dir_all(&out);
    }
}
