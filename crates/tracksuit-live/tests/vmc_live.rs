//! VMC input through the engine thread to a sink, over real UDP sockets: hostile packets are
//! dropped and counted while the stream goes on; a tracker that stops is held, lost, and picked
//! up again; frames keep coming when every tracker stops; a sender faster than the engine meets
//! the bounded queue, and latency stays flat. The IK-only engine (no ONNX Runtime needed); waits
//! on the wall clock with generous limits.

use std::net::{SocketAddr, UdpSocket};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use glam::Vec3;
use rand::{Rng, SeedableRng, rngs::StdRng};
use rosc::{OscBundle, OscMessage, OscPacket, OscTime, OscType, encoder};
use tracksuit_engine::{Engine, EngineConfig, EngineFrame, TrackerStatus};
use tracksuit_live::unity::{pos_to_unity, rot_to_unity};
use tracksuit_live::{
    FrameSink, LiveError, LiveServer, LiveServerHandle, LiveStatus, VmcSource, VmcSourceConfig,
};
use tracksuit_math::character::TRACKED_JOINTS;
use tracksuit_math::{Pose, Skeleton, character, forward_kinematics};
use tracksuit_trackers::TrackerRole;

/// What a test sink saw: each frame's tracker states, and when it came.
type Seen = Arc<Mutex<Vec<([TrackerStatus; 6], Instant)>>>;

/// A sink that records what it gets, taking `delay` for each frame (a slow receiver).
struct RecordingSink {
    seen: Seen,
    delay: Duration,
}

impl FrameSink for RecordingSink {
    fn name(&self) -> &str {
        "test sink"
    }

    fn send(&mut self, frame: &EngineFrame, _skeleton: &Skeleton) -> Result<(), LiveError> {
        std::thread::sleep(self.delay);
        self.seen
            .lock()
            .unwrap()
            .push((frame.trackers, Instant::now()));
        Ok(())
    }
}

struct Rig {
    server: LiveServerHandle,
    to: SocketAddr,
    seen: Seen,
    socket: UdpSocket,
    /// The T-pose tracker poses, Unity's coordinates: (px, py, pz, qx, qy, qz, qw).
    poses: [[f32; 7]; 6],
}

fn start(sink_delay: Duration) -> Rig {
    start_with(sink_delay, false)
}

fn start_with(sink_delay: Duration, busy_wait: bool) -> Rig {
    let base = character::skeleton();
    let neutral = Pose::rest(base.len(), base.offsets_in_parent()[0]);
    let config = EngineConfig {
        hands: false,
        ..EngineConfig::default()
    };
    let engine = Engine::ik_only(neutral.clone(), &base, Default::default(), config).unwrap();
    let source = VmcSource::open(VmcSourceConfig {
        bind: "127.0.0.1:0".parse().unwrap(),
        ..VmcSourceConfig::default()
    })
    .unwrap();
    let to = source.local_addr();
    let seen = Seen::default();
    let sink = RecordingSink {
        seen: Arc::clone(&seen),
        delay: sink_delay,
    };
    let server = LiveServer::new(engine, Box::new(source), vec![Box::new(sink)], None)
        .with_busy_wait(busy_wait)
        .start()
        .unwrap();
    let fk = forward_kinematics(&base, &neutral);
    let poses = TRACKED_JOINTS.map(|joint| {
        let t = fk[base.index_of(joint).unwrap()];
        let (p, q) = (pos_to_unity(t.pos_world), rot_to_unity(t.rot_world));
        [p.x, p.y, p.z, q.x, q.y, q.z, q.w]
    });
    Rig {
        server,
        to,
        seen,
        socket: UdpSocket::bind("127.0.0.1:0").unwrap(),
        poses,
    }
}

fn message(address: &str, args: Vec<OscType>) -> OscPacket {
    OscPacket::Message(OscMessage {
        addr: address.into(),
        args,
    })
}

fn tracker_message(role: TrackerRole, pose: [f32; 7]) -> OscPacket {
    let mut args = vec![OscType::String(role.name().into())];
    args.extend(pose.map(OscType::Float));
    message("/VMC/Ext/Tra/Pos", args)
}

