//! Test support shared by the integration tests of several crates (a dev-dependency only; no
//! library crate uses it): finding and running the outside tools the tests check our files
//! with, Blender headless ([`blender`]) and the Khronos glTF validator ([`gltf_validator`]),
//! and a synthetic walking animation of the character ([`synthetic`]).
//!
//! Tools that are not installed make the tests skip with a message, never fail; the functions
//! here say why in their `Err`.

pub mod blender;
pub mod gltf_validator;
pub mod synthetic;

use std::path::{Path, PathBuf};

/// The workspace root.
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// An executable called `name` on `PATH`.
pub fn find_on_path(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path).map(|dir| dir.join(name)).find(|p| p.is_file())
}

/// The last `n` lines of `text`.
pub fn tail(text: &str, n: usize) -> String {
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(n)..].join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tail_keeps_the_last_lines() {
        assert_eq!(tail("a\nb\nc", 2), "b\nc");
        assert_eq!(tail("a", 5), "a");
        assert_eq!(tail("", 3), "");
    }

    #[test]
    fn the_root_holds_the_workspace_manifest() {
        assert!(repo_root().join("Cargo.toml").is_file());
        assert!(repo_root().join("tests/blender").is_dir());
    }
}
