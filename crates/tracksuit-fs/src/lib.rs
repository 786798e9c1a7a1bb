//! Files: [`npy`] arrays, [`escape`] for quoting input in messages, [`encoding`] for naming
//! text that is UTF-16, binary or CR-only (one rule for every reader), and atomic writes:
//! everything tracksuit writes goes to a temporary file in the target's folder, is flushed to
//! disk, and is renamed over the target only when complete, so an
//! interrupted run never leaves a half-written file (and an existing one stays intact).
//! Only new paths and regular files are written ([`check_output_target`]: never a device, a
//! pipe or a folder), and a temporary left by a killed run is removed by the next write into
//! its folder ([`remove_stale_partials`]).

use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use tempfile::NamedTempFile;

pub mod encoding;
pub mod escape;
pub mod npy;
mod output_target;
mod stale_partials;

pub use output_target::{NotRegularFile, OutputTarget, check_output_target};
pub use stale_partials::{
    DEAD_OWNER_IDLE, LIVE_OWNER_IDLE, UNKNOWN_OWNER_IDLE, remove_stale_partials,
};
use stale_partials::{
    PARTIAL_RANDOM_CHARS, PARTIAL_SUFFIX, partial_prefix, remove_stale_partials_once,
};

/// Buffer size of [`AtomicFile`].
const BUFFER_BYTES: usize = 1 << 20;

/// A file being written; it appears at its target path only on [`AtomicFile::commit`].
/// Dropped without committing, it leaves nothing behind; killed, it leaves a temporary
/// `.tracksuit-<pid>-<random>.partial` that the next write into the folder removes.
pub struct AtomicFile {
    out: BufWriter<NamedTempFile>,
    target: PathBuf,
}

/// The folder holding `target` (`.` for a bare file name).
pub fn parent_dir(target: &Path) -> &Path {
    match target.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    }
}

fn temp_in(dir: &Path) -> io::Result<NamedTempFile> {
    let prefix = partial_prefix();
    let mut builder = tempfile::Builder::new();
    builder
        .prefix(&prefix)
        .suffix(PARTIAL_SUFFIX)
        .rand_bytes(PARTIAL_RANDOM_CHARS);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o644));
    }
    builder.tempfile_in(dir)
}

impl AtomicFile {
    /// Starts writing `target` (its folder must exist). Fails with [`NotRegularFile`] (kind
    /// [`io::ErrorKind::InvalidInput`]) when `target` is not a new path or a regular file, and
    /// first removes the stale temporaries of killed runs in the folder.
    pub fn create(target: &Path) -> io::Result<Self> {
        check_output_target(target)?;
        let dir = parent_dir(target);
        remove_stale_partials_once(dir);
        let temp = temp_in(dir)?;
        Ok(Self {
            out: BufWriter::with_capacity(BUFFER_BYTES, temp),
            target: target.to_path_buf(),
        })
    }

    /// The path the file will have.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Flushes, syncs to disk, checks again that the target is a new path or a regular file
    /// (it may have changed while the file was written), renames onto it and syncs the folder.
    pub fn commit(self) -> io::Result<()> {
        let temp = self.out.into_inner().map_err(|e| e.into_error())?;
        temp.as_file().sync_all()?;
        check_output_target(&self.target)?;
        temp.persist(&self.target).map_err(|e| e.error)?;
        sync_dir(parent_dir(&self.target))
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.out.write(buf)
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.out.write_all(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }
}

/// Writes `bytes` to `target` atomically.
pub fn write_atomically(target: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut file = AtomicFile::create(target)?;
    file.write_all(bytes)?;
    file.commit()
}

#[cfg(unix)]
fn sync_dir(dir: &Path) -> io::Result<()> {
    std::fs::File::open(dir)?.sync_all()
}

#[cfg(not(unix))]
fn sync_dir(_dir: &Path) -> io::Result<()> {
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn appears_only_on_commit_and_replaces() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        std::fs::write(&path, "old").unwrap();
        let mut f = AtomicFile::create(&path).unwrap();
        f.write_all(b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
        f.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            1,
            "no temporary left"
        );
    }

    #[test]
    fn dropped_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("b.txt");
        let mut f = AtomicFile::create(&path).unwrap();
        f.write_all(b"half").unwrap();
        drop(f);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn a_folder_is_refused_at_create_and_at_commit() {
        let dir = tempfile::tempdir().unwrap();
        let error = AtomicFile::create(dir.path())
            .err()
            .expect("a folder is refused");
        assert_eq!(error.kind(), io::ErrorKind::InvalidInput, "{error}");
        let path = dir.path().join("d.txt");
        let mut f = AtomicFile::create(&path).unwrap();
        f.write_all(b"x").unwrap();
        std::fs::create_dir(&path).unwrap();
        let error = f
            .commit()
            .expect_err("the target became a folder meanwhile");
        assert!(error.to_string().contains("is a folder"), "{error}");
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            1,
            "no temporary left"
        );
    }

    #[cfg(unix)]
    #[test]
    fn a_device_is_never_replaced() {
        for device in ["/dev/null", "/dev/full"] {
            let error = write_atomically(Path::new(device), b"x").expect_err("refused");
            assert!(
                error.to_string().contains("is a character device"),
                "{error}"
            );
            let meta = std::fs::symlink_metadata(device).unwrap();
            assert!(!meta.is_file(), "{device} is still a device");
        }
    }

    #[cfg(unix)]
    #[test]
    fn a_link_to_a_file_is_replaced_and_its_file_kept() {
        let dir = tempfile::tempdir().unwrap();
        let original = dir.path().join("original.txt");
        std::fs::write(&original, "original").unwrap();
        let link = dir.path().join("link.txt");
        std::os::unix::fs::symlink(&original, &link).unwrap();
        write_atomically(&link, b"new").unwrap();
        assert!(
            std::fs::symlink_metadata(&link).unwrap().is_file(),
            "the link became the new file"
        );
        assert_eq!(std::fs::read_to_string(&link).unwrap(), "new");
        assert_eq!(std::fs::read_to_string(&original).unwrap(), "original");
    }

    #[test]
    fn temporaries_carry_the_pid() {
        let dir = tempfile::tempdir().unwrap();
        let _f = AtomicFile::create(&dir.path().join("e.txt")).unwrap();
        let names: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        let prefix = format!(".tracksuit-{}-", std::process::id());
        assert!(
            names.len() == 1 && names[0].starts_with(&prefix) && names[0].ends_with(".partial"),
            "{names:?}"
        );
    }

    #[cfg(unix)]
    #[test]
    fn files_are_readable_by_others() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.txt");
        write_atomically(&path, b"x").unwrap();
        let mode = std::fs::metadata(&path).unwrap().permissions().mode() & 0o777;
        assert!(mode & 0o044 != 0, "group/others can read: {mode:o}");
    }
}
