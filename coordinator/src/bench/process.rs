//! One `coordinator run` as a child process, with its wall time and peak memory.

use std::path::Path;
use std::time::Instant;

/// This coordinator's executable. When it was rebuilt while a long benchmark runs, Linux names
/// the running (replaced) file `… (deleted)`: the runs then use the new file at the same path.
fn coordinator_exe() -> Result<std::path::PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| format!("finding the coordinator: {e}"))?;
    if exe.exists() {
        return Ok(exe);
    }
    let text = exe.to_string_lossy();
    match text.strip_suffix(" (deleted)") {
        Some(original) if Path::new(original).exists() => Ok(original.into()),
        _ => Err(format!(
            "the coordinator executable {} is gone",
            exe.display()
        )),
    }
}

/// What one `coordinator run` process gave.
pub struct RunResult {
    /// Process start to exit, s.
    pub wall_s: f64,
    /// Largest resident set of the run's processes, MiB.
    pub peak_rss_mib: f64,
    /// Exit code (−1: killed by a signal).
    pub exit: i32,
    /// The last line of its standard error that says `error` (empty if none).
    pub message: String,
}

/// Runs `coordinator run` in a child process and waits for it with `wait4`, which also returns
/// the largest resident set of the child and of every process it waited for (the participants).
pub fn run_case(
    case: &Path,
    out: &Path,
    overrides: &[String],
    env: &[String],
) -> Result<RunResult, String> {
    let exe = coordinator_exe()?;
    let mut cmd = std::process::Command::new(exe);
    cmd.arg("run")
        .arg(case)
        .arg("--out")
        .arg(out)
        .arg("--overwrite")
        .arg("--quiet")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped());
    for o in overrides {
        cmd.arg("--set").arg(o);
    }
    for e in env {
        if let Some((k, v)) = e.split_once('=') {
            cmd.env(k, v);
        }
    }
    let started = Instant::now();
    let child = cmd
        .spawn()
        .map_err(|e| format!("starting coordinator run: {e}"))?;
    let pid = child.id() as libc::pid_t;
    let mut stderr = child.stderr;
    // Read stderr while the child runs so that a full pipe never blocks it.
    let reader = std::thread::spawn(move || {
        let mut text = String::new();
        if let Some(s) = stderr.as_mut() {
            let _ = std::io::Read::read_to_string(s, &mut text);
        }
        text
    });
    let mut status: libc::c_int = 0;
    // SAFETY: an all-zero rusage is a valid value of this plain C struct.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: `pid` is our own child, not yet waited for (the `Child` handle is never waited).
    let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    let wall_s = started.elapsed().as_secs_f64();
    let text = reader.join().unwrap_or_default();
    if r != pid {
        return Err(format!(
            "waiting for coordinator run: {}",
            std::io::Error::last_os_error()
        ));
    }
    let exit = if libc::WIFEXITED(status) {
        libc::WEXITSTATUS(status)
    } else {
        -1
    };
    let message = text
        .lines()
        .rev()
        .find(|l| l.contains("error"))
        .unwrap_or("")
        .to_string();
    Ok(RunResult {
        message,
        wall_s,
        // ru_maxrss is in KiB on Linux.
        peak_rss_mib: usage.ru_maxrss as f64 / 1024.0,
        exit,
    })
}
