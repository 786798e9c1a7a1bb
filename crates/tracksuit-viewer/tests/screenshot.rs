//! The real viewer under a virtual display (`xvfb-run`, Mesa's lavapipe): it draws frames of the
//! embedded sample and saves one, twice, once with the character hidden. Where the viewer says
//! the tracked joints landed, the first picture shows the mannequin and the second does not;
//! where it says the tracker devices landed, the second shows them. Skips with a message when no
//! virtual display can be started.

use std::path::Path;
use std::process::Command;

use serde_json::Value;
use tracksuit_testkit::{find_on_path, skip, tail};

/// Runs the viewer to a screenshot at `png`; `None` (skipped) when no display could start.
fn shoot(png: &Path, hide_body: bool) -> Option<(image::RgbaImage, Value)> {
    let runtime_dir = tempfile::tempdir().unwrap();
    let mut command = Command::new("xvfb-run");
    command
        .args(["-a", "-s", "-screen 0 1280x720x24"])
        .arg(env!("CARGO_BIN_EXE_tracksuit-viewer"))
        .arg("--screenshot")
        .arg(png)
        .args(["--frames", "20", "--no-ghost"])
        .env("XDG_RUNTIME_DIR", runtime_dir.path())
        .current_dir(tracksuit_testkit::repo_root());
    if hide_body {
        command.arg("--hide-body");
    }
    let out = command.output().expect("xvfb-run runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() && (stderr.contains("xvfb-run") || stderr.contains("could not open")) {
        skip(format!(
            "viewer screenshot: no virtual display ({})",
            tail(&stderr, 3)
        ));
        return None;
    }
    assert!(
        out.status.success(),
        "the viewer failed:\n{}",
        tail(&stderr, 30)
    );
    let picture = image::open(png).expect("the screenshot").to_rgba8();
    let sidecar: Value =
        serde_json::from_str(&std::fs::read_to_string(png.with_extension("json")).unwrap())
            .unwrap();
    Some((picture, sidecar))
}

/// The share of pixels within `r` of (`x`, `y`) that pass `test`.
fn share(picture: &image::RgbaImage, at: &Value, r: i64, test: impl Fn([u8; 4]) -> bool) -> f64 {
    let (x, y) = (
        at[0].as_f64().unwrap() as i64,
        at[1].as_f64().unwrap() as i64,
    );
    let (mut hits, mut all) = (0, 0);
    for py in y - r..=y + r {
        for px in x - r..=x + r {
            if px < 0 || py < 0 || px >= picture.width() as i64 || py >= picture.height() as i64 {
                continue;
            }
            all += 1;
            hits += usize::from(test(picture.get_pixel(px as u32, py as u32).0));
        }
    }
    hits as f64 / all.max(1) as f64
}

/// The mannequin's shaded brown: red over green over blue, never the devices' amber (blue
/// near 0, or red near full) or red (green no higher than blue).
fn body_like([r, g, b, _]: [u8; 4]) -> bool {
    let [r, g, b] = [r, g, b].map(i32::from);
    r > g + 20 && g > b + 8 && b >= 20 && r <= 235
}

/// A tracker device: a saturated colour (green live, amber held, red lost), where the floor,
/// the sky and the background are grey.
fn device_like([r, g, b, _]: [u8; 4]) -> bool {
    let [r, g, b] = [r, g, b].map(i32::from);
    r.max(g).max(b) - r.min(g).min(b) > 60
}

#[test]
fn the_character_and_its_trackers_are_drawn_where_the_pose_says() {
    if find_on_path("xvfb-run").is_none() {
        skip(
            "viewer screenshot: xvfb-run is not installed (apt-get install xvfb mesa-vulkan-drivers)",
        );
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let Some((with_body, shown)) = shoot(&dir.path().join("viewer.png"), false) else {
        return;
    };
    let Some((without, hidden)) = shoot(&dir.path().join("hidden.png"), true) else {
        return;
    };
    assert_eq!((with_body.width(), with_body.height()), (1280, 720));
    for role in [
        "head",
        "left_wrist",
        "right_wrist",
        "left_ankle",
        "right_ankle",
    ] {
        // The head's joint sits at the top of the neck, under its tracker: test its middle.
        let joint = if role == "head" { "head_centre" } else { role };
        let at = &shown["joints"][joint];
        assert!(at.is_array(), "{joint} not projected: {shown}");
        // The device (about 20 pixels across) may sit in front of its joint, so the mannequin
        // shows around it.
        let drawn = share(&with_body, at, 14, body_like);
        assert!(
            drawn > 0.1,
            "{joint} at {at}: {drawn:.2} of the pixels show the mannequin"
        );
        let left = share(&without, at, 14, body_like);
        assert!(
            left < 0.02,
            "{joint} at {at} with the character hidden: {left:.2} look like it"
        );
        let device = share(&without, &hidden["trackers"][role], 4, device_like);
        assert!(
            device > 0.1,
            "{role}'s tracker at {}: {device:.2} of the pixels show it",
            hidden["trackers"][role]
        );
    }
    let body_pixels = |p: &image::RgbaImage| p.pixels().filter(|px| body_like(px.0)).count();
    let (a, b) = (body_pixels(&with_body), body_pixels(&without));
    assert!(
        a > 20_000 && b < a / 50,
        "mannequin pixels: {a} shown, {b} hidden"
    );
}