fn bundle(content: Vec<OscPacket>) -> Vec<u8> {
    encoder::encode(&OscPacket::Bundle(OscBundle {
        timetag: OscTime::from((0, 1)),
        content,
    }))
    .unwrap()
}

impl Rig {
    /// One bundle of the trackers in `roles`, the whole body moved by `shift` metres.
    fn bundle_of(&self, roles: &[TrackerRole], shift: Vec3) -> Vec<u8> {
        bundle(
            roles
                .iter()
                .map(|&role| {
                    let mut pose = self.poses[role.index()];
                    pose[0] += shift.x;
                    pose[2] += shift.z;
                    tracker_message(role, pose)
                })
                .collect(),
        )
    }

    /// Sends bundles of `roles` at `rate_hz` for `secs`, walking forward slowly.
    fn stream(&self, roles: &[TrackerRole], rate_hz: f64, secs: f64) -> u64 {
        let started = Instant::now();
        let mut sent = 0u64;
        while started.elapsed().as_secs_f64() < secs {
            let shift = Vec3::Z * (0.3 * started.elapsed().as_secs_f32());
            self.socket
                .send_to(&self.bundle_of(roles, shift), self.to)
                .unwrap();
            sent += 1;
            let next = Duration::from_secs_f64(sent as f64 / rate_hz);
            if let Some(wait) = next.checked_sub(started.elapsed()) {
                std::thread::sleep(wait);
            }
        }
        sent
    }

    fn statuses(&self) -> Vec<[TrackerStatus; 6]> {
        self.seen.lock().unwrap().iter().map(|(s, _)| *s).collect()
    }

