//! [`Engine::set_calibration`] and [`Engine::set_config`] take effect live, without reloading
//! the models: the frames that follow are those of an engine built with the new settings
//! (where the setting holds no stream state), invalid settings change nothing. Runs the
//! trained models when `models/` has them, else tracksuit-infer's weightless stand-ins; skips
//! without ONNX Runtime.

mod common;

use common::{engine, run, sample_log, stand_in};
use tracksuit_engine::{Calibration, Engine, EngineConfig, EngineFrame, Models};
use tracksuit_infer::{BodyModel, ModelOptions, Runtime};
use tracksuit_math::character;

/// A version-1 calibration file's calibration: `scale` and a wrist offset of `wrist_m`.
fn calibration(scale: f32, wrist_m: f32) -> Calibration {
    let offset = |x: f32| serde_json::json!({ "pos_local_m": [x, 0.0, 0.0], "rot_local_xyzw": [0.0, 0.0, 0.0, 1.0] });
    let json = serde_json::json!({
        "format": "tracksuit calibration",
        "version": 1,
        "scale": scale,
        "offsets": {
            "head": offset(0.0), "pelvis": offset(0.0),
            "left_wrist": offset(wrist_m), "right_wrist": offset(-wrist_m),
            "left_ankle": offset(0.0), "right_ankle": offset(0.0),
        },
    });
    Calibration::from_json_str(&json.to_string(), "test").expect("a valid calibration")
}

/// Largest joint position difference over the frames from `from`, metres.
fn max_difference_m(a: &[EngineFrame], b: &[EngineFrame], from: usize) -> f32 {
    assert_eq!(a.len(), b.len(), "frame counts differ");
    a.iter()
        .zip(b)
        .skip(from)
        .flat_map(|(fa, fb)| {
            assert_eq!(fa.time_secs, fb.time_secs);
            fa.joints_world
                .iter()
                .zip(&fb.joints_world)
                .map(|(ja, jb)| (ja.pos_world - jb.pos_world).length())
        })
        .fold(0.0, f32::max)
}

/// An engine on the body-aware stand-in (its output holds the body measurements it is told).
fn body_aware(calibration: Calibration, config: EngineConfig) -> Option<Engine> {
    Runtime::get().ok()?;
    let body = BodyModel::load(&stand_in("body_aware_like.onnx"), &ModelOptions::default())
        .expect("stand-in loads");
    Some(
        Engine::with_calibration(
            Models { body, hand: None },
            &character::skeleton(),
            calibration,
            config,
        )
        .expect("engine starts"),
    )
}

#[test]
fn a_calibration_set_before_the_stream_is_one_built_in() {
    let config = EngineConfig {
        delay: 3,
        ..EngineConfig::default()
    };
    let (Some(mut live), Some(mut built)) = (
        body_aware(Calibration::default(), config.clone()),
        body_aware(calibration(1.1, 0.05), config),
    ) else {
        return;
    };
    live.set_calibration(calibration(1.1, 0.05))
        .expect("a valid calibration");
    assert_eq!(live.skeleton(), built.skeleton());
    assert_eq!(live.calibration(), &calibration(1.1, 0.05));
    let samples = sample_log();
    let (got, expected) = (
        run(&mut live, &samples, |_, _| {}),
        run(&mut built, &samples, |_, _| {}),
    );
    assert!(got.len() > 200);
    let diff = max_difference_m(&got, &expected, 0);
    assert!(diff < 1e-5, "joints differ by {diff} m");
}

#[test]
fn a_calibration_set_mid_stream_poses_the_new_body_and_tells_the_model() {
    let config = EngineConfig {
        delay: 3,
        foot_ik: false,
        wrist_ik: false,
        ..EngineConfig::default()
    };
    let (Some(mut live), Some(mut plain)) = (
        body_aware(Calibration::default(), config.clone()),
        body_aware(Calibration::default(), config),
    ) else {
        return;
    };
    let samples = sample_log();
    let switch_at = 100;
    let got = run(&mut live, &samples, |e, n| {
        if n == switch_at {
            e.set_calibration(calibration(1.2, 0.0)).expect("valid");
        }
    });
    let before = run(&mut plain, &samples, |_, _| {});
    assert_eq!(got.len(), before.len());
    assert!(
        max_difference_m(&got[..switch_at], &before[..switch_at], 0) < 1e-6,
        "nothing changes before the switch"
    );
    // The stand-in copies the measurements into the pose: every frame after the switch shows
    // the taller body, and its bones are longer.
    let tall = calibration(1.2, 0.0).skeleton(&character::skeleton());
    assert_eq!(live.skeleton(), &tall);
    let changed = got[switch_at..]
        .iter()
        .zip(&before[switch_at..])
        .filter(|(a, b)| {
            a.pose
                .rot_local
                .iter()
                .zip(&b.pose.rot_local)
                .any(|(x, y)| x.dot(*y).abs() < 1.0 - 1e-4)
        })
        .count();
    assert_eq!(
        changed,
        got.len() - switch_at,
        "the model hears the new body"
    );
    let shin_m = |f: &EngineFrame| {
        let foot = tall.index_of("left_foot").expect("a left foot");
        let knee = tall.parents()[foot].expect("a knee");
        (f.joints_world[foot].pos_world - f.joints_world[knee].pos_world).length()
    };
    let ratio = shin_m(&got[200]) / shin_m(&before[200]);
    assert!((ratio - 1.2).abs() < 1e-3, "the shin grew {ratio}");
    assert!(got.iter().all(|f| f.pose.is_finite()));
}

