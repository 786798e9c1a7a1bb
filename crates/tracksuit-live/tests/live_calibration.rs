//! The body learnt from the live stream: a user 8 % taller than the character (the sample
//! walk's trackers scaled about the floor, played forward and back for 80 s) streams into the
//! live server; the fits run on their own thread while the frames keep coming, each body
//! fitted is posed from the next frame on, and the last fit, at the end of the stream, covers
//! its end. IK-only engines (no ONNX Runtime needed): this tests the live plumbing; the fit's
//! accuracy with the network is tested in tracksuit-engine and in `tests/live`.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use tracksuit_engine::{Calibration, Engine, EngineConfig, EngineFrame, FitOptions};
use tracksuit_live::{
    FrameSink, LiveCalibration, LiveCalibrationOptions, LiveError, LiveServer, LiveStatus,
    LogReplay,
};
use tracksuit_math::{Pose, Skeleton, character};
use tracksuit_trackers::{ReadMode, TrackerLogError, TrackerLogReader, TrackerSample};

/// How much taller than the character the streamed user is.
const USER_SCALE: f32 = 1.08;

/// Seconds of motion streamed at least (whole laps of the 8 s walk).
const STREAM_SECS: f64 = 75.0;

/// Each frame's skeleton height (the head joint above the lowest ankle, m), in order.
type Heights = Arc<Mutex<Vec<f32>>>;

struct HeightSink {
    heights: Heights,
}

impl FrameSink for HeightSink {
    fn name(&self) -> &str {
        "height sink"
    }

    fn send(&mut self, _frame: &EngineFrame, skeleton: &Skeleton) -> Result<(), LiveError> {
        self.heights.lock().unwrap().push(rest_height_m(skeleton));
        Ok(())
    }
}

/// The head joint's height above the ankles at rest.
fn rest_height_m(skeleton: &Skeleton) -> f32 {
    let world = tracksuit_math::forward_kinematics(
        skeleton,
        &Pose::rest(skeleton.len(), skeleton.offsets_in_parent()[0]),
    );
    let y = |name: &str| world[skeleton.index_of(name).unwrap()].pos_world.y;
    y("head") - y("left_foot").min(y("right_foot"))
}

fn ik_engine() -> Engine {
    let base = character::skeleton();
    let neutral = Pose::rest(base.len(), base.offsets_in_parent()[0]);
    let config = EngineConfig {
        hands: false,
        ..EngineConfig::default()
    };
    Engine::ik_only(neutral, &base, Calibration::default(), config).unwrap()
}

/// The sample walk's readings scaled by [`USER_SCALE`], played forward, then backward, and
/// so on for [`STREAM_SECS`].
fn taller_user_stream() -> Vec<TrackerSample> {
    let log = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/samples/procedural_walk_trackers.csv");
    let rows: Vec<TrackerSample> = TrackerLogReader::open(&log, ReadMode::Strict)
        .unwrap()
        .map(Result::unwrap)
        .collect();
    let (t0, t1) = (rows[0].time_secs, rows[rows.len() - 1].time_secs);
    let length = t1 - t0;
    let mut stream = Vec::new();
    for lap in 0..(STREAM_SECS / length).ceil() as usize {
        let start = lap as f64 * length;
        let lap_rows: Box<dyn Iterator<Item = &TrackerSample>> = if lap % 2 == 0 {
            Box::new(rows.iter())
        } else {
            Box::new(rows.iter().rev())
        };
        for row in lap_rows {
            let along = if lap % 2 == 0 {
                row.time_secs - t0
            } else {
                t1 - row.time_secs
            };
            let mut sample = *row;
            sample.time_secs = start + along;
            sample.pose.pos_world *= USER_SCALE;
            stream.push(sample);
        }
    }
    stream
}

fn serve(
    stream: Vec<TrackerSample>,
    speed: f64,
    options: LiveCalibrationOptions,
) -> (LiveStatus, Vec<f32>) {
    let heights = Heights::default();
    let sink = HeightSink {
        heights: Arc::clone(&heights),
    };
    let rows = stream.into_iter().map(Ok::<_, TrackerLogError>);
    let source = LogReplay::from_rows("taller user".into(), rows, speed);
    let learning = LiveCalibration::start(ik_engine(), options).unwrap();
    let server = LiveServer::new(ik_engine(), Box::new(source), vec![Box::new(sink)], None)
        .with_live_calibration(learning)
        .start()
        .unwrap();
    while !server.is_finished() {
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let status = server.stop().unwrap();
    let heights = heights.lock().unwrap().clone();
    (status, heights)
}

#[test]
fn the_body_is_learnt_while_the_frames_keep_coming() {
    let stream = taller_user_stream();
    let stream_secs = stream[stream.len() - 1].time_secs;
    let options = LiveCalibrationOptions {
        window_secs: 30.0,
        refit_every_secs: 15.0,
        min_secs: 10.0,
        fit: FitOptions::default(),
    };
    // 80 s of motion in about 8 s: fits are due every 1.5 s of wall time.
    let (status, heights) = serve(stream, 10.0, options);
    let body = status.body.as_ref().expect("the body was learnt");
    let learned = status.learned_calibration.expect("a body was fitted");
    let character_m = rest_height_m(&character::skeleton());
    let learned_m = rest_height_m(&learned.skeleton(&character::skeleton()));
    eprintln!(
        "{} fits, {} frames; height character {character_m:.3} m, learnt {learned_m:.3} m \
         (user {:.3} m); first fit after {:?} s",
        body.fits,
        heights.len(),
        USER_SCALE * character_m,
        body.fitted_motion_secs
    );
    let changes = heights.windows(2).filter(|w| w[0] != w[1]).count();
    eprintln!("the body changed {changes} time(s) during the stream");
    assert!(body.fits >= 1, "{body:?}");
    assert!(
        (learned_m - USER_SCALE * character_m).abs() < 0.03,
        "learnt {learned_m} m for a {} m user",
        USER_SCALE * character_m
    );
    // Every frame came out (30 fps over the stream), the first ones on the character, the
    // last on the body learnt at the end.
    let expected = (stream_secs * 30.0) as usize;
    assert!(
        heights.len().abs_diff(expected) <= 2,
        "{} frames, {expected} expected",
        heights.len()
    );
    assert!((heights[0] - character_m).abs() < 1e-4, "{}", heights[0]);
    assert!(
        (heights[heights.len() - 1] - learned_m).abs() < 1e-4,
        "the last frame on the body learnt"
    );
}

#[test]
fn too_little_motion_keeps_the_character() {
    let stream: Vec<TrackerSample> = taller_user_stream()
        .into_iter()
        .filter(|s| s.time_secs < 5.0)
        .collect();
    let (status, heights) = serve(stream, f64::INFINITY, LiveCalibrationOptions::default());
    let body = status.body.expect("learning was on");
    assert_eq!(body.fits, 0);
    assert!(status.learned_calibration.is_none());
    let character_m = rest_height_m(&character::skeleton());
    assert!(heights.iter().all(|h| (h - character_m).abs() < 1e-4));
    assert!(body.motion_secs > 4.0 && body.motion_secs < 5.5, "{body:?}");
}
