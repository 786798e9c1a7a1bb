//! The temporary files of [`crate::AtomicFile`] and the cleanup of those a killed run left
//! behind ([`remove_stale_partials`]).
//!
//! A temporary is named `.tracksuit-<pid>-<random>.partial`, `<pid>` the writing process. A
//! process killed with `kill -9` (or a power cut) cannot remove its temporary, so the next write
//! into the same folder removes every temporary of that naming that is a regular file and is
//! stale: its process is gone (Linux: no `/proc/<pid>`) and it was not modified for
//! [`DEAD_OWNER_IDLE`], or it was not modified for [`LIVE_OWNER_IDLE`] whatever its pid says
//! (a pid reused, another system's pid, no `/proc`). Temporaries of the older naming without a
//! pid (`.tracksuit-XXXXXX.partial`) are removed after [`UNKNOWN_OWNER_IDLE`]. Nothing else is
//! ever removed: not other names, not links, not folders, not this process's own temporaries.

use std::collections::HashSet;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, SystemTime};

/// Start of every temporary's name.
pub(crate) const PARTIAL_PREFIX: &str = ".tracksuit-";
/// End of every temporary's name.
pub(crate) const PARTIAL_SUFFIX: &str = ".partial";
/// Random characters in a temporary's name.
pub(crate) const PARTIAL_RANDOM_CHARS: usize = 6;

/// A temporary whose process is gone is removed once it was not modified for this long (a
/// live writer touches its file continuously; the margin covers a pid seen from another pid
/// namespace sharing the folder).
pub const DEAD_OWNER_IDLE: Duration = Duration::from_secs(10);
/// A temporary of the old naming (no pid) is removed once it was not modified for this long.
pub const UNKNOWN_OWNER_IDLE: Duration = Duration::from_secs(60 * 60);
/// Any temporary of our naming not modified for this long is stale, whatever its pid.
pub const LIVE_OWNER_IDLE: Duration = Duration::from_secs(24 * 60 * 60);

/// The name start of this process's temporaries: `.tracksuit-<pid>-`.
pub(crate) fn partial_prefix() -> String {
    format!("{PARTIAL_PREFIX}{}-", std::process::id())
}

/// Who wrote a temporary, read from its name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Owner {
    /// `.tracksuit-<pid>-<random>.partial`.
    Process(u32),
    /// `.tracksuit-<random>.partial` (before the pid was in the name).
    Unknown,
}

/// The owner of a file named `name`, or `None` when the name is not one of ours.
fn owner_of(name: &str) -> Option<Owner> {
    let middle = name
        .strip_prefix(PARTIAL_PREFIX)?
        .strip_suffix(PARTIAL_SUFFIX)?;
    let is_random =
        |s: &str| s.len() == PARTIAL_RANDOM_CHARS && s.chars().all(|c| c.is_ascii_alphanumeric());
    match middle.split_once('-') {
        Some((pid, random))
            if is_random(random) && !pid.is_empty() && pid.chars().all(|c| c.is_ascii_digit()) =>
        {
            pid.parse().ok().map(Owner::Process)
        }
        None if is_random(middle) => Some(Owner::Unknown),
        _ => None,
    }
}

/// Whether the process `pid` is known to have ended (Linux, with `/proc` mounted); `false`
/// where that cannot be known.
fn process_gone(pid: u32) -> bool {
    cfg!(target_os = "linux")
        && Path::new("/proc/self").exists()
        && !Path::new("/proc").join(pid.to_string()).exists()
}

fn is_stale(owner: Owner, idle: Duration) -> bool {
    match owner {
        Owner::Process(pid) if pid == std::process::id() => false,
        Owner::Process(pid) => {
            idle >= LIVE_OWNER_IDLE || (idle >= DEAD_OWNER_IDLE && process_gone(pid))
        }
        Owner::Unknown => idle >= UNKNOWN_OWNER_IDLE,
    }
}

/// Removes the stale temporaries of our naming in `dir` (see the module notes); returns how
/// many. Entries that vanish or cannot be read meanwhile are left alone.
pub fn remove_stale_partials(dir: &Path) -> io::Result<usize> {
    let now = SystemTime::now();
    let mut removed = 0;
    for entry in std::fs::read_dir(dir)?.flatten() {
        let name = entry.file_name();
        let Some(owner) = name.to_str().and_then(owner_of) else {
            continue;
        };
        // Not followed: a link or a folder of our naming is not ours.
        let Ok(meta) = std::fs::symlink_metadata(entry.path()) else {
            continue;
        };
        let idle = meta
            .modified()
            .ok()
            .and_then(|m| now.duration_since(m).ok())
            .unwrap_or(Duration::ZERO);
        if meta.is_file() && is_stale(owner, idle) && std::fs::remove_file(entry.path()).is_ok() {
            removed += 1;
        }
    }
    Ok(removed)
}

