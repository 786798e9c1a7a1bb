//! Fixed-rate resampling of tracker streams.

use glam::{Quat, Vec3};
use rand::rngs::StdRng;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use tracksuit_trackers::{
    ResampleError, Resampler, ResamplerConfig, TrackerFrame, TrackerPose, TrackerRole,
    TrackerSample, resample,
};

const TOLERANCE: f32 = 1e-5;
const START_SECS: f64 = 3.0;

/// Analytic motion: position linear in time, rotation about a fixed axis at constant speed.
fn analytic_pose(role: TrackerRole, t: f64) -> TrackerPose {
    let k = role.index() as f32;
    let dt = (t - START_SECS) as f32;
    let pos = Vec3::new(0.2 * k - 0.5, 0.3 + 0.2 * k, 0.1) + Vec3::new(0.4, -0.1 * k, 0.25) * dt;
    let axis = Vec3::new(0.2 * k, 1.0, -0.3).normalize();
    let base = Quat::from_rotation_x(0.3 * k);
    let rot = Quat::from_axis_angle(axis, (1.5 + 0.2 * k) * dt) * base;
    TrackerPose::new(pos, rot)
}

/// `instants` instants at `rate_hz`, all six roles per instant (role order as given).
fn stream(rate_hz: f64, instants: usize, roles: &[TrackerRole]) -> Vec<TrackerSample> {
    let mut out = Vec::new();
    for i in 0..instants {
        let t = START_SECS + i as f64 / rate_hz;
        for &role in roles {
            out.push(TrackerSample::new(t, role, analytic_pose(role, t)));
        }
    }
    out
}

fn assert_pose_close(actual: &TrackerPose, expected: &TrackerPose, what: &str) {
    let dp = (actual.pos_world - expected.pos_world).abs().max_element();
    assert!(dp <= TOLERANCE, "{what}: position off by {dp}");
    let q = if actual.rot_world.dot(expected.rot_world) < 0.0 {
        -actual.rot_world
    } else {
        actual.rot_world
    };
    let dq = glam::Vec4::from(q - expected.rot_world).abs().max_element();
    assert!(dq <= TOLERANCE, "{what}: rotation off by {dq}");
}

fn assert_analytic(frames: &[TrackerFrame], roles: &[TrackerRole]) {
    for frame in frames {
        for role in TrackerRole::ALL {
            let what = format!("{role} at {}", frame.time_secs);
            match (frame.pose(role), roles.contains(&role)) {
                (Some(pose), true) => {
                    assert_pose_close(pose, &analytic_pose(role, frame.time_secs), &what)
                }
                (None, false) => {}
                (got, _) => panic!("{what}: unexpected presence {:?}", got.is_some()),
            }
        }
    }
}

fn assert_regular_times(frames: &[TrackerFrame], rate_hz: f64) {
    for (k, frame) in frames.iter().enumerate() {
        let expected = START_SECS + k as f64 / rate_hz;
        assert!(
            (frame.time_secs - expected).abs() < 1e-9,
            "frame {k} at {}",
            frame.time_secs
        );
    }
}

#[test]
fn downsampling_90_to_30_matches_analytic_poses() -> Result<(), ResampleError> {
    let frames = resample(stream(90.0, 901, &TrackerRole::ALL), 30.0)?;
    assert!(
        (300..=301).contains(&frames.len()),
        "{} frames",
        frames.len()
    );
    assert_regular_times(&frames, 30.0);
    assert_analytic(&frames, &TrackerRole::ALL);
    Ok(())
}

#[test]
fn upsampling_30_to_90_matches_analytic_poses() -> Result<(), ResampleError> {
    let frames = resample(stream(30.0, 301, &TrackerRole::ALL), 90.0)?;
    assert!(
        (900..=901).contains(&frames.len()),
        "{} frames",
        frames.len()
    );
    assert_regular_times(&frames, 90.0);
    assert_analytic(&frames, &TrackerRole::ALL);
    Ok(())
}

