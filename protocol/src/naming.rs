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

    /// When the run was started (the id's time stamp).
    pub fn created(&self) -> Option<std::time::SystemTime> {
        let (_, nanos) = self.0.split_once('x')?;
        let nanos = u128::from_str_radix(nanos, 16).ok()?;
        let nanos = u64::try_from(nanos).ok()?;
        std::time::UNIX_EPOCH.checked_add(std::time::Duration::from_nanos(nanos))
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

/// Every file that belongs to the run with this prefix: in shared memory, in iceoryx2's root
/// and its service and node folders, and the folders of the run's nodes
/// (`nodes/<node id>/`, named by node id, not by prefix) with what they hold. A folder comes
/// after its contents, so removing in order empties it first.
fn files_with_prefix(prefix: &str) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let nodes = Path::new(IOX_ROOT).join("nodes");
    let dirs = [
        PathBuf::from(SHM_DIR),
        PathBuf::from(IOX_ROOT),
        Path::new(IOX_ROOT).join("services"),
        nodes.clone(),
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
    let Ok(entries) = std::fs::read_dir(&nodes) else {
        return found;
    };
    for entry in entries.flatten() {
        if !entry.file_type().is_ok_and(|t| t.is_dir()) {
            continue;
        }
        let Ok(inner) = std::fs::read_dir(entry.path()) else {
            continue;
        };
        let (mut ours, mut others) = (Vec::new(), false);
        for e in inner.flatten() {
            if e.file_name().to_string_lossy().starts_with(prefix) {
                ours.push(e.path());
            } else {
                others = true;
            }
        }
        if !ours.is_empty() {
            found.extend(ours);
            if !others {
                found.push(entry.path());
            }
        }
    }
    found
}

/// Files of this run that still exist, folders of its nodes included (used by tests and by the
/// coordinator's final check).
pub fn leftover_files(run: &RunId) -> Vec<PathBuf> {
    files_with_prefix(&run.prefix())
}

/// Takes the group and other permission bits off every file and folder of the run that has
/// them and belongs to this user; returns those it could not change.
///
/// iceoryx2 0.10 makes every file of a run readable and writable by its owner only, with two
/// exceptions: the prefix's node counter (`…node.<version>.global_mgmt` in shared memory, 16
/// bytes), which it sets to mode 0666 on purpose because it is meant to be shared by every
/// user of a prefix, and the node folders (`nodes/<node id>/`, 0750 less the umask). Neither
/// has a setting. Our prefix is per run and every process of a run runs as the same user, so
/// both are restricted here, right after each process creates its node (the node counter by
/// the coordinator's first node, before any participant starts). Only group and other bits
/// are taken off: the owner bits, which iceoryx2 uses to mark a file as initialised, stay as
/// they are. A umask would not do: iceoryx2 sets the node counter's mode explicitly (fchmod
/// ignores the umask), and a umask is process-wide, so it would also close the run's outputs
/// to the group.
pub fn restrict_run_files(run: &RunId) -> Vec<PathBuf> {
    use std::os::unix::fs::{MetadataExt, PermissionsExt};
    // SAFETY: geteuid has no preconditions and cannot fail.
    let me = unsafe { libc::geteuid() };
    let mut failed = Vec::new();
    for path in files_with_prefix(&run.prefix()) {
        let Ok(meta) = std::fs::symlink_metadata(&path) else {
            continue;
        };
        let mode = meta.permissions().mode() & 0o7777;
        if meta.file_type().is_symlink() || meta.uid() != me || mode & 0o077 == 0 {
            continue;
        }
        let narrowed = std::fs::Permissions::from_mode(mode & 0o700);
        if std::fs::set_permissions(&path, narrowed).is_err() && path.exists() {
            failed.push(path);
        }
    }
    failed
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
        .filter(|path| {
            let removed = if path.is_dir() {
                std::fs::remove_dir(path)
            } else {
                std::fs::remove_file(path)
            };
            removed.is_err() && path.exists()
        })
        .collect()
}

/// Whether the coordinator that started `run` still runs: its pid exists and the process with
/// that pid started before the run did (a later one got the pid of a dead coordinator).
fn coordinator_alive(run: &RunId) -> bool {
    let Some(pid) = run.coordinator_pid() else {
        return false;
    };
    if !Path::new(&format!("/proc/{pid}")).exists() {
        return false;
    }
    // A start time that cannot be read proves nothing: the process counts as the coordinator.
    let Some(started) = crate::process::start_time(pid) else {
        return true;
    };
    // The start time is known to the second of the boot time: allow two.
    run.created()
        .is_none_or(|created| started <= created + std::time::Duration::from_secs(2))
}

/// Removes the files of a run whose coordinator is gone once no node of the run is alive any
/// more, waiting up to 1 s for the others to go; returns whether it did. A participant that
/// outlived its coordinator calls it after its own nodes are gone, so the last one out leaves
/// nothing behind (two that leave at the same moment both remove, which is harmless). If
/// another process of the run lives on (stopped, hung), the next `coordinator run` sweeps
/// ([`sweep_stale_runs`]).
pub fn remove_orphaned_run(run: &RunId) -> bool {
    use iceoryx2::prelude::{CallbackProgression, Node, NodeState};
    if coordinator_alive(run) {
        return false;
    }
    let Ok(config) = run.iceoryx_config() else {
        return false;
    };
    let give_up = std::time::Instant::now() + std::time::Duration::from_secs(1);
    loop {
        let mut others = false;
        let listed = Node::<crate::channel::Ipc>::list(&config, |state| {
            if !matches!(state, NodeState::Dead(_)) {
                others = true;
            }
            CallbackProgression::Continue
        });
        if listed.is_ok() && !others {
            return remove_run_files(run).is_empty();
        }
        if listed.is_err() || std::time::Instant::now() >= give_up {
            return false;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
}

/// Removes the leftovers of runs whose coordinator process no longer exists (a coordinator that
/// was killed with SIGKILL cannot clean up after itself). Returns the run ids swept.
pub fn sweep_stale_runs() -> Vec<String> {
    let mut swept = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    for path in files_with_prefix(PREFIX_HEAD) {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        let Some(rest) = name.strip_prefix(PREFIX_HEAD) else {
            continue;
        };
        let Some((id, _)) = rest.split_once('_') else {
            continue;
        };
        let _ = seen.insert(id.to_string());
    }
    for id in seen {
        let Ok(run) = RunId::parse(&id) else {
            continue;
        };
        if !coordinator_alive(&run) {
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

    /// A run id of a coordinator that is gone: the pid of a reaped child.
    fn dead_run() -> RunId {
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let pid = child.id();
        let _ = child.wait().unwrap();
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap()
            .as_nanos();
        RunId::parse(&format!("{pid}x{nanos:x}")).unwrap()
    }

    /// Lays out what a SIGKILL of every process of a run leaves: the node counter in shared
    /// memory (mode 0666, as iceoryx2 makes it), a node monitor, and a node folder (0750) with
    /// its tags.
    fn fake_leftovers(run: &RunId) -> Vec<PathBuf> {
        use std::os::unix::fs::{DirBuilderExt, PermissionsExt};
        let p = run.prefix();
        let nodes = Path::new(IOX_ROOT).join("nodes");
        std::fs::DirBuilder::new()
            .recursive(true)
            .mode(0o750)
            .create(&nodes)
            .unwrap();
        let node_dir = nodes.join(format!("9{}", run.tag()));
        std::fs::DirBuilder::new()
            .mode(0o750)
            .create(&node_dir)
            .unwrap();
        let files = vec![
            Path::new(SHM_DIR).join(format!("{p}9204dd_node.0_10_0.global_mgmt")),
            nodes.join(format!("{p}1234.node_monitor")),
            node_dir.join(format!("{p}5678.port_tag")),
            node_dir.join(format!("{p}node.details")),
        ];
        for f in &files {
            std::fs::write(f, b"x").unwrap();
            std::fs::set_permissions(f, std::fs::Permissions::from_mode(0o666)).unwrap();
        }
        std::fs::set_permissions(&node_dir, std::fs::Permissions::from_mode(0o750)).unwrap();
        let mut all = files;
        all.push(node_dir);
        all
    }

    #[test]
    fn restricting_takes_group_and_other_bits_off_every_file_of_the_run() {
        use std::os::unix::fs::PermissionsExt;
        // A run of this process, which no concurrent sweep removes.
        let run = RunId::generate();
        let made = fake_leftovers(&run);
        let mut listed = leftover_files(&run);
        listed.sort();
        let mut want = made.clone();
        want.sort();
        assert_eq!(listed, want, "leftover_files must find the node folder too");
        assert!(restrict_run_files(&run).is_empty());
        for f in &made {
            let mode = std::fs::metadata(f).unwrap().permissions().mode() & 0o777;
            assert_eq!(mode & 0o077, 0, "{} is {mode:o}", f.display());
            assert_eq!(mode & 0o700, if f.is_dir() { 0o700 } else { 0o600 });
        }
        assert!(remove_run_files(&run).is_empty());
        assert!(leftover_files(&run).is_empty());
    }

    #[test]
    fn the_sweep_removes_what_a_killed_run_left_and_spares_a_live_one() {
        let dead = dead_run();
        let made = fake_leftovers(&dead);
        // Ours is alive: a run of this process, started now.
        let live = RunId::generate();
        let live_made = fake_leftovers(&live);
        // A run whose coordinator pid now belongs to a process started after it (ours, a day
        // later): the pid was reused, the run is dead.
        let nanos = live.created().unwrap() - std::time::Duration::from_secs(86_400);
        let nanos = nanos
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap()
            .as_nanos();
        let reused = RunId::parse(&format!("{}x{nanos:x}", std::process::id())).unwrap();
        let _ = fake_leftovers(&reused);
        // (Another coordinator starting now may sweep the dead ones first: check the files.)
        let swept = sweep_stale_runs();
        assert!(!swept.contains(&live.to_string()), "{swept:?}");
        assert!(
            made.iter().all(|f| !f.exists()),
            "{:?}",
            leftover_files(&dead)
        );
        assert!(leftover_files(&reused).is_empty());
        assert!(live_made.iter().all(|f| f.exists()));
        assert!(remove_run_files(&live).is_empty());
    }

    #[test]
    fn malformed_run_ids_are_refused() {
        for bad in ["", "x", "12x", "x12", "12y34", "12x3g", "1 2x3", "../x1"] {
            assert!(RunId::parse(bad).is_err(), "{bad:?} accepted");
        }
    }
}
