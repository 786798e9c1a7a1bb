//! Where the shared motion data is unpacked: `$TRACKSUIT_DATA`, else `~/.cache/tracksuit-data`.

use std::path::{Path, PathBuf};

/// The shared data folder if it exists (see `../shared/data/README.md`).
pub fn shared_data_dir() -> Option<PathBuf> {
    let dir = match std::env::var_os("TRACKSUIT_DATA") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(std::env::var_os("HOME")?).join(".cache/tracksuit-data"),
    };
    dir.is_dir().then_some(dir)
}

/// The `.bvh` files directly in `dir`, sorted by name (empty if unreadable).
pub fn bvh_files(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("bvh")))
        .collect();
    files.sort();
    files
}