#[test]
fn jittery_timestamps_still_match_analytic_poses() -> Result<(), ResampleError> {
    let mut rng = StdRng::seed_from_u64(11);
    let mut samples = Vec::new();
    for i in 0..900 {
        for role in TrackerRole::ALL {
            let jitter = if i == 0 {
                0.0
            } else {
                rng.random_range(-0.003..0.003)
            };
            let t = START_SECS + i as f64 / 90.0 + jitter;
            samples.push(TrackerSample::new(t, role, analytic_pose(role, t)));
        }
    }
    let mut resampler = Resampler::new(30.0)?;
    for sample in &samples {
        resampler.push(sample);
    }
    resampler.finish();
    let frames: Vec<_> = resampler.drain_frames().collect();
    assert_eq!(resampler.dropped_out_of_order(), 0);
    assert!(frames.len() >= 299);
    assert_regular_times(&frames, 30.0);
    // Interior frames are bracketed for every role; the last one may be held.
    assert_analytic(&frames[..frames.len() - 1], &TrackerRole::ALL);
    Ok(())
}

#[test]
fn shuffled_role_order_gives_identical_frames() -> Result<(), ResampleError> {
    let ordered = stream(90.0, 300, &TrackerRole::ALL);
    let mut rng = StdRng::seed_from_u64(5);
    let mut shuffled = ordered.clone();
    for instant in shuffled.chunks_mut(6) {
        instant.shuffle(&mut rng);
    }
    assert_ne!(ordered, shuffled);
    let a = resample(ordered, 30.0)?;
    let b = resample(shuffled, 30.0)?;
    assert_eq!(a, b);
    assert_analytic(&b, &TrackerRole::ALL);
    Ok(())
}

#[test]
fn out_of_order_and_invalid_samples_are_dropped_and_counted() -> Result<(), ResampleError> {
    let clean = stream(90.0, 300, &TrackerRole::ALL);
    let mut dirty = clean.clone();
    let stale_time = dirty[600].time_secs - 0.5;
    let stale = TrackerSample::new(stale_time, TrackerRole::Head, TrackerPose::IDENTITY);
    let mut nan = dirty[900];
    nan.pose.pos_world.x = f32::NAN;
    let mut inf_time = dirty[901];
    inf_time.time_secs = f64::INFINITY;
    let mut zero_quat = dirty[902];
    zero_quat.pose.rot_world = Quat::from_xyzw(0.0, 0.0, 0.0, 0.0);
    dirty.insert(1000, zero_quat);
    dirty.insert(950, inf_time);
    dirty.insert(920, nan);
    dirty.insert(601, stale);

    let mut resampler = Resampler::new(30.0)?;
    let mut frames = Vec::new();
    for sample in &dirty {
        resampler.push(sample);
        frames.extend(resampler.drain_frames());
    }
    resampler.finish();
    frames.extend(resampler.drain_frames());
    assert_eq!(resampler.dropped_out_of_order(), 1);
    assert_eq!(resampler.dropped_invalid(), 3);
    assert_eq!(frames, resample(clean, 30.0)?);
    Ok(())
}

#[test]
fn a_missing_role_gives_none() -> Result<(), ResampleError> {
    let roles: Vec<_> = TrackerRole::ALL
        .into_iter()
        .filter(|r| *r != TrackerRole::LeftAnkle)
        .collect();
    let frames = resample(stream(90.0, 300, &roles), 30.0)?;
    assert!(!frames.is_empty());
    assert!(
        frames
            .iter()
            .all(|f| f.pose(TrackerRole::LeftAnkle).is_none() && f.present_count() == 5)
    );
    assert_analytic(&frames, &roles);
    Ok(())
}

