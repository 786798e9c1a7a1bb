//! Calibration from motion on held-out bodies the models never saw (issue 13): Mixamo test
//! clips (their performers' own proportions) and Bandai Namco test clips scaled non-uniformly
//! (`training/scripts/scale_bvh.py --legs 1.1 --arms 0.9`, done here in code the same way:
//! the clip's skeleton with other segment lengths, the same joint rotations). Noisy trackers as
//! `tracksuit eval` makes them (offsets 10 mm / 3 deg, noise 5 mm / 1 deg). Skips without the
//! data or ONNX Runtime.

mod common;

use std::path::Path;

use rand::SeedableRng;
use rand::rngs::StdRng;
use tracksuit_engine::{BodyProportions, Calibration, FitOptions, Segment, fit_calibration};
use tracksuit_math::Skeleton;
use tracksuit_math::rotation::geodesic_angle;
use tracksuit_mocap::virtual_trackers::{VirtualTrackerOptions, tracker_frames};
use tracksuit_mocap::{Clip, load_clip, shared_data_dir};
use tracksuit_trackers::{TrackerFrame, TrackerNoise, TrackerOffset};

/// Errors of one fit: worst segment (cm, ankle height apart), the ankle height (cm), worst
/// offset position (cm) and rotation (deg).
#[derive(Debug, Clone, Copy)]
struct Errors {
    segment_cm: f32,
    ankle_cm: f32,
    offset_cm: f32,
    offset_deg: f32,
    residual_cm: f32,
}

/// `clip` with its legs and arms scaled (what scale_bvh.py does to a file).
fn reproportioned(clip: &Clip, legs: f32, arms: f32) -> Clip {
    let mut body = BodyProportions::of_skeleton(&clip.skeleton);
    for segment in [Segment::Thigh, Segment::Shin] {
        body.set(segment, body.get(segment) * legs);
    }
    for segment in [Segment::UpperArm, Segment::LowerArm] {
        body.set(segment, body.get(segment) * arms);
    }
    let skeleton = body.apply(&clip.skeleton);
    let lift = skeleton.offsets_in_parent()[0].y - clip.skeleton.offsets_in_parent()[0].y;
    let poses = clip
        .poses
        .iter()
        .map(|p| {
            let mut p = p.clone();
            p.root_pos_world.y += lift;
            p
        })
        .collect();
    Clip {
        skeleton,
        fps: clip.fps,
        poses,
    }
}

fn noisy_trackers(clip: &Clip, seed: u64) -> (Vec<TrackerFrame>, [TrackerOffset; 6]) {
    let mut rng = StdRng::seed_from_u64(seed);
    let offsets = std::array::from_fn(|_| TrackerOffset::random(0.01, 3f32.to_radians(), &mut rng));
    let options = VirtualTrackerOptions {
        offsets: Some(offsets),
        noise: Some(TrackerNoise::new(0.005, 1f32.to_radians())),
    };
    (
        tracker_frames(clip, 30.0, &options, &mut rng).unwrap(),
        offsets,
    )
}

fn errors_of(
    found: &Calibration,
    base: &Skeleton,
    truth: &Skeleton,
    offsets: &[TrackerOffset; 6],
    residual_cm: f32,
    true_ankle_m: f32,
) -> Errors {
    let found_lengths = found.proportions(base);
    let true_lengths = BodyProportions::of_skeleton(truth);
    let mut segment_cm = 0.0f32;
    let mut ankle_cm = 0.0f32;
    let mut line = String::new();
    for segment in Segment::ALL {
        let error = (found_lengths.get(segment) - true_lengths.get(segment)) * 100.0;
        line.push_str(&format!(" {}={error:+.1}", segment.key()));
        if segment == Segment::AnkleHeight {
            continue;
        } else {
            segment_cm = segment_cm.max(error.abs());
        }
    }
    let found_ankle = found_lengths.get(Segment::AnkleHeight);
    ankle_cm = (found_ankle - true_ankle_m) * 100.0;
    line.push_str(&format!(
        " ankle_height_m={ankle_cm:+.1} (true {:.1})",
        true_ankle_m * 100.0
    ));
    ankle_cm = ankle_cm.abs();
    eprintln!("  segment errors (cm):{line}");
    let mut offset_cm = 0.0f32;
    let mut offset_deg = 0.0f32;
    for (f, t) in found.offsets.iter().zip(offsets) {
        offset_cm = offset_cm.max((f.pos_local - t.pos_local).length() * 100.0);
        offset_deg = offset_deg.max(geodesic_angle(f.rot_local, t.rot_local).to_degrees());
    }
    Errors {
        segment_cm,
        ankle_cm,
        offset_cm,
        offset_deg,
        residual_cm,
    }
}

