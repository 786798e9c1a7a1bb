//! Frames driven by a clock ([`Engine::poll_until`]) as well as by samples: a stalled tracker,
//! or the whole stream gone silent, never stops the frames; the silent trackers are held, then
//! lost. Runs the trained models when `models/` has them, else tracksuit-infer's weightless
//! stand-ins; skips without ONNX Runtime.

mod common;

use common::{engine, sample_log};
use tracksuit_engine::{Engine, EngineConfig, EngineFrame, TrackerStatus};
use tracksuit_trackers::{TrackerRole, TrackerSample};

/// Model period, seconds.
const PERIOD_SECS: f64 = 1.0 / 30.0;

/// Every frame due by `now_secs`, each checked to be due (not after the clock).
fn due(engine: &mut Engine, now_secs: f64, out: &mut Vec<EngineFrame>) {
    while let Some(frame) = engine.poll_until(now_secs).expect("models run") {
        assert!(
            frame.time_secs <= now_secs + 1e-9,
            "frame at {} s before the clock says {now_secs} s",
            frame.time_secs
        );
        out.push(frame);
    }
}

/// `samples` pushed at their own times, the clock ticking with them, then the clock alone on
/// to `until_secs` in steps of a sixtieth of a second (a viewer's refresh).
fn clocked(engine: &mut Engine, samples: &[TrackerSample], until_secs: f64) -> Vec<EngineFrame> {
    let mut out = Vec::new();
    for s in samples {
        engine.push(s);
        due(engine, s.time_secs, &mut out);
    }
    let start = samples.last().map_or(0.0, |s| s.time_secs);
    let ticks = ((until_secs - start) * 60.0).ceil() as usize;
    for k in 1..=ticks {
        due(engine, start + k as f64 / 60.0, &mut out);
    }
    out
}

fn assert_evenly_spaced(frames: &[EngineFrame]) {
    for w in frames.windows(2) {
        let dt = w[1].time_secs - w[0].time_secs;
        assert!(
            (dt - PERIOD_SECS).abs() < 1e-9,
            "{dt} s between frames at {}",
            w[0].time_secs
        );
    }
}

#[test]
fn a_clock_ticking_with_the_samples_gives_the_frames_of_the_samples() {
    let (Some(mut by_samples), Some(mut by_clock)) = (
        engine(EngineConfig::default()),
        engine(EngineConfig::default()),
    ) else {
        return;
    };
    let samples = sample_log();
    let mut expected = Vec::new();
    for s in &samples {
        by_samples.push(s);
        while let Some(f) = by_samples.poll().expect("models run") {
            expected.push(f);
        }
    }
    let got = clocked(&mut by_clock, &samples, 0.0);
    assert_eq!(got.len(), expected.len());
    for (a, b) in got.iter().zip(&expected) {
        assert_eq!(a.time_secs, b.time_secs);
        assert_eq!(a.pose, b.pose);
    }
}

#[test]
fn a_stalled_tracker_never_holds_the_frames_back() {
    let Some(mut e) = engine(EngineConfig::default()) else {
        return;
    };
    let stall_secs = 2.0;
    let samples: Vec<TrackerSample> = sample_log()
        .into_iter()
        .filter(|s| s.time_secs < 4.0)
        .filter(|s| !(s.role == TrackerRole::RightAnkle && s.time_secs > stall_secs))
        .collect();
    let frames = clocked(&mut e, &samples, 4.0);
    assert_evenly_spaced(&frames);
    let last = frames.last().expect("frames");
    assert!(
        last.time_secs >= 4.0 - 0.1 - PERIOD_SECS,
        "frames reach the clock but for the bridging gap: last at {} s",
        last.time_secs
    );
    let ankle = |f: &EngineFrame| f.trackers[TrackerRole::RightAnkle.index()];
    let status_at = |t: f64| {
        frames
            .iter()
            .find(|f| f.time_secs >= t)
            .map(ankle)
            .expect("a frame")
    };
    assert_eq!(status_at(stall_secs - 0.5), TrackerStatus::Ok);
    assert_eq!(status_at(stall_secs + 0.3), TrackerStatus::Held);
    assert_eq!(status_at(stall_secs + 1.0), TrackerStatus::Lost);
    assert!(frames.iter().all(|f| f.pose.is_finite()));
    let others_ok = frames
        .iter()
        .all(|f| f.trackers[TrackerRole::Head.index()] == TrackerStatus::Ok);
    assert!(others_ok, "the other trackers stay fresh");
}

