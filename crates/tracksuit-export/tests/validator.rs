//! The glTF files tracksuit writes pass the Khronos glTF-Validator with no errors and no
//! warnings (issue 5), for a synthetic animation and for the committed mannequin asset.
//!
//! Runs `tests/gltf/validate.mjs` with node when node is installed and `tests/gltf/node_modules`
//! holds the validator (`npm ci --prefix tests/gltf`, which `scripts/test-all` runs); skipped
//! with a message otherwise.

mod common;

use std::path::PathBuf;
use std::process::Command;

use tracksuit_export::{gltf_json_embedded, mannequin, write_animation, OutputFormat};

/// Node and the validator script, or why the test is skipped.
fn validator() -> Result<(PathBuf, PathBuf), String> {
    let node = common::find_on_path("node").ok_or("node not found (apt-get install nodejs npm)")?;
    let dir = common::repo_root().join("tests/gltf");
    if !dir.join("node_modules/gltf-validator").is_dir() {
        return Err(format!("{}/node_modules has no gltf-validator (run: npm ci --prefix tests/gltf)", dir.display()));
    }
    Ok((node, dir.join("validate.mjs")))
}

#[test]
fn written_gltf_passes_the_khronos_validator() {
    let (node, script) = match validator() {
        Ok(found) => found,
        Err(why) => {
            eprintln!("skipping the glTF validator: {why}");
            return;
        }
    };
    let work = tempfile::tempdir().unwrap();
    let animation = common::synthetic_animation();
    let glb = work.path().join("synthetic.glb");
    let gltf = work.path().join("synthetic.gltf");
    write_animation(&glb, &animation, OutputFormat::Glb).unwrap();
    write_animation(&gltf, &animation, OutputFormat::Gltf).unwrap();
    let asset = common::repo_root().join("assets/mannequin/mannequin.glb");
    let mut files = vec![glb, gltf];
    if asset.is_file() {
        files.push(asset);
    }
    let output = Command::new(&node).arg(&script).args(&files).output().unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    for line in stdout.lines().filter(|l| l.contains("\"file\"") || l.contains("\"num")) {
        eprintln!("{line}");
    }
    assert!(output.status.success(), "glTF-Validator found errors or warnings:\n{stdout}\n{}", String::from_utf8_lossy(&output.stderr));
    assert_eq!(stdout.matches("\"numErrors\": 0").count(), files.len(), "one clean report per file");
}

/// The check can fail: a file with a dangling node index is reported and the script exits 1.
#[test]
fn validator_script_fails_on_a_broken_file() {
    let (node, script) = match validator() {
        Ok(found) => found,
        Err(why) => {
            eprintln!("skipping the glTF validator: {why}");
            return;
        }
    };
    let animation = common::synthetic_animation();
    let text = gltf_json_embedded(&animation, &mannequin(animation.skeleton())).unwrap();
    assert!(text.contains("\"skeleton\":0"));
    let broken = text.replacen("\"skeleton\":0", "\"skeleton\":999", 1);
    let work = tempfile::tempdir().unwrap();
    let path = work.path().join("broken.gltf");
    std::fs::write(&path, broken).unwrap();
    let output = Command::new(node).arg(script).arg(&path).output().unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert_eq!(output.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains("UNRESOLVED_REFERENCE"), "{stdout}");
}
