//! Run ids, service names and the iceoryx2 configuration every process of a run uses.
//!
//! Two runs must never meet, and a run must leave nothing behind. Both follow from one rule:
//! every iceoryx2 resource of a run lives under the prefix `cosim_<run id>_` (shared memory in
//! `/dev/shm`, static files under iceoryx2's root folder) and every service name starts with
//! `cosim/<run id>/`. The run id embeds the coordinator's pid, so the next run can tell a crashed
//! run's leftovers (pid gone) from a live run's and sweep them ([`sweep_stale_runs`]).

use std::path::{Path, PathBuf};

use iceoryx2::config::Config;
use iceoryx2::prelude::{FileName, SemanticString, ServiceName};

/// Directory where iceoryx2 keeps shared-memory segments (Linux).
const SHM_DIR: &str = "/dev/shm";
/// iceoryx2's default root folder for static service and node files (Linux build).
const IOX_ROOT: &str = "/tmp/iceoryx2";
/// Leading part of every file of every run.
const PREFIX_HEAD: &str = "cosim_";

/// Identifier of one coupled run: `<coordinator pid>x<nanoseconds since the epoch, hex>`.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct RunId(String);

/// Error for a malformed run id (it reaches us from a command line).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunIdError(pub String);

impl std::fmt::Display for RunIdError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "invalid run id `{}`: expected <pid>x<hex>, e.g. 4242x18f3a9c2d1e",
            self.0
        )
    }
}

impl std::error::Error for RunIdError {}

impl RunId {
    /// A fresh id for a run started by this process.
    pub fn generate() -> RunId {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos())
            .unwrap_or(0);
        RunId(format!("{}x{:x}", std::process::id(), nanos))
    }

    /// Parses and checks an id given on a command line.
    pub fn parse(text: &str) -> Result<RunId, RunIdError> {
        let bad = || RunIdError(text.to_string());
        let (pid, rest) = text.split_once('x').ok_or_else(bad)?;
        if pid.is_empty()
            || rest.is_empty()
            || !pid.bytes().all(|b| b.is_ascii_digit())
            || !rest.bytes().all(|b| b.is_ascii_hexdigit())
            || text.len() > 48
        {
            return Err(bad());
        }
        Ok(RunId(text.to_string()))
    }

    /// The id as text.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// Pid of the coordinator that started the run.
    pub fn coordinator_pid(&self) -> Option<u32> {
        self.0.split_once('x').and_then(|(p, _)| p.parse().ok())
    }

    /// 64-bit tag carried in every [`crate::wire::StepHeader`] (FNV-1a of the id).
    pub fn tag(&self) -> u64 {
        self.0.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
        })
    }

    /// The iceoryx2 file prefix of this run.
    pub fn prefix(&self) -> String {
        format!("{PREFIX_HEAD}{}_", self.0)
    }

    /// The iceoryx2 configuration of this run, built in code so that no config file is looked up
    /// (and no "No config file was loaded" warning is printed).
    pub fn iceoryx_config(&self) -> Result<Config, crate::ProtocolError> {
        let mut config = Config::default();
        config.global.prefix = FileName::new(self.prefix().as_bytes())
            .map_err(|e| crate::ProtocolError::Setup(format!("iceoryx2 prefix: {e:?}")))?;
        Ok(config)
    }

    /// Service name `cosim/<run id>/<channel>`.
    pub fn service(&self, channel: &str) -> Result<ServiceName, crate::ProtocolError> {
        let name = format!("cosim/{}/{channel}", self.0);
        ServiceName::new(&name)
            .map_err(|e| crate::ProtocolError::Setup(format!("service name `{name}`: {e:?}")))
    }
}

impl std::fmt::Display for RunId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// Every file that belongs to the run with this prefix, in shared memory and in iceoryx2's root.
fn files_with_prefix(prefix: &str) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let dirs = [
        PathBuf::from(SHM_DIR),
        PathBuf::from(IOX_ROOT),
        Path::new(IOX_ROOT).join("services"),
        Path::new(IOX_ROOT).join("nodes"),
    ];
    for dir in dirs {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries.flatten() {
            if entry.file_name().to_string_lossy().starts_with(prefix) {
                found.push(entry.path());
            }
        }
    }
    found
}

/// Files of this run that still exist (used by tests and by the coordinator's final check).
pub fn leftover_files(run: &RunId) -> Vec<PathBuf> {
    files_with_prefix(&run.prefix())
}

/// Removes what iceoryx2 leaves of a finished run.
///
/// After the last node of a prefix is gone, iceoryx2 0.10 still keeps the prefix's global
/// management segment (a node counter, `…global_mgmt`) because it is meant to be shared by all
/// users of a prefix. Our prefix is per run, so the segment is garbage once the run is over; no
/// iceoryx2 API removes it (only a hidden testing helper), hence this sweep. Call it only when
/// every process of the run has exited. Returns the files that could not be removed.
pub fn remove_run_files(run: &RunId) -> Vec<PathBuf> {
    files_with_prefix(&run.prefix())
        .into_iter()
        .filter(|path| std::fs::remove_file(path).is_err() && path.exists())
        .collect()
}

/// Removes the leftovers of runs whose coordinator process no longer exists (a coordinator that
/// was killed with SIGKILL cannot clean up after itself). Returns the run ids swept.
pub fn sweep_stale_runs() -> Vec<String> {
    let mut swept = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    for dir in [PathBuf::from(SHM_DIR), PathBuf::from(IOX_ROOT)] {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().to_string();
            let Some(rest) = name.strip_prefix(PREFIX_HEAD) else {
                continue;
            };
            let Some((id, _)) = rest.split_once('_') else {
                continue;
            };
            let _ = seen.insert(id.to_string());
        }
    }
    for id in seen {
        let Ok(run) = RunId::parse(&id) else {
            continue;
        };
        let alive = run
            .coordinator_pid()
            .is_some_and(|pid| Path::new(&format!("/proc/{pid}")).exists());
        if !alive {
            let _ = remove_run_files(&run);
            swept.push(id);
        }
    }
    swept
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_ids_round_trip_and_are_unique() {
        let a = RunId::generate();
        std::thread::sleep(std::time::Duration::from_micros(2));
        let b = RunId::generate();
        assert_ne!(a, b);
        assert_ne!(a.tag(), b.tag());
        assert_eq!(RunId::parse(a.as_str()).unwrap(), a);
        assert_eq!(a.coordinator_pid(), Some(std::process::id()));
        assert!(a.prefix().starts_with("cosim_"));
    }

    #[test]
    fn malformed_run_ids_are_refused() {
        for bad in ["", "x", "12x", "x12", "12y34", "12x3g", "1 2x3", "../x1"] {
            assert!(RunId::parse(bad).is_err(), "{bad:?} accepted");
        }
    }
}
