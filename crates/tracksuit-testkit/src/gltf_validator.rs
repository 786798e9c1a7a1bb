//! The Khronos glTF-Validator: `tests/gltf/validate.mjs` run by node, with the validator
//! installed by `npm ci --prefix tests/gltf` (`scripts/test-all` and `.ci/run` do).

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::{find_on_path, repo_root};

/// Node and the validator script, or why the validator cannot run here.
pub fn validator() -> Result<(PathBuf, PathBuf), String> {
    let node = find_on_path("node").ok_or("node not found (apt-get install nodejs npm)")?;
    let dir = repo_root().join("tests/gltf");
    if !dir.join("node_modules/gltf-validator").is_dir() {
        return Err(format!(
            "{}/node_modules has no gltf-validator (run: npm ci --prefix tests/gltf)",
            dir.display()
        ));
    }
    Ok((node, dir.join("validate.mjs")))
}

/// What one validator run printed and its exit code (0: no errors and no warnings in any file,
/// 1: some, 2: bad arguments).
#[derive(Debug)]
pub struct Verdict {
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
}

impl Verdict {
    pub fn passed(&self) -> bool {
        self.code == Some(0)
    }
}

/// Validates `files` in one run. `Err` when the validator is not installed or does not start.
pub fn validate(files: &[&Path]) -> Result<Verdict, String> {
    let (node, script) = validator()?;
    let output = Command::new(&node)
        .arg(&script)
        .args(files)
        .output()
        .map_err(|e| format!("cannot run {}: {e}", node.display()))?;
    Ok(Verdict {
        code: output.status.code(),
        stdout: String::from_utf8_lossy(&output.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
    })
}

/// Asserts that `file` passes the validator; returns false (with a message) when the validator
/// is not installed, so the caller can say what it skipped.
pub fn assert_valid(file: &Path) -> bool {
    match validate(&[file]) {
        Err(why) => {
            eprintln!("skipping the glTF validator: {why}");
            false
        }
        Ok(v) => {
            assert!(
                v.passed(),
                "glTF-Validator on {}:\n{}{}",
                file.display(),
                v.stdout,
                v.stderr
            );
            true
        }
    }
}
