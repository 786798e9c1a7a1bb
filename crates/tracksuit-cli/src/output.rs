//! Output-path rules shared by the subcommands: never replace a file without `--force`.

use std::path::Path;

use anyhow::{bail, Context, Result};

/// Fails if `path` exists and `force` is off; creates the parent folder.
pub fn prepare_output(path: &Path, force: bool) -> Result<()> {
    if path.exists() && !force {
        bail!("{} exists; pass --force to replace it", path.display());
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    Ok(())
}