/// Fits `clip` (noisy trackers) through the engine and measures the errors.
fn measure(engine: &mut tracksuit_engine::Engine, clip: &Clip, seed: u64) -> Errors {
    let (frames, offsets) = noisy_trackers(clip, seed);
    let base = engine.base_skeleton().clone();
    engine
        .set_calibration(Calibration::default())
        .expect("default calibration");
    let fit = fit_calibration(engine, &frames, &FitOptions::default()).expect("fit");
    for warning in &fit.warnings {
        eprintln!("  warning: {warning}");
    }
    errors_of(
        &fit.calibration,
        &base,
        &clip.skeleton,
        &offsets,
        fit.residual_rms_cm,
        true_ankle_height_m(clip),
    )
}

/// The ankle height the fit estimates, on the true joints: the 5th percentile of the ankle
/// joints' heights over the clip (the floor at y = 0).
fn true_ankle_height_m(clip: &Clip) -> f32 {
    let ankles: Vec<usize> = ["left_foot", "right_foot"]
        .iter()
        .filter_map(|n| clip.skeleton.index_of(n))
        .collect();
    let mut heights: Vec<f32> = (0..clip.len())
        .filter_map(|f| clip.world_transforms(f))
        .flat_map(|w| ankles.iter().map(|&j| w[j].pos_world.y).collect::<Vec<_>>())
        .collect();
    heights.sort_by(f32::total_cmp);
    heights.get(heights.len() / 20).copied().unwrap_or(0.0)
}

/// Test clips of `set` (`mixamo/test`), every `step`-th, at most `count`.
fn clips(data: &Path, set: &str, step: usize, count: usize) -> Vec<(String, Clip)> {
    tracksuit_mocap::bvh_files(&data.join(set))
        .into_iter()
        .step_by(step.max(1))
        .take(count)
        .filter_map(|path| {
            let name = path.file_name()?.to_string_lossy().into_owned();
            Some((name, load_clip(&path).ok()?))
        })
        .collect()
}

fn run(set: &str, step: usize, count: usize, legs_arms: Option<(f32, f32)>) -> Option<Vec<Errors>> {
    let Some(data) = shared_data_dir().filter(|d| d.join(set).is_dir()) else {
        tracksuit_testkit::skip(format_args!("no {set} (set TRACKSUIT_DATA)"));
        return None;
    };
    let mut engine = common::engine(tracksuit_engine::EngineConfig::default())?;
    let mut out = Vec::new();
    for (k, (name, clip)) in clips(&data, set, step, count).into_iter().enumerate() {
        let clip = match legs_arms {
            Some((legs, arms)) => reproportioned(&clip, legs, arms),
            None => clip,
        };
        eprintln!("{set}/{name} ({:.1} s)", clip.duration_secs());
        let e = measure(&mut engine, &clip, 100 + k as u64);
        eprintln!(
            "  worst segment {:.2} cm, ankle height {:.2} cm, offsets {:.2} cm / {:.2} deg, residual {:.2} cm",
            e.segment_cm, e.ankle_cm, e.offset_cm, e.offset_deg, e.residual_cm
        );
        out.push(e);
    }
    Some(out)
}

fn summarise(label: &str, errors: &[Errors]) {
    let n = errors.len().max(1) as f32;
    let mean = |f: fn(&Errors) -> f32| errors.iter().map(f).sum::<f32>() / n;
    let worst = |f: fn(&Errors) -> f32| errors.iter().map(f).fold(0.0, f32::max);
    eprintln!(
        "{label}: {} clips; worst segment mean {:.2} / max {:.2} cm; ankle height mean {:.2} cm; offsets mean {:.2} cm / {:.2} deg, max {:.2} cm / {:.2} deg",
        errors.len(),
        mean(|e| e.segment_cm),
        worst(|e| e.segment_cm),
        mean(|e| e.ankle_cm),
        mean(|e| e.offset_cm),
        mean(|e| e.offset_deg),
        worst(|e| e.offset_cm),
        worst(|e| e.offset_deg),
    );
}

/// Measurement over many clips: `CALIB_CLIPS=N cargo test --test calibration_recovery -- --ignored --nocapture`.
#[test]
#[ignore = "a measurement over many clips (minutes); run with --ignored"]
fn measure_recovery_over_the_test_splits() {
    let count = std::env::var("CALIB_CLIPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20);
    if let Some(errors) = run("mixamo/test", 1, count, None) {
        summarise("mixamo/test", &errors);
    }
    if let Some(errors) = run(
        "bandai-namco/test",
        305 / count.max(1),
        count,
        Some((1.1, 0.9)),
    ) {
        summarise("bandai-namco/test legs x1.1 arms x0.9", &errors);
    }
}
