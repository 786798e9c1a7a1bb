//! A writer killed with SIGKILL in the middle of a write leaves its temporary behind; the next
//! write into the folder removes it. The writer is this test binary itself, run as a child.

use std::io::Write;
use std::path::Path;
use std::time::Duration;

use tracksuit_fs::AtomicFile;

/// Set for the child: the folder it writes into.
const CHILD_DIR: &str = "TRACKSUIT_FS_KILLED_WRITER_DIR";

/// The child: writes 4 MB into an [`AtomicFile`], says `ready` (libtest may print it after the
/// test name on the same line), and waits to be killed.
#[test]
#[ignore = "run as a child by a_killed_writers_partial_is_removed_by_the_next_write"]
fn child_writes_until_killed() {
    let Some(dir) = std::env::var_os(CHILD_DIR) else {
        return;
    };
    let mut file = AtomicFile::create(&Path::new(&dir).join("out.glb")).unwrap();
    for _ in 0..4 {
        file.write_all(&vec![7u8; 1 << 20]).unwrap();
    }
    file.flush().unwrap();
    println!("ready");
    std::io::stdout().flush().unwrap();
    std::thread::sleep(Duration::from_secs(120));
}

#[cfg(target_os = "linux")]
fn partials(dir: &Path) -> Vec<std::path::PathBuf> {
    let ours = |p: &Path| {
        p.file_name()
            .is_some_and(|n| n.to_string_lossy().starts_with(".tracksuit-"))
    };
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| ours(p))
        .collect()
}

#[cfg(target_os = "linux")]
#[test]
fn a_killed_writers_partial_is_removed_by_the_next_write() {
    use std::io::{BufRead, BufReader};
    use std::process::{Command, Stdio};
    use std::time::SystemTime;
    let dir = tempfile::tempdir().unwrap();
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "--ignored",
            "--exact",
            "child_writes_until_killed",
            "--nocapture",
            "--test-threads",
            "1",
        ])
        .env(CHILD_DIR, dir.path())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    let ready = BufReader::new(stdout)
        .lines()
        .map_while(Result::ok)
        .any(|line| line.trim_end().ends_with("ready"));
    assert!(ready, "the child wrote its file");
    child.kill().unwrap(); // SIGKILL: no destructor runs
    child.wait().unwrap();
    let left = partials(dir.path());
    assert_eq!(left.len(), 1, "the kill left the temporary: {left:?}");
    assert!(std::fs::metadata(&left[0]).unwrap().len() >= 4 << 20);
    assert!(
        !dir.path().join("out.glb").exists(),
        "nothing under the target's name"
    );

    // A later run, more than DEAD_OWNER_IDLE after the kill.
    let file = std::fs::File::options().write(true).open(&left[0]).unwrap();
    file.set_modified(SystemTime::now() - tracksuit_fs::DEAD_OWNER_IDLE - Duration::from_secs(1))
        .unwrap();
    tracksuit_fs::write_atomically(&dir.path().join("other.txt"), b"x").unwrap();
    assert!(
        partials(dir.path()).is_empty(),
        "the stale temporary was removed: {:?}",
        partials(dir.path())
    );
    assert!(dir.path().join("other.txt").is_file());
}
