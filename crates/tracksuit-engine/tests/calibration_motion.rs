//! The calibration from motion recovers a body the models never saw: segment lengths and
//! tracker offsets from a walk, posed by the ground truth (the solver itself; no models) and
//! by the shipped network (`calibration_recovery.rs` has the held-out data).

mod common;

use glam::Quat;
use rand::SeedableRng;
use rand::rngs::StdRng;
use tracksuit_engine::{
    BodyPoser, BodyProportions, Calibration, CalibrationError, FitOptions, RunningCalibration,
    Segment, fit_calibration_with,
};
use tracksuit_math::TrunkShape;
use tracksuit_math::rotation::geodesic_angle;
use tracksuit_math::{Skeleton, forward_kinematics};
use tracksuit_mocap::virtual_trackers::{VirtualTrackerOptions, tracker_frames};
use tracksuit_mocap::{Clip, load_clip};
use tracksuit_trackers::{TrackerFrame, TrackerNoise, TrackerOffset};

/// The embedded sample walk on a body with longer legs, a shorter trunk and shorter arms.
fn reproportioned_sample() -> Clip {
    let clip = load_clip(&common::root().join("assets/samples/procedural_walk.bvh")).unwrap();
    common::bodies::with_segments_scaled(
        &clip,
        &[
            (Segment::Thigh, 1.12),
            (Segment::Shin, 1.06),
            (Segment::PelvisToNeck, 0.93),
            (Segment::UpperArm, 0.9),
            (Segment::LowerArm, 0.86),
            (Segment::Shoulder, 1.1),
            (Segment::PelvisToHip, 1.15),
        ],
    )
}

/// Poses each frame with the clip's own rotations (as the network would at best).
struct GroundTruth<'a> {
    clip: &'a Clip,
}

impl BodyPoser for GroundTruth<'_> {
    fn pose(
        &mut self,
        _calibration: &Calibration,
        frames: &[TrackerFrame],
    ) -> Result<Vec<Option<Vec<Quat>>>, CalibrationError> {
        Ok(frames
            .iter()
            .map(|f| {
                let pose = self.clip.sample(f.time_secs as f32)?;
                let world = forward_kinematics(&self.clip.skeleton, &pose);
                Some(world.iter().map(|t| t.rot_world).collect())
            })
            .collect())
    }
}

/// Worst segment error (cm) but the ankle height, and worst offset errors (cm, deg).
fn errors(
    found: &Calibration,
    base: &Skeleton,
    truth: &Skeleton,
    offsets: &[TrackerOffset; 6],
) -> (f32, f32, f32) {
    let found_lengths = found.proportions(base);
    let true_lengths = BodyProportions::of_skeleton(truth);
    let mut worst_length = 0.0f32;
    for segment in Segment::ALL {
        let error = (found_lengths.get(segment) - true_lengths.get(segment)).abs() * 100.0;
        eprintln!(
            "{:<15} found {:6.2} cm, true {:6.2} cm",
            segment.label(),
            found_lengths.get(segment) * 100.0,
            true_lengths.get(segment) * 100.0
        );
        if segment != Segment::AnkleHeight {
            worst_length = worst_length.max(error);
        }
    }
    let mut worst_pos = 0.0f32;
    let mut worst_rot = 0.0f32;
    for (f, t) in found.offsets.iter().zip(offsets) {
        worst_pos = worst_pos.max((f.pos_local - t.pos_local).length() * 100.0);
        worst_rot = worst_rot.max(geodesic_angle(f.rot_local, t.rot_local).to_degrees());
    }
    (worst_length, worst_pos, worst_rot)
}

