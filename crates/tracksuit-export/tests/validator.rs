//! The glTF files tracksuit writes pass the Khronos glTF-Validator with no errors and no
//! warnings (issue 5), for a synthetic animation and for the committed mannequin asset.
//!
//! Runs `tests/gltf/validate.mjs` with node when node is installed and `tests/gltf/node_modules`
//! holds the validator (`npm ci --prefix tests/gltf`, which `scripts/test-all` runs); skipped
//! with a message otherwise.

mod common;

use std::path::Path;

use tracksuit_export::{OutputFormat, gltf_json_embedded, mannequin, write_animation};
use tracksuit_testkit::gltf_validator;

#[test]
fn written_gltf_passes_the_khronos_validator() {
    let work = tempfile::tempdir().unwrap();
    let animation = common::synthetic_animation();
    let glb = work.path().join("synthetic.glb");
    let gltf = work.path().join("synthetic.gltf");
    write_animation(&glb, &animation, OutputFormat::Glb).unwrap();
    write_animation(&gltf, &animation, OutputFormat::Gltf).unwrap();
    let asset = tracksuit_testkit::repo_root().join("assets/mannequin/mannequin.glb");
    let mut files: Vec<&Path> = vec![&glb, &gltf];
    if asset.is_file() {
        files.push(&asset);
    }
    let verdict = match gltf_validator::validate(&files) {
        Ok(v) => v,
        Err(why) => return tracksuit_testkit::skip(format_args!("the glTF validator: {why}")),
    };
    for line in verdict
        .stdout
        .lines()
        .filter(|l| l.contains("\"file\"") || l.contains("\"num"))
    {
        eprintln!("{line}");
    }
    assert!(
        verdict.passed(),
        "glTF-Validator found errors or warnings:\n{}\n{}",
        verdict.stdout,
        verdict.stderr
    );
    assert_eq!(
        verdict.stdout.matches("\"numErrors\": 0").count(),
        files.len(),
        "one clean report per file"
    );
}

/// The check can fail: a file with a dangling node index is reported and the script exits 1.
#[test]
fn validator_script_fails_on_a_broken_file() {
    let animation = common::synthetic_animation();
    let text = gltf_json_embedded(&animation, &mannequin(animation.skeleton())).unwrap();
    assert!(text.contains("\"skeleton\":0"));
    let broken = text.replacen("\"skeleton\":0", "\"skeleton\":999", 1);
    let work = tempfile::tempdir().unwrap();
    let path = work.path().join("broken.gltf");
    std::fs::write(&path, broken).unwrap();
    let verdict = match gltf_validator::validate(&[&path]) {
        Ok(v) => v,
        Err(why) => return tracksuit_testkit::skip(format_args!("the glTF validator: {why}")),
    };
    assert_eq!(verdict.code, Some(1), "{}", verdict.stdout);
    assert!(
        verdict.stdout.contains("UNRESOLVED_REFERENCE"),
        "{}",
        verdict.stdout
    );
}
