//! The batched offline path ([`Engine::poll_batch`]) gives the frames of the per-frame path, and
//! [`Engine::reset`] makes an engine ready for another log. Runs the trained models when
//! `models/` has them, else tracksuit-infer's weightless stand-ins; skips without ONNX Runtime.

mod common;

use common::{engine, run, sample_log};
use tracksuit_engine::{Engine, EngineConfig, EngineFrame};
use tracksuit_trackers::TrackerSample;

fn batched(
    engine: &mut Engine,
    samples: &[TrackerSample],
    chunk: usize,
    batch: usize,
) -> Vec<EngineFrame> {
    let mut out = Vec::new();
    let drain = |engine: &mut Engine, out: &mut Vec<EngineFrame>| loop {
        let frames = engine.poll_batch(batch).expect("models run");
        if frames.is_empty() {
            break;
        }
        out.extend(frames);
    };
    for part in samples.chunks(chunk) {
        part.iter().for_each(|s| engine.push(s));
        drain(engine, &mut out);
    }
    engine.finish();
    drain(engine, &mut out);
    out
}

/// Largest difference of any joint's world position, metres.
fn max_joint_difference_m(a: &[EngineFrame], b: &[EngineFrame]) -> f32 {
    assert_eq!(a.len(), b.len(), "frame counts differ");
    a.iter()
        .zip(b)
        .flat_map(|(fa, fb)| {
            assert_eq!(fa.time_secs, fb.time_secs);
            assert_eq!(fa.shown_time_secs, fb.shown_time_secs);
            fa.joints_world
                .iter()
                .zip(&fb.joints_world)
                .map(|(ja, jb)| (ja.pos_world - jb.pos_world).length())
        })
        .fold(0.0, f32::max)
}

#[test]
fn batches_give_the_frames_of_the_per_frame_path() {
    let config = EngineConfig {
        delay: 5,
        ..EngineConfig::default()
    };
    let (Some(mut single), Some(mut batch)) = (engine(config.clone()), engine(config)) else {
        return;
    };
    let samples = sample_log();
    let expected = run(&mut single, &samples, |_, _| {});
    let got = batched(&mut batch, &samples, 500, 64);
    assert!(expected.len() > 200);
    let diff = max_joint_difference_m(&expected, &got);
    assert!(diff < 1e-4, "batched joints differ by {diff} m");
    assert!(
        got.iter()
            .any(|f| f.pose.rot_local.iter().skip(1).any(|q| q.w < 0.999)),
        "the pose is not the rest pose"
    );
}

#[test]
fn reset_starts_a_new_log_as_a_fresh_engine_would() {
    let (Some(mut fresh), Some(mut reused)) = (
        engine(EngineConfig::default()),
        engine(EngineConfig::default()),
    ) else {
        return;
    };
    let samples = sample_log();
    let expected = batched(&mut fresh, &samples, 1000, 256);
    batched(&mut reused, &samples[..2000], 1000, 256);
    reused.reset().expect("reset");
    let got = batched(&mut reused, &samples, 1000, 256);
    assert_eq!(
        got.last().map(|f| f.stats.frames),
        Some(expected.len() as u64),
        "counts start again"
    );
    assert!(max_joint_difference_m(&expected, &got) < 1e-4);
}

#[test]
fn an_empty_batch_is_no_frames() {
    let Some(mut e) = engine(EngineConfig::default()) else {
        return;
    };
    assert!(e.poll_batch(256).expect("nothing to run").is_empty());
    assert!(e.process_batch(&[]).expect("nothing to run").is_empty());
}

#[test]
fn finish_runs_the_delayed_tail_so_the_shown_pose_reaches_the_end() {
    let config = EngineConfig {
        delay: 5,
        ..EngineConfig::default()
    };
    let (Some(mut single), Some(mut batch)) = (engine(config.clone()), engine(config)) else {
        return;
    };
    let samples = sample_log();
    let log_end_secs = samples.iter().map(|s| s.time_secs).fold(0.0, f64::max);
    let frames = run(&mut single, &samples, |_, _| {});
    assert_eq!(
        frames.len(),
        241 + 4,
        "8 s at 30 fps, then delay - 1 frames"
    );
    let last = frames.last().expect("frames");
    assert!(
        (last.shown_time_secs - log_end_secs).abs() < 1e-6,
        "shown {} s, log ends at {log_end_secs} s",
        last.shown_time_secs
    );
    for (k, w) in frames.windows(2).enumerate() {
        let dt = w[1].time_secs - w[0].time_secs;
        assert!((dt - 1.0 / 30.0).abs() < 1e-9, "frame {k}: {dt} s apart");
    }
    let tail = &frames[241..];
    assert!(tail.iter().all(|f| f.time_secs > log_end_secs));
    assert!(tail.iter().all(|f| f.trackers == frames[240].trackers));
    let batched = batched(&mut batch, &samples, 700, 100);
    assert!(max_joint_difference_m(&frames, &batched) < 1e-4);
    single.finish();
    assert!(
        single.poll().expect("nothing runs").is_none(),
        "finishing again adds nothing"
    );
    // Readings after `finish` continue the stream after the frames already given.
    single.push(&TrackerSample {
        time_secs: log_end_secs + 1.0,
        ..samples[samples.len() - 1]
    });
    single.finish();
    let more: Vec<EngineFrame> =
        std::iter::from_fn(|| single.poll().expect("models run")).collect();
    assert!(more.iter().all(|f| f.time_secs > last.time_secs));
}