#[test]
fn frames_stream_out_before_finish() -> Result<(), ResampleError> {
    let mut resampler = Resampler::new(30.0)?;
    let mut emitted = 0;
    for sample in stream(90.0, 90, &TrackerRole::ALL) {
        resampler.push(&sample);
        emitted += resampler.drain_frames().count();
    }
    // One second of input: all but the newest frame are out without finish().
    assert!(emitted >= 29, "only {emitted} frames before finish");
    resampler.finish();
    assert!(emitted + resampler.drain_frames().count() >= 30);
    Ok(())
}

#[test]
fn finish_holds_last_pose_for_the_tail() -> Result<(), ResampleError> {
    let mut samples = stream(90.0, 91, &TrackerRole::ALL);
    // Pelvis stops 2 instants early.
    let cut = samples.len() - 12;
    samples.retain_with_index(cut);
    let last_pelvis = samples
        .iter()
        .rev()
        .find(|s| s.role == TrackerRole::Pelvis)
        .map(|s| s.pose);
    let frames = resample(samples, 30.0)?;
    let tail = frames
        .last()
        .and_then(|f| f.pose(TrackerRole::Pelvis))
        .copied();
    match (tail, last_pelvis) {
        (Some(tail), Some(last)) => assert_pose_close(&tail, &last, "held tail"),
        other => panic!("expected a held pelvis pose, got {other:?}"),
    }
    Ok(())
}

/// Keeps all samples before `cut` and only non-pelvis samples after it.
trait RetainWithIndex {
    fn retain_with_index(&mut self, cut: usize);
}

impl RetainWithIndex for Vec<TrackerSample> {
    fn retain_with_index(&mut self, cut: usize) {
        let mut index = 0;
        self.retain(|s| {
            index += 1;
            index <= cut || s.role != TrackerRole::Pelvis
        });
    }
}

#[test]
fn long_dropout_gives_none_then_recovers() -> Result<(), ResampleError> {
    let all = stream(90.0, 360, &TrackerRole::ALL);
    // Right wrist lost between 1.0 s and 2.0 s after the start.
    let lost = |s: &TrackerSample| {
        s.role == TrackerRole::RightWrist && (1.0..2.0).contains(&(s.time_secs - START_SECS))
    };
    let samples: Vec<_> = all.into_iter().filter(|s| !lost(s)).collect();
    let config = ResamplerConfig::new(30.0).with_max_gap_secs(0.2);
    let mut resampler = Resampler::with_config(config)?;
    for sample in &samples {
        resampler.push(sample);
    }
    resampler.finish();
    let frames: Vec<_> = resampler.drain_frames().collect();
    let last_seen = START_SECS + 89.0 / 90.0;
    for frame in &frames {
        let pose = frame.pose(TrackerRole::RightWrist);
        let rel = frame.time_secs - START_SECS;
        if !(1.0 - 1e-9..2.0).contains(&rel) {
            let expected = analytic_pose(TrackerRole::RightWrist, frame.time_secs);
            assert_pose_close(
                pose.unwrap_or(&TrackerPose::IDENTITY),
                &expected,
                "outside dropout",
            );
        } else if frame.time_secs - last_seen <= 0.2 {
            let held = analytic_pose(TrackerRole::RightWrist, last_seen);
            assert_pose_close(pose.unwrap_or(&TrackerPose::IDENTITY), &held, "held");
        } else {
            assert!(pose.is_none(), "expected None at {rel}");
        }
    }
    Ok(())
}

#[test]
fn configurable_start_time() -> Result<(), ResampleError> {
    let config = ResamplerConfig::new(30.0).with_start_time_secs(START_SECS + 0.5);
    let mut resampler = Resampler::with_config(config)?;
    for sample in stream(90.0, 181, &TrackerRole::ALL) {
        resampler.push(&sample);
    }
    resampler.finish();
    let frames: Vec<_> = resampler.drain_frames().collect();
    assert!((frames[0].time_secs - (START_SECS + 0.5)).abs() < 1e-12);
    assert!((45..=46).contains(&frames.len()), "{}", frames.len());
    assert_analytic(&frames, &TrackerRole::ALL);
    Ok(())
}