/// [`remove_stale_partials`] once per folder and process (a folder of a thousand outputs is
/// listed once, not a thousand times); failures are ignored, as cleaning is a courtesy.
pub(crate) fn remove_stale_partials_once(dir: &Path) {
    static CLEANED: OnceLock<Mutex<HashSet<PathBuf>>> = OnceLock::new();
    let first_time = match CLEANED.get_or_init(Mutex::default).lock() {
        Ok(mut cleaned) => cleaned.insert(dir.to_path_buf()),
        Err(_) => false,
    };
    if first_time {
        let _ = remove_stale_partials(dir);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs::File;

    /// A pid that has certainly ended: a child that ran and was waited for.
    fn dead_pid() -> u32 {
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let pid = child.id();
        child.wait().unwrap();
        pid
    }

    fn backdate(path: &Path, by: Duration) {
        let file = File::options().write(true).open(path).unwrap();
        file.set_modified(SystemTime::now() - by).unwrap();
    }

    #[test]
    fn names_are_read_strictly() {
        assert_eq!(
            owner_of(".tracksuit-1234-aB3xZ9.partial"),
            Some(Owner::Process(1234))
        );
        assert_eq!(owner_of(".tracksuit-aB3xZ9.partial"), Some(Owner::Unknown));
        for other in [
            ".tracksuit-1234-aB3x.partial",
            ".tracksuit--aB3xZ9.partial",
            "tracksuit-1234-aB3xZ9.partial",
            ".tracksuit-1234-aB3xZ9.glb",
            "walk.glb",
            ".tracksuit-12a4-aB3xZ9.partial",
        ] {
            assert_eq!(owner_of(other), None, "{other}");
        }
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn a_dead_writers_partial_is_removed_and_nothing_else() {
        let dir = tempfile::tempdir().unwrap();
        let dead = dir
            .path()
            .join(format!(".tracksuit-{}-aB3xZ9.partial", dead_pid()));
        let dead_fresh = dir
            .path()
            .join(format!(".tracksuit-{}-fresh1.partial", dead_pid()));
        let mine = dir
            .path()
            .join(format!(".tracksuit-{}-mine01.partial", std::process::id()));
        let legacy_old = dir.path().join(".tracksuit-Old123.partial");
        let legacy_new = dir.path().join(".tracksuit-New123.partial");
        let user = dir.path().join("walk.glb");
        for file in [&dead, &dead_fresh, &mine, &legacy_old, &legacy_new, &user] {
            std::fs::write(file, "x").unwrap();
        }
        for file in [&dead, &mine, &user] {
            backdate(file, Duration::from_secs(60));
        }
        backdate(&legacy_old, UNKNOWN_OWNER_IDLE + Duration::from_secs(60));
        let folder = dir
            .path()
            .join(format!(".tracksuit-{}-folder.partial", dead_pid()));
        std::fs::create_dir(&folder).unwrap();
        let link = dir
            .path()
            .join(format!(".tracksuit-{}-link01.partial", dead_pid()));
        std::os::unix::fs::symlink(&user, &link).unwrap();

        assert_eq!(remove_stale_partials(dir.path()).unwrap(), 2);
        assert!(
            !dead.exists() && !legacy_old.exists(),
            "stale partials removed"
        );
        for kept in [&dead_fresh, &mine, &legacy_new, &user, &folder, &link] {
            assert!(
                std::fs::symlink_metadata(kept).is_ok(),
                "{} kept",
                kept.display()
            );
        }
    }

    #[test]
    fn anything_of_our_naming_idle_for_a_day_is_removed() {
        let dir = tempfile::tempdir().unwrap();
        // pid 1 is alive everywhere; the age alone makes it stale
        let old = dir.path().join(".tracksuit-1-aB3xZ9.partial");
        std::fs::write(&old, "x").unwrap();
        backdate(&old, LIVE_OWNER_IDLE + Duration::from_secs(1));
        assert_eq!(remove_stale_partials(dir.path()).unwrap(), 1);
        assert!(!old.exists());
    }
}
