//! [`check_output_target`]: what tracksuit may write over. Only a new path or a regular file:
//! never a device (`/dev/null`, `/dev/full`), a named pipe, a socket or a folder, nor a symbolic
//! link to one of those, `--force` or not.
//!
//! A symbolic link to a regular file (or to nothing) is itself replaced, as `mv` and `sed -i`
//! do: the new file takes the link's name and the file it pointed to stays as it was, so a link
//! can never send a write outside the folder the user named.

use std::fmt;
use std::fs::{FileType, Metadata};
use std::io;
use std::path::{Path, PathBuf};

use crate::escape::Escaped;

/// What an output path names now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputTarget {
    /// Nothing: the file will be created.
    New,
    /// A regular file: it will be replaced.
    File,
    /// A symbolic link to a regular file or to nothing: the link will be replaced by the file.
    Link,
}

impl OutputTarget {
    /// Whether something is at the path (replacing it needs the user's consent, `--force`).
    pub fn exists(self) -> bool {
        self != OutputTarget::New
    }
}

/// Why a path cannot be written: it names something that is not a regular file.
#[derive(Debug, Clone)]
pub struct NotRegularFile {
    /// The output path.
    pub path: PathBuf,
    /// What it is, in words (`a character device`, `a symbolic link to a folder`).
    pub what: String,
}

impl fmt::Display for NotRegularFile {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let path = self.path.display().to_string();
        write!(
            f,
            "{} is {}, not a regular file: tracksuit writes only regular files (give a file path)",
            Escaped(&path),
            self.what
        )
    }
}

impl std::error::Error for NotRegularFile {}

/// What `path` is, or an [`io::ErrorKind::InvalidInput`] error carrying [`NotRegularFile`] when
/// it is anything but a new path, a regular file, or a link to a regular file or to nothing.
/// Checked when an [`crate::AtomicFile`] starts and again just before it is renamed into place.
pub fn check_output_target(path: &Path) -> io::Result<OutputTarget> {
    let link = match std::fs::symlink_metadata(path) {
        Ok(meta) => meta,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(OutputTarget::New),
        Err(e) => return Err(e),
    };
    if link.is_file() {
        return Ok(OutputTarget::File);
    }
    if !link.file_type().is_symlink() {
        return Err(refusal(path, kind_name(&link).to_string()));
    }
    match std::fs::metadata(path) {
        Ok(meta) if meta.is_file() => Ok(OutputTarget::Link),
        Ok(meta) => Err(refusal(
            path,
            format!("a symbolic link to {}", kind_name(&meta)),
        )),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(OutputTarget::Link),
        Err(e) => Err(e),
    }
}

fn refusal(path: &Path, what: String) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidInput,
        NotRegularFile {
            path: path.to_path_buf(),
            what,
        },
    )
}

fn kind_name(meta: &Metadata) -> &'static str {
    let kind = meta.file_type();
    if kind.is_dir() {
        return "a folder";
    }
    special_kind_name(kind)
}

#[cfg(unix)]
fn special_kind_name(kind: FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if kind.is_char_device() {
        "a character device"
    } else if kind.is_block_device() {
        "a block device"
    } else if kind.is_fifo() {
        "a named pipe (FIFO)"
    } else if kind.is_socket() {
        "a socket"
    } else {
        "a special file"
    }
}

#[cfg(not(unix))]
fn special_kind_name(_kind: FileType) -> &'static str {
    "a special file"
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refused_as(path: &Path) -> String {
        let error = check_output_target(path).expect_err("refused");
        assert_eq!(error.kind(), io::ErrorKind::InvalidInput);
        error.to_string()
    }

    #[test]
    fn new_paths_files_and_links_to_files_are_writable() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("a.txt");
        assert_eq!(check_output_target(&file).unwrap(), OutputTarget::New);
        std::fs::write(&file, "x").unwrap();
        assert_eq!(check_output_target(&file).unwrap(), OutputTarget::File);
        #[cfg(unix)]
        {
            let link = dir.path().join("link.txt");
            std::os::unix::fs::symlink(&file, &link).unwrap();
            assert_eq!(check_output_target(&link).unwrap(), OutputTarget::Link);
            let dangling = dir.path().join("dangling.txt");
            std::os::unix::fs::symlink(dir.path().join("nothing"), &dangling).unwrap();
            assert_eq!(check_output_target(&dangling).unwrap(), OutputTarget::Link);
        }
    }

    #[test]
    fn folders_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        assert!(refused_as(dir.path()).contains("is a folder, not a regular file"));
    }

    #[cfg(unix)]
    #[test]
    fn devices_pipes_and_links_to_them_are_refused() {
        assert!(refused_as(Path::new("/dev/null")).contains("/dev/null is a character device"));
        let dir = tempfile::tempdir().unwrap();
        let link = dir.path().join("null.glb");
        std::os::unix::fs::symlink("/dev/null", &link).unwrap();
        assert!(refused_as(&link).contains("a symbolic link to a character device"));
        let to_dir = dir.path().join("to_dir.glb");
        std::os::unix::fs::symlink(dir.path(), &to_dir).unwrap();
        assert!(refused_as(&to_dir).contains("a symbolic link to a folder"));
        let fifo = dir.path().join("fifo.csv");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            assert!(refused_as(&fifo).contains("a named pipe (FIFO)"));
        }
    }

    #[test]
    fn control_characters_in_the_path_are_escaped() {
        let error = NotRegularFile {
            path: PathBuf::from("a\x1b[2Jb"),
            what: "a folder".into(),
        };
        assert!(
            error.to_string().starts_with("a\\x1b[2Jb is a folder"),
            "{error}"
        );
    }
}
