//! Feet against the floor (y = 0) in motion files: per file and over all of them, the fraction
//! of frames with a foot point (heel, ball, toe tip) more than 5 mm under the floor, the worst
//! depth and the mean sole height of planted feet (`tracksuit_metrics::floor_contact`).
//!
//! `cargo run -p tracksuit-cli --example floor_report -- OUT.bvh [MORE.bvh ...]`
//!
//! The files are posed on skeletons with the character's foot joint names (what
//! `tracksuit convert` and `tracksuit retarget` write).

use tracksuit_math::{Foot, forward_kinematics};
use tracksuit_metrics::{FLOOR_TOLERANCE_M, FloorContact, floor_contact};
use tracksuit_mocap::load_clip;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let paths: Vec<String> = std::env::args().skip(1).collect();
    if paths.is_empty() {
        return Err("usage: floor_report MOTION.bvh [MORE.bvh ...]".into());
    }
    println!(
        "| file | frames | below {:.0} mm | worst depth (mm) | planted sole (mm) |",
        FLOOR_TOLERANCE_M * 1000.0
    );
    println!("| --- | --- | --- | --- | --- |");
    let mut total = FloorContact::default();
    for path in &paths {
        let clip = load_clip(std::path::Path::new(path))?;
        let feet = Foot::both(&clip.skeleton)?;
        let frames: Vec<_> = clip
            .poses
            .iter()
            .map(|p| forward_kinematics(&clip.skeleton, p))
            .collect();
        let contact = floor_contact(&frames, &feet, clip.fps);
        row(path, &contact);
        total.add(&contact);
    }
    if paths.len() > 1 {
        row(&format!("all {} files", paths.len()), &total);
    }
    Ok(())
}

fn row(name: &str, c: &FloorContact) {
    println!(
        "| {name} | {} | {:.1} % | {:.1} | {:.1} |",
        c.frames,
        100.0 * c.fraction_below(),
        c.worst_depth_m * 1000.0,
        c.mean_planted_sole_m * 1000.0
    );
}
