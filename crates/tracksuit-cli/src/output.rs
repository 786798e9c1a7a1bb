//! Output-path rules shared by the subcommands: never replace a file without `--force`, never
//! write over anything but a regular file (`tracksuit_fs::check_output_target`: devices, pipes
//! and folders are refused, `--force` or not), and paths quoted with their control characters
//! escaped ([`shown`]).

use std::path::Path;

use anyhow::{Context, Result, bail};

use tracksuit_fs::check_output_target;
use tracksuit_fs::escape::escaped;

/// `path` for a message, its control characters escaped.
pub fn shown(path: &Path) -> String {
    escaped(&path.display().to_string())
}

/// A time or duration for a message: `12.3 s`, or in scientific notation when it is huge
/// (never hundreds of digits).
pub fn seconds(secs: f64) -> String {
    if secs.abs() < 1e7 {
        format!("{secs:.1} s")
    } else {
        format!("{secs:.3e} s")
    }
}

/// Fails, before any work is done, if `path` is not a new path or a regular file (or a link
/// to one), or if it exists and `force` is off; creates the parent folder.
pub fn prepare_output(path: &Path, force: bool) -> Result<()> {
    let target = match check_output_target(path) {
        Ok(target) => target,
        Err(e) if e.kind() == std::io::ErrorKind::InvalidInput => return Err(e.into()),
        Err(e) => return Err(e).with_context(|| format!("cannot write {}", shown(path))),
    };
    if target.exists() && !force {
        bail!("{} exists; pass --force to replace it", shown(path));
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", shown(dir)))?;
    }
    Ok(())
}
