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
    /// Mean absolute segment error (ankle height apart), cm.
    mean_segment_cm: f32,
    /// The same for the starting guess: the character scaled to the head tracker's height.
    guess_mean_segment_cm: f32,
    /// The worst offset error of the guess (zero offsets), cm.
    guess_offset_cm: f32,
}

/// `clip` with its legs and arms scaled (what scale_bvh.py does to a file).
fn reproportioned(clip: &Clip, legs: f32, arms: f32) -> Clip {
    common::bodies::with_segments_scaled(
        clip,
        &[
            (Segment::Thigh, legs),
            (Segment::Shin, legs),
            (Segment::UpperArm, arms),
            (Segment::LowerArm, arms),
        ],
    )
}

fn errors_of(
    found: &Calibration,
    base: &Skeleton,
    truth: &Skeleton,
    offsets: &[TrackerOffset; 6],
    residual_cm: f32,
) -> Errors {
    let found_lengths = found.proportions(base);
    let true_lengths = BodyProportions::of_skeleton(truth);
    // The skeleton's own ankle height (ankle to toes joint drop), the length the calibrated
    // skeleton uses; not the ankle joint's height above the floor (the sole), which motion
    // capture puts 2-6 cm higher (its toes joint is above the sole).
    let true_ankle_m = true_lengths.get(Segment::AnkleHeight);
    let mut segment_cm = 0.0f32;
    let mut mean_segment_cm = 0.0f32;
    let mut line = String::new();
    for segment in Segment::ALL {
        let error = (found_lengths.get(segment) - true_lengths.get(segment)) * 100.0;
        if segment != Segment::AnkleHeight {
            line.push_str(&format!(" {}={error:+.1}", segment.key()));
            segment_cm = segment_cm.max(error.abs());
            mean_segment_cm += error.abs() / (Segment::COUNT - 1) as f32;
        }
    }
    let found_ankle = found_lengths.get(Segment::AnkleHeight);
    let ankle_cm = (found_ankle - true_ankle_m) * 100.0;
    line.push_str(&format!(
        " ankle_height_m={ankle_cm:+.1} (true {:.1})",
        true_ankle_m * 100.0
    ));
    let ankle_cm = ankle_cm.abs();
    eprintln!("  segment errors (cm):{line}");
    let mut offset_cm = 0.0f32;
    let mut offset_deg = 0.0f32;
    for (f, t) in found.offsets.iter().zip(offsets) {
        offset_cm = offset_cm.max((f.pos_local - t.pos_local).length() * 100.0);
        offset_deg = offset_deg.max(geodesic_angle(f.rot_local, t.rot_local).to_degrees());
    }
    Errors {
        segment_cm,
        mean_segment_cm,
        guess_mean_segment_cm: 0.0,
        guess_offset_cm: 0.0,
        ankle_cm,
        offset_cm,
        offset_deg,
        residual_cm,
    }
}

