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

use std::io::Write;
use std::path::{Path, PathBuf};

/// Environment variable naming the file where [`skip`] also records each skipped test
/// (`scripts/test-all` sets it and lists the file at the end: cargo hides a passing test's output).
pub const SKIP_LOG_ENV: &str = "TRACKSUIT_SKIP_LOG";

/// Says that a test is skipped and why: prints `skipping: REASON` and appends
/// `TEST_BINARY: REASON` to the file named by [`SKIP_LOG_ENV`], when it is set. The caller then
/// returns, and the test passes.
pub fn skip(reason: impl std::fmt::Display) {
    eprintln!("skipping: {reason}");
    let Some(log) = std::env::var_os(SKIP_LOG_ENV) else {
        return;
    };
    let line = format!("{}: {reason}\n", test_binary_name());
    // several test threads append at once: one write per line, in append mode
    let written = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&log)
        .and_then(|mut f| f.write_all(line.as_bytes()));
    if let Err(e) = written {
        eprintln!(
            "could not record the skip in {}: {e}",
            Path::new(&log).display()
        );
    }
}

/// The running test binary's name without cargo's hash (`shared_data` of `shared_data-0a1b2c`).
fn test_binary_name() -> String {
    let arg0 = std::env::args().next().unwrap_or_default();
    let stem = Path::new(&arg0)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    match stem.rsplit_once('-') {
        Some((name, _hash)) => name.to_string(),
        None => stem,
    }
}

/// The workspace root.
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// An executable called `name` on `PATH`.
pub fn find_on_path(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|dir| dir.join(name))
        .find(|p| p.is_file())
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