#[test]
fn ground_truth_rotations_give_back_the_lengths_and_offsets_of_a_new_body() {
    let clip = reproportioned_sample();
    let (frames, offsets) = common::bodies::noisy_trackers(&clip, 13);
    let base = tracksuit_math::character::skeleton();
    let options = FitOptions {
        rotation_offsets: true,
        // Exact poses: every fitted offset is kept (the default drops those under 3 cm,
        // the network's poses' offset error).
        min_offset_m: 0.0,
        ..FitOptions::default()
    };
    let fit =
        fit_calibration_with(&mut GroundTruth { clip: &clip }, &base, &frames, &options).unwrap();
    for line in fit.summary_lines(&base) {
        eprintln!("{line}");
    }
    let (length_cm, pos_cm, rot_deg) = errors(&fit.calibration, &base, &clip.skeleton, &offsets);
    eprintln!("worst: segment {length_cm:.2} cm, offset {pos_cm:.2} cm / {rot_deg:.2} deg");
    assert!(length_cm < 1.5, "segment off by {length_cm:.2} cm");
    assert!(
        pos_cm < 1.0 && rot_deg < 3.0,
        "offsets off by {pos_cm:.2} cm, {rot_deg:.2} deg"
    );
    assert!(
        fit.residual_rms_cm < 1.0,
        "residual {}",
        fit.residual_rms_cm
    );
}

/// A body whose hips and spine joint sit higher than the character's (as motion capture puts
/// them), which no tracker shows: told its trunk shape (as the engine is told the body
/// models' `models/trunk_shape.json`), the fit still recovers its lengths, keeps the shape, and
/// its calibrated skeleton has every body joint where the body has it; on the character's
/// trunk the hidden joints are centimetres off.
#[test]
fn a_trunk_shape_puts_the_joints_the_trackers_miss_where_the_body_has_them() {
    let walk = reproportioned_sample();
    let mut offsets = walk.skeleton.offsets_in_parent().to_vec();
    for (name, dy) in [
        ("left_upper_leg", 0.025),
        ("right_upper_leg", 0.025),
        ("spine", 0.07),
        ("chest", -0.07),
    ] {
        offsets[walk.skeleton.index_of(name).unwrap()].y += dy;
    }
    let body = walk.skeleton.with_offsets(offsets).unwrap();
    let trunk = TrunkShape::of_skeleton(&body).unwrap();
    let clip = common::bodies::with_skeleton(&walk, body);
    let (frames, _) = common::bodies::noisy_trackers(&clip, 17);
    let base = tracksuit_math::character::skeleton();
    let fit_with = |trunk: Option<TrunkShape>| {
        let options = FitOptions {
            trunk,
            // Exact poses: every fitted offset is kept.
            min_offset_m: 0.0,
            ..FitOptions::default()
        };
        fit_calibration_with(&mut GroundTruth { clip: &clip }, &base, &frames, &options)
            .unwrap()
            .calibration
    };
    let rest_error_cm = |found: &Calibration| {
        let ours = found.skeleton(&base).rest_positions_world();
        let theirs = clip.skeleton.rest_positions_world();
        let names = tracksuit_math::character::BODY_JOINTS;
        names
            .iter()
            .map(|n| {
                let (j, k) = (
                    base.index_of(n).unwrap(),
                    clip.skeleton.index_of(n).unwrap(),
                );
                ((ours[j] - ours[0]) - (theirs[k] - theirs[0])).length() * 100.0
            })
            .sum::<f32>()
            / names.len() as f32
    };
    let shaped = fit_with(Some(trunk));
    let plain = fit_with(None);
    let (shaped_cm, plain_cm) = (rest_error_cm(&shaped), rest_error_cm(&plain));
    let segment_cm = mean_segment_error_cm(&shaped, &base, &clip.skeleton);
    eprintln!(
        "mean body joint error at rest: {shaped_cm:.2} cm told the trunk, {plain_cm:.2} cm without; segments {segment_cm:.2} cm"
    );
    assert_eq!(shaped.trunk, Some(trunk));
    assert!(segment_cm < 1.0, "segments off by {segment_cm:.2} cm");
    assert!(shaped_cm < 1.0, "joints off by {shaped_cm:.2} cm");
    assert!(
        plain_cm > 2.0 * shaped_cm,
        "the trunk made little difference: {plain_cm:.2} cm"
    );
}

