//! Process liveness from `/proc` (Linux), used on both sides of every wait.

/// State letter of a process from `/proc/<pid>/stat` (`R`, `S`, `T` stopped, `Z` zombie …), or
/// `None` if there is no such process.
pub fn process_state(pid: u32) -> Option<char> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name is in parentheses and may contain spaces: the state follows the last ')'.
    let after = &stat[stat.rfind(')')? + 1..];
    after.trim_start().chars().next()
}

/// When a process started (from `/proc/<pid>/stat` and the boot time in `/proc/stat`, to the
/// second of the boot time), or `None` if there is no such process.
pub fn start_time(pid: u32) -> Option<std::time::SystemTime> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // Fields after the command name start with field 3 (state); field 22 is the start time in
    // clock ticks after boot.
    let ticks: u64 = stat[stat.rfind(')')? + 1..]
        .split_whitespace()
        .nth(19)?
        .parse()
        .ok()?;
    let boot: u64 = std::fs::read_to_string("/proc/stat")
        .ok()?
        .lines()
        .find_map(|l| l.strip_prefix("btime "))?
        .trim()
        .parse()
        .ok()?;
    // SAFETY: sysconf has no preconditions.
    let hz = unsafe { libc::sysconf(libc::_SC_CLK_TCK) };
    let hz = u64::try_from(hz).ok().filter(|&h| h > 0)?;
    let after_boot = std::time::Duration::from_secs(ticks / hz)
        + std::time::Duration::from_nanos((ticks % hz) * 1_000_000_000 / hz);
    std::time::UNIX_EPOCH.checked_add(std::time::Duration::from_secs(boot) + after_boot)
}

/// Whether a process exists and has not terminated (a zombie counts as dead).
pub fn process_alive(pid: u32) -> bool {
    matches!(process_state(pid), Some(s) if s != 'Z' && s != 'X' && s != 'x')
}

/// Whether a process is stopped by a signal (SIGSTOP, SIGTSTP) or a tracer.
pub fn process_stopped(pid: u32) -> bool {
    matches!(process_state(pid), Some('T') | Some('t'))
}

/// Human name of a signal number.
pub fn signal_name(signal: i32) -> &'static str {
    match signal {
        1 => "SIGHUP",
        2 => "SIGINT",
        3 => "SIGQUIT",
        4 => "SIGILL",
        6 => "SIGABRT",
        7 => "SIGBUS",
        8 => "SIGFPE",
        9 => "SIGKILL",
        11 => "SIGSEGV",
        13 => "SIGPIPE",
        15 => "SIGTERM",
        19 => "SIGSTOP",
        _ => "signal",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn this_process_is_alive_and_running() {
        let me = std::process::id();
        assert!(process_alive(me));
        assert!(!process_stopped(me));
        assert!(matches!(process_state(me), Some('R') | Some('S')));
    }

    #[test]
    fn this_process_started_in_the_past() {
        let started = start_time(std::process::id()).expect("our own start time");
        let now = std::time::SystemTime::now();
        assert!(started <= now + std::time::Duration::from_secs(2));
        assert!(now.duration_since(started).unwrap() < std::time::Duration::from_secs(86_400));
    }

    #[test]
    fn a_reaped_child_is_dead() {
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let pid = child.id();
        let _ = child.wait().unwrap();
        assert!(!process_alive(pid));
    }
}