/// Fits `clip` (noisy trackers) through the engine and measures the errors.
fn measure(engine: &mut tracksuit_engine::Engine, clip: &Clip, seed: u64, tpose: bool) -> Errors {
    let (frames, offsets) = common::bodies::noisy_trackers(clip, seed);
    let base = engine.base_skeleton().clone();
    engine
        .set_calibration(Calibration::default())
        .expect("default calibration");
    // CALIB_ITERATIONS: the measurement's knob for the number of pose-and-solve rounds.
    let iterations = std::env::var("CALIB_ITERATIONS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(FitOptions::default().iterations);
    // `tpose`: a T-pose second before the motion, same offsets and noise, as the prior.
    let prior = tpose.then(|| tpose_calibration(clip, &offsets, seed, &base));
    let options = FitOptions {
        iterations,
        prior,
        ..FitOptions::default()
    };
    let fit = fit_calibration(engine, &frames, &options).expect("fit");
    let guess = scaled_character_guess(&base, &frames);
    for warning in &fit.warnings {
        eprintln!("  warning: {warning}");
    }
    let found = errors_of(
        &fit.calibration,
        &base,
        &clip.skeleton,
        &offsets,
        fit.residual_rms_cm,
    );
    let guessed = errors_of(&guess, &base, &clip.skeleton, &offsets, 0.0);
    eprintln!(
        "  scaled character with zero offsets: offsets {:.2} cm / {:.2} deg",
        guessed.offset_cm, guessed.offset_deg
    );
    Errors {
        guess_mean_segment_cm: guessed.mean_segment_cm,
        guess_offset_cm: guessed.offset_cm,
        ..found
    }
}

/// The T-pose calibration of one second of `clip`'s skeleton standing in the T-pose, seen by
/// trackers with `offsets` and the noisy condition's noise (no headset offset known).
fn tpose_calibration(
    clip: &Clip,
    offsets: &[TrackerOffset; 6],
    seed: u64,
    base: &Skeleton,
) -> Calibration {
    let root = clip.skeleton.offsets_in_parent()[0];
    let tpose = Clip {
        skeleton: clip.skeleton.clone(),
        fps: 30.0,
        poses: vec![tracksuit_math::Pose::rest(clip.skeleton.len(), root); 30],
    };
    let mut rng = StdRng::seed_from_u64(seed + 1000);
    let options = VirtualTrackerOptions {
        offsets: Some(*offsets),
        noise: Some(TrackerNoise::new(0.005, 1f32.to_radians())),
    };
    let frames = tracker_frames(&tpose, 30.0, &options, &mut rng).unwrap();
    Calibration::from_tpose(
        &frames,
        base,
        &tracksuit_engine::CalibrationOptions::default(),
    )
    .expect("T-pose calibration")
}

/// The fit's starting guess: the base's proportions scaled by the head tracker's 90th
/// percentile height over the base's head joint.
fn scaled_character_guess(base: &Skeleton, frames: &[TrackerFrame]) -> Calibration {
    let mut heights: Vec<f32> = frames
        .iter()
        .filter_map(|f| f.poses[0])
        .map(|p| p.pos_world.y)
        .collect();
    heights.sort_by(f32::total_cmp);
    let head_y = heights.get(heights.len() * 9 / 10).copied().unwrap_or(1.56);
    let head_rest_y = base.rest_positions_world()[base.index_of("head").unwrap_or(0)].y;
    Calibration {
        body: tracksuit_engine::BodyShape::Measured(
            BodyProportions::of_skeleton(base).scaled(head_y / head_rest_y),
        ),
        ..Calibration::default()
    }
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

fn run(
    set: &str,
    step: usize,
    count: usize,
    legs_arms: Option<(f32, f32)>,
    tpose: bool,
) -> Option<Vec<Errors>> {
    // A set given as an absolute folder (e.g. scale_bvh.py's output) is read from there.
    let data = if Path::new(set).is_absolute() {
        Some(std::path::PathBuf::from("/"))
    } else {
        shared_data_dir()
    };
    let Some(data) = data.filter(|d| d.join(set).is_dir()) else {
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
        let e = measure(&mut engine, &clip, 100 + k as u64, tpose);
        eprintln!(
            "  worst segment {:.2} cm (mean {:.2}, scaled character {:.2}), ankle height {:.2} cm, offsets {:.2} cm / {:.2} deg, residual {:.2} cm",
            e.segment_cm,
            e.mean_segment_cm,
            e.guess_mean_segment_cm,
            e.ankle_cm,
            e.offset_cm,
            e.offset_deg,
            e.residual_cm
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
        "{label}: {} clips; mean segment {:.2} cm (scaled character {:.2}); worst segment mean {:.2} / max {:.2} cm; ankle height mean {:.2} cm; offsets mean {:.2} cm (zero offsets {:.2}) / {:.2} deg, max {:.2} cm / {:.2} deg",
        errors.len(),
        mean(|e| e.mean_segment_cm),
        mean(|e| e.guess_mean_segment_cm),
        mean(|e| e.segment_cm),
        worst(|e| e.segment_cm),
        mean(|e| e.ankle_cm),
        mean(|e| e.offset_cm),
        mean(|e| e.guess_offset_cm),
        mean(|e| e.offset_deg),
        worst(|e| e.offset_cm),
        worst(|e| e.offset_deg),
    );
}

/// Measurement over many clips: `CALIB_CLIPS=N [CALIB_SCALED_DIR=DIR] cargo test --test
/// calibration_recovery -- --ignored --nocapture` (DIR: `scale_bvh.py --legs 1.1 --arms 0.9`
/// of bandai-namco/test; without it the same scaling is done in code).
#[test]
#[ignore = "a measurement over many clips (minutes); run with --ignored"]
fn measure_recovery_over_the_test_splits() {
    let tpose = std::env::var_os("CALIB_TPOSE").is_some();
    let count = std::env::var("CALIB_CLIPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20);
    if let Some(errors) = run("mixamo/test", 1, count, None, tpose) {
        summarise("mixamo/test", &errors);
    }
    let step = 305 / count.max(1);
    match std::env::var("CALIB_SCALED_DIR") {
        Ok(dir) => {
            if let Some(errors) = run(&dir, step, count, None, tpose) {
                summarise(&format!("{dir} (scale_bvh.py)"), &errors);
            }
        }
        Err(_) => {
            if let Some(errors) = run("bandai-namco/test", step, count, Some((1.1, 0.9)), tpose) {
                summarise("bandai-namco/test legs x1.1 arms x0.9 (in code)", &errors);
            }
        }
    }
}

/// Two held-out clips, without and with a T-pose second first: the fit beats the starting guess (the character scaled to the head
/// tracker) on every clip and finds the ankle height within 3 cm of the clip's own (the prior's:
/// measured 0.5 and 1.1 cm, release build). The targets
/// (segments within 1.5 cm, offsets within 1 cm / 3 deg) are NOT met with the network's poses
/// (docs/engine.md, Calibration): this test holds what is.
#[test]
fn held_out_bodies_come_out_closer_than_the_scaled_character() {
    let runs = [
        run("mixamo/test", 9, 1, None, false),
        run("bandai-namco/test", 150, 1, Some((1.1, 0.9)), false),
    ];
    for errors in runs.into_iter().flatten().flatten() {
        assert!(
            errors.mean_segment_cm < errors.guess_mean_segment_cm,
            "{errors:?}"
        );
        assert!(errors.ankle_cm < 3.0, "{errors:?}");
        assert!(errors.residual_cm < 6.0, "{errors:?}");
    }
    // With a T-pose second first, the rotation offsets meet the 3 degrees.
    let runs = [
        run("mixamo/test", 9, 1, None, true),
        run("bandai-namco/test", 150, 1, Some((1.1, 0.9)), true),
    ];
    for errors in runs.into_iter().flatten().flatten() {
        assert!(errors.offset_deg < 3.0, "{errors:?}");
        assert!(
            errors.mean_segment_cm < errors.guess_mean_segment_cm,
            "{errors:?}"
        );
    }
}