/// The mean absolute segment error (cm, ankle height apart) of `found` against `truth`.
fn mean_segment_error_cm(found: &Calibration, base: &Skeleton, truth: &Skeleton) -> f32 {
    let found = found.proportions(base);
    let truth = BodyProportions::of_skeleton(truth);
    let segments: Vec<Segment> = Segment::ALL
        .into_iter()
        .filter(|s| *s != Segment::AnkleHeight)
        .collect();
    segments
        .iter()
        .map(|s| (found.get(*s) - truth.get(*s)).abs() * 100.0)
        .sum::<f32>()
        / segments.len() as f32
}

/// The same through the shipped engine: the body network poses the frames. The network's
/// poses are not exact, so the targets do not hold here (measured, printed); the fit
/// must beat the starting guess (the character scaled to the head tracker's height), restore
/// the engine's settings and leave it the fitted calibration.
#[test]
fn the_engine_fit_recovers_a_new_body_from_the_sample_walk() {
    let Some(mut engine) = common::engine(tracksuit_engine::EngineConfig::default()) else {
        return;
    };
    let clip = reproportioned_sample();
    let (frames, offsets) = common::bodies::noisy_trackers(&clip, 13);
    let base = engine.base_skeleton().clone();
    let config = engine.config().clone();
    let fit =
        tracksuit_engine::fit_calibration(&mut engine, &frames, &FitOptions::default()).unwrap();
    for line in fit.summary_lines(&base) {
        eprintln!("{line}");
    }
    let (length_cm, pos_cm, rot_deg) = errors(&fit.calibration, &base, &clip.skeleton, &offsets);
    eprintln!("worst: segment {length_cm:.2} cm, offset {pos_cm:.2} cm / {rot_deg:.2} deg");
    assert_eq!(
        engine.config(),
        &config,
        "the engine's settings are restored"
    );
    assert_eq!(
        engine.calibration(),
        &fit.calibration,
        "the engine keeps the fit"
    );
    let head_scale = frames
        .iter()
        .filter_map(|f| f.poses[0])
        .map(|p| p.pos_world.y)
        .fold(0.0, f32::max)
        / 1.56;
    let guess = Calibration {
        body: tracksuit_engine::BodyShape::Measured(
            BodyProportions::of_skeleton(&base).scaled(head_scale),
        ),
        ..Calibration::default()
    };
    let (fitted, guessed) = (
        mean_segment_error_cm(&fit.calibration, &base, &clip.skeleton),
        mean_segment_error_cm(&guess, &base, &clip.skeleton),
    );
    eprintln!("mean segment error: fit {fitted:.2} cm, scaled character {guessed:.2} cm");
    assert!(
        fitted < guessed,
        "fit {fitted:.2} cm vs guess {guessed:.2} cm"
    );
    assert!(
        length_cm < 6.0 && pos_cm < 6.0,
        "far off: {length_cm} cm, {pos_cm} cm"
    );
}

/// No frames, NaN readings and a tracker that never appears: an error or a warning, no panic.
#[test]
fn bad_captures_give_an_error_or_a_warning() {
    let clip = reproportioned_sample();
    let (mut frames, _) = common::bodies::noisy_trackers(&clip, 3);
    let base = tracksuit_math::character::skeleton();
    let mut poser = GroundTruth { clip: &clip };
    let options = FitOptions::default();
    assert!(fit_calibration_with(&mut poser, &base, &[], &options).is_err());

    let nan = tracksuit_trackers::TrackerPose::new(glam::Vec3::NAN, Quat::IDENTITY);
    for (k, frame) in frames.iter_mut().enumerate() {
        frame.set_pose(tracksuit_trackers::TrackerRole::LeftWrist, None);
        if k % 7 == 0 {
            frame.set_pose(tracksuit_trackers::TrackerRole::Head, Some(nan));
        }
    }
    let fit = fit_calibration_with(&mut poser, &base, &frames, &options).unwrap();
    assert!(
        fit.warnings
            .contains(&tracksuit_engine::FitWarning::MissingTracker("left_wrist")),
        "{:?}",
        fit.warnings
    );
    assert!(fit.residual_rms_cm.is_finite());
    assert!(fit.calibration.proportions(&base).check().is_ok());
    let lines = fit.summary_lines(&base);
    assert!(lines[0].starts_with("height: "), "{lines:?}");
    assert!(
        lines.iter().any(|l| l.contains("left_wrist was missing")),
        "{lines:?}"
    );
}