    /// Waits for the status the server publishes once a second to count `packets`.
    fn status_after(&self, packets: u64) -> LiveStatus {
        let started = Instant::now();
        loop {
            let status = self.server.status();
            if status.source.packets >= packets || started.elapsed() > Duration::from_secs(10) {
                return status;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

#[test]
fn hostile_packets_are_dropped_by_reason_and_the_stream_goes_on() {
    let rig = start(Duration::ZERO);
    let all = TrackerRole::ALL;
    let good = rig.bundle_of(&all, Vec3::ZERO);
    let mut rng = StdRng::seed_from_u64(7);
    let mut nested = tracker_message(TrackerRole::Head, rig.poses[0]);
    for _ in 0..8 {
        nested = OscPacket::Bundle(OscBundle {
            timetag: OscTime::from((0, 1)),
            content: vec![nested],
        });
    }
    let mut nan = rig.poses[0];
    nan[1] = f32::NAN;
    let hostile: Vec<Vec<u8>> = vec![
        good[..good.len() / 2].to_vec(),
        (0..200).map(|_| rng.random()).collect(),
        vec![0u8; 40_000],
        encoder::encode(&nested).unwrap(),
        bundle(vec![tracker_message(TrackerRole::Head, nan)]),
        bundle(vec![message("/VMC/Ext/Tra/Pos", vec![OscType::Int(3)])]),
        bundle(vec![message("/VMC/Ext/Unknown", vec![])]),
        bundle(vec![tracker_message(TrackerRole::Head, rig.poses[0])])
            .into_iter()
            .map(|b| b ^ 0x5a)
            .collect(),
    ];
    let mut sent = 0;
    let started = Instant::now();
    while started.elapsed() < Duration::from_secs(2) {
        rig.socket.send_to(&good, rig.to).unwrap();
        rig.socket
            .send_to(&hostile[sent % hostile.len()], rig.to)
            .unwrap();
        sent += 1;
        std::thread::sleep(Duration::from_millis(11));
    }
    let status = rig.status_after(2 * sent as u64);
    let s = status.source;
    assert_eq!(s.packets, 2 * sent as u64, "{s:?}");
    let rounds = (sent / hostile.len()) as u64;
    assert!(s.malformed >= 3 * rounds, "{s:?}");
    assert!(s.oversized >= rounds && s.non_finite >= rounds, "{s:?}");
    assert!(
        s.wrong_arguments >= rounds && s.unknown_address >= rounds,
        "{s:?}"
    );
    assert_eq!(
        s.readings,
        6 * sent as u64,
        "only the good bundles' readings: {s:?}"
    );
    let statuses = rig.statuses();
    assert!(statuses.len() > 40, "{} frames", statuses.len());
    assert_eq!(*statuses.last().unwrap(), [TrackerStatus::Ok; 6]);
}

#[test]
fn a_tracker_that_stops_is_lost_and_picked_up_again_and_frames_flow_when_all_stop() {
    let rig = start(Duration::ZERO);
    let all = TrackerRole::ALL;
    let without_left_wrist: Vec<TrackerRole> = all
        .into_iter()
        .filter(|r| *r != TrackerRole::LeftWrist)
        .collect();
    rig.stream(&all, 90.0, 0.5);
    rig.stream(&without_left_wrist, 90.0, 1.2);
    rig.stream(&all, 90.0, 0.5);
    let frames_before_silence = rig.statuses().len();
    std::thread::sleep(Duration::from_millis(1500));
    let statuses = rig.statuses();
    let left: Vec<TrackerStatus> = statuses
        .iter()
        .map(|s| s[TrackerRole::LeftWrist.index()])
        .collect();
    let first = |state, from: usize| {
        left[from..]
            .iter()
            .position(|s| *s == state)
            .map(|i| i + from)
    };
    let ok = first(TrackerStatus::Ok, 0).expect("tracked at first");
    let held = first(TrackerStatus::Held, ok).expect("held when it stops");
    let lost = first(TrackerStatus::Lost, held).expect("lost after the hold time");
    let back = first(TrackerStatus::Ok, lost).expect("picked up again");
    assert!(back < frames_before_silence, "{left:?}");
    // Every tracker silent for 1.5 s: frames still came (30 a second), the trackers lost.
    let silent_frames = statuses.len() - frames_before_silence;
    assert!(
        (30..=60).contains(&silent_frames),
        "{silent_frames} frames in 1.5 s of silence"
    );
    assert_eq!(*statuses.last().unwrap(), [TrackerStatus::Lost; 6]);
    // Lost well after the other trackers went on.
    assert_eq!(statuses[lost][TrackerRole::Head.index()], TrackerStatus::Ok);
}

#[test]
fn a_sender_faster_than_the_engine_meets_the_bounded_queue_and_latency_stays_flat() {
    // A receiver that takes 20 ms a frame and a sender of 4000 bundles a second: while the
    // engine waits on the receiver, the queue keeps only the newest packets.
    let rig = start(Duration::from_millis(20));
    let sent = rig.stream(&TrackerRole::ALL, 4000.0, 4.0);
    let status = rig.status_after(sent);
    let s = status.source;
    assert_eq!(s.packets, sent);
    assert!(s.queue_full > 0, "the queue never filled: {s:?}");
    let seen = rig.seen.lock().unwrap().clone();
    assert!(seen.len() > 80, "{} frames in 4 s", seen.len());
    let latency = &status.latency_total;
    let p99 = latency.quantile_ms(0.99).unwrap();
    // Waiting on one receive (20 ms) plus the packets queued behind it; an unbounded queue
    // would fall seconds behind.
    assert!(p99 < 80.0, "p99 {p99} ms");
    assert!(status.latency_last_period.quantile_ms(0.99).unwrap() < 80.0);
}

#[test]
fn busy_waiting_serves_the_same_stream() {
    let rig = start_with(Duration::ZERO, true);
    let sent = rig.stream(&TrackerRole::ALL, 90.0, 1.0);
    let status = rig.status_after(sent);
    assert_eq!(status.source.packets, sent);
    assert_eq!(status.source.dropped(), 0);
    let statuses = rig.statuses();
    assert!(
        (20..=40).contains(&statuses.len()),
        "{} frames in 1 s",
        statuses.len()
    );
    assert_eq!(*statuses.last().unwrap(), [TrackerStatus::Ok; 6]);
}
