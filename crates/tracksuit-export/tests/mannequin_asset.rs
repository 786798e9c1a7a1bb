//! The committed `assets/mannequin/mannequin.glb` is exactly what the code makes (so it never
//! goes stale): regenerate it with `cargo run -p tracksuit-export --example make_mannequin`.

use tracksuit_export::{glb_bytes, mannequin, read_glb_animation, rest_pose_animation};
use tracksuit_math::character;

#[test]
fn committed_mannequin_matches_the_code() {
    let path = tracksuit_testkit::repo_root().join("assets/mannequin/mannequin.glb");
    let committed = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let skeleton = character::skeleton();
    let animation = rest_pose_animation(&skeleton);
    let made = glb_bytes(&animation, &mannequin(&skeleton)).unwrap();
    assert!(
        committed == made,
        "{} is stale ({} bytes, the code makes {}): run `cargo run -p tracksuit-export --example make_mannequin`",
        path.display(),
        committed.len(),
        made.len()
    );
    let back = read_glb_animation(&committed).unwrap();
    assert_eq!(
        back.skeleton(),
        &skeleton,
        "the asset carries the character skeleton"
    );
    assert!(
        committed.len() < 400_000,
        "the asset stays small: {} bytes",
        committed.len()
    );
}