/// A T-pose second first, then the walk: the T-pose calibration (the headset's place known)
/// is the fit's prior: its size starts the lengths and its rotation offsets (exact in a T-pose,
/// where the joints' rotations are known) are kept, while the motion splits the segments the
/// T-pose could only scale and finds the position offsets, which a T-pose of a body with other
/// proportions gets wrong by centimetres.
#[test]
fn a_tpose_prior_and_the_motion_together() {
    let clip = reproportioned_sample();
    let (frames, offsets) = common::bodies::noisy_trackers(&clip, 21);
    let base = tracksuit_math::character::skeleton();
    let tpose = Clip {
        skeleton: clip.skeleton.clone(),
        fps: 30.0,
        poses: vec![
            tracksuit_math::Pose::rest(
                clip.skeleton.len(),
                clip.skeleton.offsets_in_parent()[0]
            );
            30
        ],
    };
    let mut rng = StdRng::seed_from_u64(22);
    let options = VirtualTrackerOptions {
        offsets: Some(offsets),
        noise: Some(TrackerNoise::new(0.001, 0.2f32.to_radians())),
    };
    let tpose_frames = tracker_frames(&tpose, 30.0, &options, &mut rng).unwrap();
    let head = offsets[tracksuit_trackers::TrackerRole::Head.index()];
    let prior = Calibration::from_tpose(
        &tpose_frames,
        &base,
        &tracksuit_engine::CalibrationOptions {
            height_m: None,
            head_offset: Some(head),
            trunk: None,
        },
    )
    .unwrap();
    let (_, tpose_pos_cm, tpose_rot_deg) = errors(&prior, &base, &clip.skeleton, &offsets);
    let fit = fit_calibration_with(
        &mut GroundTruth { clip: &clip },
        &base,
        &frames,
        &FitOptions {
            prior: Some(prior),
            min_offset_m: 0.0,
            ..FitOptions::default()
        },
    )
    .unwrap();
    let (length_cm, pos_cm, rot_deg) = errors(&fit.calibration, &base, &clip.skeleton, &offsets);
    eprintln!(
        "T-pose alone: offsets off by {tpose_pos_cm:.2} cm / {tpose_rot_deg:.2} deg; with the motion: segment {length_cm:.2} cm, offsets {pos_cm:.2} cm / {rot_deg:.2} deg"
    );
    assert!(length_cm < 1.5, "segment off by {length_cm:.2} cm");
    assert!(
        pos_cm < 1.0 && rot_deg < 3.0,
        "offsets off by {pos_cm:.2} cm, {rot_deg:.2} deg"
    );
    assert!(
        tpose_pos_cm > pos_cm,
        "the motion improves the T-pose's offsets"
    );
}