#[test]
fn ik_settings_set_mid_stream_give_the_frames_of_an_engine_built_with_them() {
    let on = EngineConfig::default();
    let off = EngineConfig {
        wrist_ik: false,
        hands: false,
        ..on.clone()
    };
    let (Some(mut live), Some(mut built)) = (engine(on), engine(off.clone())) else {
        return;
    };
    let samples = sample_log();
    let switch_at = 120;
    let got = run(&mut live, &samples, |e, n| {
        if n == switch_at {
            e.set_config(off.clone()).expect("valid settings");
        }
    });
    let expected = run(&mut built, &samples, |_, _| {});
    assert_eq!(live.config(), &off);
    let diff = max_difference_m(&got, &expected, switch_at);
    assert!(diff < 1e-5, "after the switch joints differ by {diff} m");
    assert!(
        max_difference_m(&got[..switch_at], &expected[..switch_at], 0) > 1e-3,
        "the wrist IK did something before"
    );
}

#[test]
fn a_delay_set_through_the_config_moves_smoothly() {
    let Some(mut e) = engine(EngineConfig::default()) else {
        return;
    };
    let far = EngineConfig {
        delay: 9,
        ..EngineConfig::default()
    };
    let frames = run(&mut e, &sample_log(), |e, n| {
        if n == 60 {
            e.set_config(far.clone()).expect("valid settings");
        }
    });
    let delays: Vec<f32> = frames[60..80].iter().map(|f| f.delay).collect();
    assert_eq!(delays[0], 1.5, "half a frame a frame: {delays:?}");
    assert!(delays.windows(2).all(|w| (w[1] - w[0]).abs() <= 0.5));
    assert_eq!(frames.last().map(|f| f.delay), Some(9.0));
    assert_eq!(e.delay(), 9);
}

#[test]
fn a_new_model_rate_restarts_the_stream_at_that_rate() {
    let Some(mut e) = engine(EngineConfig::default()) else {
        return;
    };
    let samples = sample_log();
    run(&mut e, &samples[..1000], |_, _| {});
    let slow = EngineConfig {
        model_rate_hz: 15.0,
        ..EngineConfig::default()
    };
    e.set_config(slow).expect("valid settings");
    assert_eq!(e.stats().frames, 0, "the stream starts again");
    let later: Vec<_> = samples[1000..].to_vec();
    let frames = run(&mut e, &later, |_, _| {});
    assert!(frames.len() > 20);
    assert_eq!(frames[0].time_secs, later[0].time_secs);
    for w in frames.windows(2) {
        let dt = w[1].time_secs - w[0].time_secs;
        assert!((dt - 1.0 / 15.0).abs() < 1e-9, "frames {dt} s apart");
    }
}

#[test]
fn invalid_settings_are_refused_and_change_nothing() {
    let Some(mut e) = engine(EngineConfig::default()) else {
        return;
    };
    for bad in [
        EngineConfig {
            delay: 0,
            wrist_ik: false,
            ..EngineConfig::default()
        },
        EngineConfig {
            model_rate_hz: f64::NAN,
            ..EngineConfig::default()
        },
        EngineConfig {
            max_jump_m: -1.0,
            ..EngineConfig::default()
        },
    ] {
        assert!(e.set_config(bad).is_err());
        assert_eq!(e.config(), &EngineConfig::default());
    }
}

#[test]
fn the_ik_only_engine_takes_a_calibration_live_too() {
    let base = character::skeleton();
    let neutral = || tracksuit_math::Pose::rest(base.len(), glam::Vec3::ZERO);
    let config = EngineConfig::default();
    let mut live = Engine::ik_only(neutral(), &base, Calibration::default(), config.clone())
        .expect("engine starts");
    let mut built =
        Engine::ik_only(neutral(), &base, calibration(0.9, 0.03), config).expect("engine starts");
    live.set_calibration(calibration(0.9, 0.03)).expect("valid");
    let samples = sample_log();
    let (got, expected) = (
        run(&mut live, &samples, |_, _| {}),
        run(&mut built, &samples, |_, _| {}),
    );
    assert!(got.len() > 200);
    assert!(max_difference_m(&got, &expected, 0) < 1e-6);
}
