//! `tracksuit serve`: headless live reconstruction. Tracker readings in (VMC over OSC by
//! default, or a HID device through its profile, or a recorded log replayed), the character
//! out as VMC bones, a one-line status once a second, a clean stop on Ctrl-C with the recording
//! complete (docs/live.md).

use std::net::{IpAddr, SocketAddr};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use tracksuit_engine::{Calibration, Engine, EngineConfig, FitOptions, TrackerStatus};
use tracksuit_live::{
    DEFAULT_VMC_IN_PORT, DEFAULT_VMC_OUT, FrameSink, HidProfile, HidSource, LatencyHistogram,
    LiveBodyStatus, LiveCalibration, LiveCalibrationOptions, LiveServer, LiveStatus, LogReplay,
    Recorder, RoleMap, TrackerSource, VmcSink, VmcSource, VmcSourceConfig, parse_vmc_in,
};
use tracksuit_math::character;
use tracksuit_trackers::TrackerRole;

use crate::arg_bounds;
use crate::engine_setup::{engine_config, load_calibration, load_models};
use crate::interrupt;
use crate::output::{prepare_output, shown};
use crate::trunk_shape_args::TrunkShapeArgs;

/// Arguments of `tracksuit serve`.
#[derive(clap::Args)]
pub struct Args {
    /// VMC input: a port on this computer (127.0.0.1), or ADDRESS:PORT to listen on another
    /// address (anyone who can reach it can then drive the avatar: see --allow-from).
    #[arg(long, value_name = "[ADDR:]PORT", default_value_t = DEFAULT_VMC_IN_PORT.to_string())]
    vmc_in: String,
    /// Accept VMC packets from this address only.
    #[arg(long, value_name = "ADDR")]
    allow_from: Option<IpAddr>,
    /// Where the VMC bone output goes (a VMC receiver: VSeeFace, Warudo, VMC4B, EVMC4U).
    #[arg(long, value_name = "ADDR:PORT", default_value_t = DEFAULT_VMC_OUT)]
    vmc_out: SocketAddr,
    /// Send no VMC output (e.g. only record).
    #[arg(long)]
    no_vmc_out: bool,
    /// Tracker map (serials to roles: docs/live.md) for VMC serials that are not role names.
    #[arg(long, value_name = "FILE")]
    tracker_map: Option<PathBuf>,
    /// Assign roles from a T-pose once six trackers send (the highest is the head, the lowest
    /// two the ankles, ...), write the map to FILE and serve with it.
    #[arg(long, value_name = "FILE", conflicts_with = "tracker_map")]
    assign_trackers: Option<PathBuf>,
    /// Read a HID device described by this profile (docs/hid-profile.md) instead of VMC.
    #[arg(long, value_name = "PROFILE", conflicts_with = "replay")]
    hid: Option<PathBuf>,
    /// Replay a tracker log at its recorded timing instead of live input (ends at its end).
    #[arg(long, value_name = "LOG")]
    replay: Option<PathBuf>,
    /// Replay speed (2: twice as fast; 0: as fast as the engine takes it).
    #[arg(long, default_value_t = 1.0, requires = "replay", value_parser = arg_bounds::replay_speed)]
    speed: f64,
    /// Record every reading with its arrival time to this tracker log (complete on Ctrl-C).
    #[arg(long, value_name = "LOG")]
    record: Option<PathBuf>,
    /// Replace the recording, the --assign-trackers map or the --save-calibration file if it
    /// exists.
    #[arg(long)]
    force: bool,
    /// Calibration file (`tracksuit calibrate`): the user's proportions and tracker offsets.
    /// Without it the body is learnt from the motion while serving: fitted after the first
    /// 30 s, then again every 30 s on the last two minutes.
    #[arg(long, value_name = "FILE")]
    calibration: Option<PathBuf>,
    /// Don't learn the body from the motion: the character's proportions, trackers on its
    /// joints.
    #[arg(long, conflicts_with = "calibration")]
    no_calibrate: bool,
    /// Write the body learnt from the motion to this calibration file at the end (to serve
    /// with --calibration next time).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["calibration", "no_calibrate"])]
    save_calibration: Option<PathBuf>,
    /// The trunk shape a body learnt from the motion gets.
    #[command(flatten)]
    trunk: TrunkShapeArgs,
    /// Output delay in frames, 1..=10 (1: the least latency; more: smoother, more accurate).
    #[arg(long, default_value_t = 1, value_parser = arg_bounds::delay_frames)]
    delay: usize,
    /// No finger motion.
    #[arg(long)]
    no_hands: bool,
    /// No foot, wrist or reach IK.
    #[arg(long)]
    no_ik: bool,
    /// Leave the trunk and shoulders as the network posed them (by default the trunk bends so
    /// the avatar's head is where the head tracker is, and a shoulder reaches for a wrist
    /// tracker beyond the arm).
    #[arg(long)]
    no_reach_ik: bool,
    /// No tracker filter.
    #[arg(long)]
    no_filter: bool,
    /// Wait for packets by spinning (one core kept busy) instead of sleeping: lower and
    /// steadier latency on machines whose cores slow down when idle (docs/live.md, "Latency").
    #[arg(long)]
    busy_wait: bool,
    /// Stop after this many seconds (default: at Ctrl-C, or a replay's end).
    #[arg(long, value_name = "SECS", value_parser = arg_bounds::duration_secs)]
    duration: Option<f64>,
    /// No status line once a second.
    #[arg(long)]
    quiet: bool,
    /// Print the final counts as JSON on stdout.
    #[arg(long)]
    stats: bool,
    /// Body model.
    #[arg(long, default_value = "models/body_int8.onnx")]
    model: PathBuf,
    /// Hand model.
    #[arg(long, default_value = "models/hand.onnx")]
    hand_model: PathBuf,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode> {
    interrupt::install();
    if let Some(path) = &args.save_calibration {
        prepare_output(path, args.force)?;
    }
    let config = engine_settings(&args);
    let engine = engine(&args, &config)?;
    let learning = live_calibration(&args, &config)?;
    let source = source(&args)?;
    let sinks = sinks(&args, engine.skeleton())?;
    let recorder = match &args.record {
        Some(path) => {
            prepare_output(path, args.force)?;
            Some(Recorder::create(path).with_context(|| shown(path))?)
        }
        None => None,
    };
    let name = source.name().to_owned();
    let outputs: Vec<String> = sinks.iter().map(|s| s.name().to_owned()).collect();
    eprintln!(
        "serving: {name} -> {} (delay {} frames; Ctrl-C stops)",
        if outputs.is_empty() {
            "no output".into()
        } else {
            outputs.join(", ")
        },
        args.delay
    );
    let mut server =
        LiveServer::new(engine, source, sinks, recorder).with_busy_wait(args.busy_wait);
    if let Some(learning) = learning {
        eprintln!(
            "body: learnt from the motion (first fit after {:.0} s; --calibration FILE or \
             --no-calibrate to keep a body)",
            LiveCalibrationOptions::default().first_fit_secs()
        );
        server = server.with_live_calibration(learning);
    }
    let server = server.start()?;
    let started = Instant::now();
    let mut last = LiveStatus::default();
    let mut next_line = started + Duration::from_secs(1);
    while !interrupt::requested()
        && !server.is_finished()
        && args
            .duration
            .is_none_or(|d| started.elapsed().as_secs_f64() < d)
    {
        std::thread::sleep(Duration::from_millis(20));
        if Instant::now() >= next_line {
            next_line += Duration::from_secs(1);
            let status = server.status();
            if let Some(line) = body_fitted_line(&status, &last) {
                eprintln!("{line}");
            }
            if !args.quiet {
                eprintln!("{}", status_line(&status, &last));
            }
            last = status;
        }
    }
    let status = server.stop()?;
    if let Some(line) = body_fitted_line(&status, &last) {
        eprintln!("{line}");
    }
    eprintln!("{}", summary_line(&status, started.elapsed().as_secs_f64()));
    if let Some(path) = &args.record {
        eprintln!(
            "recorded {} readings to {}",
            status.recorded_rows,
            shown(path)
        );
    }
    if args.stats {
        println!("{}", stats_json(&status, started.elapsed().as_secs_f64()));
    }
    save_learned_body(&args, &status)
}

/// Writes the body learnt to `--save-calibration`; a failure (or nothing learnt) exits 1.
fn save_learned_body(args: &Args, status: &LiveStatus) -> Result<ExitCode> {
    let Some(path) = &args.save_calibration else {
        return Ok(ExitCode::SUCCESS);
    };
    let Some(calibration) = &status.learned_calibration else {
        eprintln!(
            "error: no body was learnt (the first fit needs {:.0} s of motion): {} not written",
            LiveCalibrationOptions::default().first_fit_secs(),
            shown(path)
        );
        return Ok(ExitCode::FAILURE);
    };
    calibration.save(path)?;
    eprintln!(
        "body learnt from the motion written to {} (serve with --calibration {} next time)",
        shown(path),
        shown(path)
    );
    Ok(ExitCode::SUCCESS)
}

/// The engine's settings (reach IK on: docs/live.md).
fn engine_settings(args: &Args) -> EngineConfig {
    EngineConfig {
        reach_ik: !args.no_ik && !args.no_reach_ik,
        ..engine_config(args.delay, !args.no_hands, !args.no_filter, !args.no_ik)
    }
}

/// The engine: the models, the calibration, the settings.
fn engine(args: &Args, config: &EngineConfig) -> Result<Engine> {
    let models = load_models(&args.model, &args.hand_model, !args.no_hands, 1)?;
    let calibration = load_calibration(args.calibration.as_deref())?;
    Ok(Engine::with_calibration(
        models,
        &character::skeleton(),
        calibration,
        config.clone(),
    )?)
}

/// Learning the body from the motion, unless a calibration file is given or
/// `--no-calibrate`: a second engine (the body model alone) fits it on a thread of its own.
fn live_calibration(args: &Args, config: &EngineConfig) -> Result<Option<LiveCalibration>> {
    if args.calibration.is_some() || args.no_calibrate {
        return Ok(None);
    }
    let fit = FitOptions {
        trunk: args.trunk.load()?,
        ..FitOptions::default()
    };
    let models = load_models(&args.model, &args.hand_model, false, 1)?;
    let fitter = Engine::with_calibration(
        models,
        &character::skeleton(),
        Calibration::default(),
        config.clone(),
    )?;
    let options = LiveCalibrationOptions {
        fit,
        ..LiveCalibrationOptions::default()
    };
    Ok(Some(LiveCalibration::start(fitter, options)?))
}

/// The tracker source the arguments name.
fn source(args: &Args) -> Result<Box<dyn TrackerSource>> {
    if let Some(log) = &args.replay {
        let speed = if args.speed == 0.0 {
            f64::INFINITY
        } else {
            args.speed
        };
        return Ok(Box::new(
            LogReplay::open(log, speed).with_context(|| shown(log))?,
        ));
    }
    if let Some(profile) = &args.hid {
        let profile = HidProfile::load(profile).with_context(|| shown(profile))?;
        return Ok(Box::new(HidSource::open(profile)?));
    }
    let roles = match &args.tracker_map {
        Some(path) => RoleMap::load(path)?,
        None => RoleMap::default(),
    };
    let source = VmcSource::open(VmcSourceConfig {
        bind: parse_vmc_in(&args.vmc_in).map_err(anyhow::Error::msg)?,
        allow_from: args.allow_from,
        roles,
        ..VmcSourceConfig::default()
    })?;
    if let Some(path) = &args.assign_trackers {
        prepare_output(path, args.force)?;
        assign_trackers(&source, path)?;
    }
    Ok(Box::new(source))
}

/// Waits for six trackers, counts down while the user holds a T-pose, assigns the roles and
/// writes the map.
fn assign_trackers(source: &VmcSource, path: &Path) -> Result<()> {
    eprintln!(
        "assign: waiting for six trackers on {} ...",
        source.local_addr()
    );
    loop {
        anyhow::ensure!(
            !interrupt::requested(),
            "interrupted before the trackers were assigned"
        );
        let fresh = source
            .seen_devices()
            .iter()
            .filter(|d| d.age_secs < 0.5)
            .count();
        if fresh >= TrackerRole::COUNT {
            break;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    for left in (1..=3).rev() {
        eprintln!("assign: stand in a T-pose, facing forward: {left} ...");
        std::thread::sleep(Duration::from_secs(1));
    }
    let roles = source
        .auto_assign()
        .map_err(|why| anyhow::anyhow!("assign: {why}"))?;
    for (serial, role) in roles.pairs() {
        eprintln!(
            "assign: {} -> {}",
            tracksuit_fs::escape::escaped(serial),
            role.name()
        );
    }
    roles.save(path)?;
    eprintln!(
        "assign: tracker map written to {} (pass it as --tracker-map next time)",
        shown(path)
    );
    Ok(())
}

/// The VMC output, unless turned off.
fn sinks(args: &Args, skeleton: &tracksuit_math::Skeleton) -> Result<Vec<Box<dyn FrameSink>>> {
    if args.no_vmc_out {
        return Ok(Vec::new());
    }
    Ok(vec![Box::new(VmcSink::open(args.vmc_out, skeleton)?)])
}

/// The status line: rates over the last second, drops, tracker states, latency.
fn status_line(status: &LiveStatus, last: &LiveStatus) -> String {
    let packets = status.source.packets.saturating_sub(last.source.packets);
    let frames = status.frames_out.saturating_sub(last.frames_out);
    let latency = &status.latency_last_period;
    let body = status
        .body
        .as_ref()
        .map_or(String::new(), |body| format!(" | {}", body_state(body)));
    format!(
        "in {packets} packets/s | out {frames} frames/s | dropped {} | {} | latency p50 {} ms p99 {} ms{body}",
        status.source.dropped(),
        tracker_states(&status.trackers),
        quantile_text(latency, 0.5),
        quantile_text(latency, 0.99),
    )
}

/// A latency quantile in milliseconds for a line, `-` before any frame.
fn quantile_text(latency: &LatencyHistogram, q: f64) -> String {
    latency
        .quantile_ms(q)
        .map_or("-".to_owned(), |v| format!("{v:.2}"))
}

/// `body learning 12/30 s`, `body fitting`, `body 1.74 m`, `body 1.74 m, refitting`.
fn body_state(body: &LiveBodyStatus) -> String {
    match (body.height_m, body.fitting) {
        (Some(height_m), false) => format!("body {height_m:.2} m"),
        (Some(height_m), true) => format!("body {height_m:.2} m, refitting"),
        (None, true) => "body fitting".to_owned(),
        (None, false) => format!(
            "body learning {:.0}/{:.0} s",
            body.motion_secs.min(body.first_fit_secs),
            body.first_fit_secs
        ),
    }
}

/// A line when a fit finished (or failed) since `last`.
fn body_fitted_line(status: &LiveStatus, last: &LiveStatus) -> Option<String> {
    let body = status.body.as_ref()?;
    let before = last.body.as_ref();
    if body.fits > before.map_or(0, |b| b.fits) {
        let warnings = match body.warnings.first() {
            Some(first) => format!(", {} warning(s): {first}", body.warnings.len()),
            None => String::new(),
        };
        return Some(format!(
            "body fitted from the last {:.0} s of motion: height {:.2} m, fit residual {:.1} cm RMS{warnings}",
            body.fitted_motion_secs.unwrap_or(f32::NAN),
            body.height_m.unwrap_or(f32::NAN),
            body.residual_cm.unwrap_or(f32::NAN),
        ));
    }
    let failed = body.last_error.as_ref()?;
    (before.and_then(|b| b.last_error.as_ref()) != Some(failed))
        .then(|| format!("body not fitted this time ({failed}): the body stays as it was"))
}

/// `head ok pelvis held ...`.
fn tracker_states(states: &[TrackerStatus; TrackerRole::COUNT]) -> String {
    TrackerRole::ALL
        .iter()
        .zip(states)
        .map(|(role, state)| {
            let state = match state {
                TrackerStatus::Ok => "ok",
                TrackerStatus::Held => "held",
                TrackerStatus::Lost => "lost",
            };
            format!("{} {state}", role.name())
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The line printed at the end.
fn summary_line(status: &LiveStatus, secs: f64) -> String {
    let latency = &status.latency_total;
    format!(
        "stopped after {secs:.1} s: {} packets in ({} readings), {} frames out, {} dropped, \
         latency p50 {} ms p99 {} ms",
        status.source.packets,
        status.source.readings,
        status.frames_out,
        status.source.dropped(),
        quantile_text(latency, 0.5),
        quantile_text(latency, 0.99)
    )
}

/// The final counts as JSON.
fn stats_json(status: &LiveStatus, secs: f64) -> serde_json::Value {
    let s = &status.source;
    serde_json::json!({
        "seconds": secs,
        "packets": s.packets,
        "readings": s.readings,
        "dropped": s.dropped(),
        "malformed": s.malformed,
        "oversized": s.oversized,
        "unknown_address": s.unknown_address,
        "wrong_arguments": s.wrong_arguments,
        "non_finite": s.non_finite,
        "unmapped": s.unmapped,
        "not_allowed": s.not_allowed,
        "queue_full": s.queue_full,
        "frames_out": status.frames_out,
        "sink_errors": status.sink_errors,
        "recorded_rows": status.recorded_rows,
        "latency_frames": status.latency_total.len(),
        "latency_p50_ms": status.latency_total.quantile_ms(0.5),
        "latency_p99_ms": status.latency_total.quantile_ms(0.99),
        "latency_max_ms": status.latency_total.max_ms(),
        "engine_frame_p50_ms": status.engine_frame_total.quantile_ms(0.5),
        "engine_frame_p99_ms": status.engine_frame_total.quantile_ms(0.99),
        "trackers": tracker_states(&status.trackers),
        "body_fits": status.body.as_ref().map(|b| b.fits),
        "body_height_m": status.body.as_ref().and_then(|b| b.height_m),
    })
}
