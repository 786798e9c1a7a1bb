//! Feet on the floor (issue 13): no heel, ball or toe tip of the engine's output goes through
//! the floor (y = 0), on the project's sample and on held-out motion with noisy trackers, and
//! planted soles stay as near the floor as the motion's own.

mod common;

use rand::SeedableRng;
use rand::rngs::StdRng;
use tracksuit_engine::{Calibration, Engine, EngineConfig, EngineFrame};
use tracksuit_math::{Foot, Pose, character, forward_kinematics};
use tracksuit_metrics::{FloorContact, floor_contact};
use tracksuit_mocap::load_clip;
use tracksuit_mocap::virtual_trackers::{VirtualTrackerOptions, frames_to_samples, tracker_frames};
use tracksuit_trackers::{TrackerNoise, TrackerOffset, TrackerSample};

/// The deepest a foot point may go under the floor in the output (rounding, not a foot).
const MAX_DEPTH_M: f32 = 0.001;
/// Planted soles of the output at most this much higher than the motion's own planted soles.
const MAX_PLANTED_SOLE_GAP_M: f32 = 0.02;

/// Held-out clips (test splits) with stance, kneeling and kicking, where feet went through.
const HELD_OUT: [&str; 3] = [
    "bandai-namco/test/dataset-2_walk-turn-right_normal_005.bvh",
    "mixamo/test/characterstudio_kneelingpointing.bvh",
    "mixamo/test/oasis_mma-kick.bvh",
];

fn contact(engine: &Engine, frames: &[EngineFrame]) -> FloorContact {
    let feet = Foot::both(engine.skeleton()).expect("the character has feet");
    let joints: Vec<_> = frames.iter().map(|f| f.joints_world.clone()).collect();
    floor_contact(&joints, &feet, engine.config().model_rate_hz as f32)
}

fn assert_above_floor(what: &str, c: &FloorContact) {
    assert!(c.frames > 30, "{what}: enough frames ({})", c.frames);
    assert_eq!(c.frames_below, 0, "{what}: frames through the floor: {c:?}");
    assert!(c.worst_depth_m < MAX_DEPTH_M, "{what}: {c:?}");
}

#[test]
fn the_sample_keeps_its_feet_above_the_floor_with_the_models() {
    let Some(mut engine) = common::engine(EngineConfig::default()) else {
        return;
    };
    let frames = common::run(&mut engine, &common::sample_log(), |_, _| {});
    let c = contact(&engine, &frames);
    assert_above_floor("sample, model + IK", &c);
    assert!(c.planted > 50, "the walk plants its feet: {c:?}");
}

#[test]
fn the_sample_keeps_its_feet_above_the_floor_with_ik_alone() {
    let base = character::skeleton();
    let neutral = Pose::rest(base.len(), glam::Vec3::ZERO);
    let mut engine = Engine::ik_only(
        neutral,
        &base,
        Calibration::default(),
        EngineConfig::default(),
    )
    .expect("IK-only engine starts");
    let frames = common::run(&mut engine, &common::sample_log(), |_, _| {});
    assert_above_floor("sample, IK only", &contact(&engine, &frames));
}

#[test]
fn held_out_motion_keeps_its_feet_above_the_floor_with_noisy_trackers() {
    let data = match std::env::var_os("TRACKSUIT_DATA") {
        Some(d) => std::path::PathBuf::from(d),
        None => std::path::PathBuf::from(std::env::var_os("HOME").unwrap_or_default())
            .join(".cache/tracksuit-data"),
    };
    let clips: Vec<_> = HELD_OUT.iter().map(|c| data.join(c)).collect();
    if let Some(missing) = clips.iter().find(|c| !c.is_file()) {
        tracksuit_testkit::skip(format_args!("no held-out clip {}", missing.display()));
        return;
    }
    for path in clips {
        let Some(mut engine) = common::engine(EngineConfig::default()) else {
            return;
        };
        let clip = load_clip(&path).expect("clip loads");
        let truth: Vec<_> = clip
            .poses
            .iter()
            .map(|p| forward_kinematics(&clip.skeleton, p))
            .collect();
        let truth = floor_contact(&truth, &Foot::both(&clip.skeleton).unwrap(), clip.fps);
        let frames = common::run(&mut engine, &noisy_samples(&clip), |_, _| {});
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let out = contact(&engine, &frames);
        assert_above_floor(&name, &out);
        let soles = format!(
            "{name}: planted soles at {:.1} mm, the motion's at {:.1} mm",
            out.mean_planted_sole_m * 1000.0,
            truth.mean_planted_sole_m * 1000.0
        );
        eprintln!("{soles}");
        // On the floor, or floating no higher than the motion's own soles (the data's ankles
        // sit about 2 cm higher over the floor than the character's) by more than the gap.
        assert!(
            out.mean_planted_sole_m < truth.mean_planted_sole_m + MAX_PLANTED_SOLE_GAP_M,
            "{soles}"
        );
    }
}

/// The clip's trackers at 90 Hz, noisy as `tracksuit eval`'s default condition (5 mm / 1 deg
/// noise, 1 cm / 3 deg offsets), seeded.
fn noisy_samples(clip: &tracksuit_mocap::Clip) -> Vec<TrackerSample> {
    let mut rng = StdRng::seed_from_u64(13);
    let offsets = std::array::from_fn(|_| TrackerOffset::random(0.01, 3f32.to_radians(), &mut rng));
    let options = VirtualTrackerOptions {
        offsets: Some(offsets),
        noise: Some(TrackerNoise {
            pos_sigma_m: 0.005,
            rot_sigma_rad: 1f32.to_radians(),
        }),
    };
    let frames = tracker_frames(clip, 90.0, &options, &mut rng).expect("character joints");
    frames_to_samples(&frames).collect()
}