#[test]
fn a_silent_stream_goes_on_held_then_lost() {
    let Some(mut e) = engine(EngineConfig::default()) else {
        return;
    };
    let silent_secs = 3.0;
    let samples: Vec<TrackerSample> = sample_log()
        .into_iter()
        .filter(|s| s.time_secs <= silent_secs)
        .collect();
    let frames = clocked(&mut e, &samples, silent_secs + 2.0);
    assert_evenly_spaced(&frames);
    let last = frames.last().expect("frames");
    assert!(
        last.time_secs >= silent_secs + 2.0 - 0.1 - PERIOD_SECS,
        "last frame at {} s",
        last.time_secs
    );
    let statuses_at = |t: f64| {
        frames
            .iter()
            .find(|f| f.time_secs >= t)
            .map(|f| f.trackers)
            .expect("a frame")
    };
    assert_eq!(statuses_at(silent_secs - 0.1), [TrackerStatus::Ok; 6]);
    assert_eq!(statuses_at(silent_secs + 0.3), [TrackerStatus::Held; 6]);
    assert_eq!(statuses_at(silent_secs + 1.5), [TrackerStatus::Lost; 6]);
    let still = frames.iter().filter(|f| f.time_secs > silent_secs + 1.0);
    let pelvis = last.joints_world[0].pos_world;
    for f in still {
        assert!(f.pose.is_finite());
        assert!(
            (f.joints_world[0].pos_world - pelvis).length() < 0.05,
            "the held body stays where it was"
        );
    }
    // Without the clock, the silent stream gives nothing more.
    let Some(mut by_samples) = engine(EngineConfig::default()) else {
        return;
    };
    let sampled = run_unfinished(&mut by_samples, &samples);
    assert!(sampled.len() < frames.len() - 50);
}

/// `samples` through `engine` by `push`/`poll`, the stream never finished.
fn run_unfinished(engine: &mut Engine, samples: &[TrackerSample]) -> Vec<EngineFrame> {
    let mut out = Vec::new();
    for s in samples {
        engine.push(s);
        while let Some(f) = engine.poll().expect("models run") {
            out.push(f);
        }
    }
    out
}

#[test]
fn before_any_reading_the_clock_gives_frames_of_lost_trackers() {
    let Some(mut e) = engine(EngineConfig::default()) else {
        return;
    };
    let mut frames = Vec::new();
    for k in 0..=60 {
        due(&mut e, 10.0 + k as f64 / 60.0, &mut frames);
    }
    assert!(frames.len() >= 25, "{} frames", frames.len());
    assert_eq!(frames[0].time_secs, 10.0);
    assert!(
        frames
            .iter()
            .all(|f| f.trackers == [TrackerStatus::Lost; 6])
    );
    assert!(frames.iter().all(|f| f.pose.is_finite()));
}

#[test]
fn a_clock_far_ahead_drops_the_backlog_instead_of_running_on() {
    let Some(mut e) = engine(EngineConfig::default()) else {
        return;
    };
    let samples: Vec<TrackerSample> = sample_log()
        .into_iter()
        .filter(|s| s.time_secs < 1.0)
        .collect();
    let mut frames = clocked(&mut e, &samples, 1.0);
    let before = frames.len();
    due(&mut e, 3600.0, &mut frames);
    due(&mut e, 3600.5, &mut frames);
    let after = frames.len() - before;
    assert!(
        (10..=16).contains(&after),
        "{after} frames after an hour's jump: those of the half second since"
    );
    assert!(e.stats().skipped_frames > 100_000, "{:?}", e.stats());
    assert!(frames[before..].iter().all(|f| f.time_secs >= 3600.0));
    assert!(frames.iter().all(|f| f.pose.is_finite()));
    // The trackers come back on the new clock and are fresh again.
    let back: Vec<TrackerSample> = sample_log()
        .into_iter()
        .filter(|s| s.time_secs < 2.0)
        .map(|s| TrackerSample {
            time_secs: s.time_secs + 3601.0,
            ..s
        })
        .collect();
    let again = clocked(&mut e, &back, 3603.0);
    assert!(
        again
            .iter()
            .any(|f| f.time_secs > 3602.0 && f.trackers == [TrackerStatus::Ok; 6])
    );
}
