//! Where the default model files are: `models/...` relative to the current folder, else in the
//! workspace this binary was built from, so `tracksuit convert` and the viewer work from any
//! folder.

use std::path::{Path, PathBuf};

/// `path` when it exists or is absolute; else the same relative path in the build workspace
/// when it exists there; else `path` unchanged (loading it then names it in the error).
pub fn resolve_model_path(path: &Path) -> PathBuf {
    if path.exists() || path.is_absolute() {
        return path.to_path_buf();
    }
    let built_in = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path);
    if built_in.exists() {
        built_in
    } else {
        path.to_path_buf()
    }
}