/// A live session: the running estimate keeps a bounded window of the stream, refits on its
/// cadence once enough motion is in, each fit being the offline fit of the same recent frames,
/// and it learns the new body from a few seconds (poses from the ground truth: no models).
#[test]
fn a_running_estimate_refits_on_the_recent_window() {
    let clip = reproportioned_sample();
    let (frames, _) = common::bodies::noisy_trackers(&clip, 5);
    let base = tracksuit_math::character::skeleton();
    let (window, every, min) = (120, 60, 90);
    let mut running = RunningCalibration::new(4.0, 2.0, 3.0, FitOptions::default());
    let mut poser = GroundTruth { clip: &clip };
    let mut fit_at = Vec::new();
    for (k, frame) in frames.iter().enumerate() {
        running.observe(*frame);
        assert!(running.len() <= window, "bounded: {} frames", running.len());
        if !running.is_due() {
            continue;
        }
        let fit = running.refit_with(&mut poser, &base).unwrap().clone();
        fit_at.push(k + 1);
        let recent = &frames[(k + 1).saturating_sub(window)..=k];
        let offline = fit_calibration_with(&mut poser, &base, recent, &FitOptions::default());
        assert_eq!(fit, offline.unwrap(), "the fit of the window at frame {k}");
        assert!(!running.is_due(), "not due again at once");
    }
    let expected: Vec<usize> = (min..=frames.len()).step_by(every).collect();
    assert!(!expected.is_empty(), "{} frames", frames.len());
    assert_eq!(
        fit_at, expected,
        "a fit once {min} frames are in, then every {every}"
    );
    let latest = running.latest().expect("a fit ran");
    let error = mean_segment_error_cm(&latest.calibration, &base, &clip.skeleton);
    let start = mean_segment_error_cm(&Calibration::default(), &base, &clip.skeleton);
    eprintln!("running estimate: mean segment error {error:.2} cm (the character: {start:.2})");
    assert!(error < 0.5 * start, "{error:.2} cm vs {start:.2} cm");
}

/// A fit told to stop (a live session ending) gives up with `Cancelled` within a batch of
/// frames and leaves the engine's settings and calibration as they were.
#[test]
fn a_fit_told_to_stop_leaves_the_engine_as_it_was() {
    let clip = reproportioned_sample();
    let (frames, _) = common::bodies::noisy_trackers(&clip, 5);
    let base = tracksuit_math::character::skeleton();
    let neutral = tracksuit_math::Pose::rest(base.len(), base.offsets_in_parent()[0]);
    let config = tracksuit_engine::EngineConfig::default();
    let mut engine =
        tracksuit_engine::Engine::ik_only(neutral, &base, Calibration::default(), config.clone())
            .unwrap();
    let asked = std::cell::Cell::new(0);
    let stop_at_third = || {
        asked.set(asked.get() + 1);
        asked.get() >= 3
    };
    let fit = tracksuit_engine::fit_calibration_unless(
        &mut engine,
        &frames,
        &FitOptions::default(),
        &stop_at_third,
    );
    assert!(matches!(fit, Err(CalibrationError::Cancelled)), "{fit:?}");
    assert_eq!(asked.get(), 3, "it stops when told, not later");
    assert_eq!(engine.config(), &config);
    assert_eq!(engine.calibration(), &Calibration::default());
    // Not told to stop, the same fit finishes.
    let fit = tracksuit_engine::fit_calibration_unless(
        &mut engine,
        &frames,
        &FitOptions::default(),
        &|| false,
    );
    assert!(fit.is_ok(), "{fit:?}");
}

/// The fit poses with the network alone: an engine with reach IK on (as `serve` and the viewer
/// run) fits the same body as one without.
#[test]
fn the_fit_is_the_same_whatever_ik_the_engine_runs() {
    let with_reach = tracksuit_engine::EngineConfig {
        reach_ik: true,
        ..tracksuit_engine::EngineConfig::default()
    };
    let (Some(mut plain), Some(mut reaching)) = (
        common::engine(tracksuit_engine::EngineConfig::default()),
        common::engine(with_reach),
    ) else {
        return;
    };
    let clip = reproportioned_sample();
    let (frames, _) = common::bodies::noisy_trackers(&clip, 7);
    let options = FitOptions::default();
    let a = tracksuit_engine::fit_calibration(&mut plain, &frames, &options).unwrap();
    let b = tracksuit_engine::fit_calibration(&mut reaching, &frames, &options).unwrap();
    assert_eq!(a.calibration, b.calibration);
    assert!(
        reaching.config().reach_ik,
        "the engine's own settings come back"
    );
}
