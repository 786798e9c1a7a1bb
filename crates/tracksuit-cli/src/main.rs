//! `tracksuit`: full-body motion from six trackers. This binary is a thin layer over the
//! library crates; each subcommand lives in its own module.

mod arg_bounds;
mod cmd_bench;
mod cmd_calibrate;
mod cmd_compare;
mod cmd_convert;
mod cmd_dataset;
mod cmd_devices;
mod cmd_doctor;
mod cmd_eval;
mod cmd_eval_hands;
mod cmd_info;
mod cmd_retarget;
mod cmd_run_model;
mod cmd_serve;
mod cmd_trackers;
mod cmd_view;
mod convert_summary;
mod engine_setup;
mod interrupt;
mod noise_args;
mod output;
mod report_svg;
mod trunk_shape_args;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// tracksuit: full-body motion (fingers included) from six 6-DoF trackers.
#[derive(Parser)]
#[command(name = "tracksuit", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Convert tracker logs (one file or a folder) to character animation: glTF (.glb/.gltf) or BVH.
    Convert(cmd_convert::Args),
    /// Make a calibration file (the user's proportions and tracker offsets) from a tracker log.
    Calibrate(cmd_calibrate::Args),
    /// Write a tracker log (docs/tracker-log.md) of the six virtual trackers of a motion.
    Trackers(cmd_trackers::Args),
    /// Build the training dataset (docs/dataset.md) from folders of BVH motion.
    Dataset(cmd_dataset::Args),
    /// Retarget a BVH of a known rig (Bandai Namco, Mixamo) onto the tracksuit character.
    Retarget(cmd_retarget::Args),
    /// Describe a BVH motion or a tracker log.
    Info(cmd_info::Args),
    /// Report what tracksuit found: ONNX Runtime, the models, their versions.
    Doctor(cmd_doctor::Args),
    /// Time the engine per stage and per frame (p50/p99 microseconds, JSON).
    Bench(cmd_bench::Args),
    /// Run a model on rows from a .npy file and write its output as .npy (parity checks).
    RunModel(cmd_run_model::Args),
    /// Evaluate the engine (IK only, the model, the model with IK) on virtual tracker streams of a motion folder, per body condition and delay.
    Eval(cmd_eval::Args),
    /// Evaluate the hand model against the mean-pose and flat-hand baselines.
    EvalHands(cmd_eval_hands::Args),
    /// Score one animation against another on the character's body joints (MPJPE, rotations, time shift).
    Compare(cmd_compare::Args),
    /// Live reconstruction: trackers in over VMC (or HID, or a replayed log), the character out over VMC.
    Serve(cmd_serve::Args),
    /// List the HID devices this computer shows (for a HID profile: docs/hid-profile.md).
    Devices(cmd_devices::Args),
    /// Open the desktop viewer: the character reconstructed live from simulated, replayed or live VMC trackers, the delay slider.
    View(cmd_view::Args),
}

/// Lets a closed pipe (`tracksuit ... | head`) end the process quietly, as other command-line
/// tools do, instead of a panic in `println!`.
fn default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of SIGPIPE before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    default_sigpipe();
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "warn".into()),
        )
        .with_writer(std::io::stderr)
        .init();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(error) => return usage_error(&error),
    };
    let result = match cli.command {
        Command::Convert(args) => cmd_convert::run(args),
        Command::Calibrate(args) => cmd_calibrate::run(args),
        Command::Trackers(args) => cmd_trackers::run(args),
        Command::Dataset(args) => cmd_dataset::run(args),
        Command::Retarget(args) => cmd_retarget::run(args),
        Command::Info(args) => cmd_info::run(args),
        Command::Doctor(args) => cmd_doctor::run(args),
        Command::RunModel(args) => cmd_run_model::run(args),
        Command::Bench(args) => cmd_bench::run(args),
        Command::Eval(args) => cmd_eval::run(args),
        Command::EvalHands(args) => cmd_eval_hands::run(args),
        Command::Compare(args) => cmd_compare::run(args),
        Command::View(args) => cmd_view::run(args),
        Command::Serve(args) => cmd_serve::run(args),
        Command::Devices(args) => cmd_devices::run(args),
    };
    match result {
        Ok(code) => code,
        Err(error) => {
            eprintln!("error: {}", error_message(&error));
            ExitCode::FAILURE
        }
    }
}

/// Prints clap's message (help and version on stdout as they are; errors on stderr with the
/// arguments they quote escaped, as every message quoting input) and returns its exit status
/// (2 for a usage error, 0 for help).
fn usage_error(error: &clap::Error) -> ExitCode {
    let code = ExitCode::from(u8::try_from(error.exit_code()).unwrap_or(2));
    if !error.use_stderr() {
        let _ = error.print();
        return code;
    }
    let text = error.render().to_string();
    let lines: Vec<String> = text.lines().map(tracksuit_fs::escape::escaped).collect();
    eprintln!("{}", lines.join("\n"));
    code
}

/// The error and its causes, leaving out causes the message already quotes, with every
/// control character escaped (a cause may quote a hostile file; escaping twice changes
/// nothing, so causes that escaped their own quotes are fine). Line breaks between lines of a
/// message are kept.
pub(crate) fn error_message(error: &anyhow::Error) -> String {
    let mut message = String::new();
    for cause in error.chain() {
        let text: Vec<String> = cause
            .to_string()
            .lines()
            .map(tracksuit_fs::escape::escaped)
            .collect();
        let text = text.join("\n");
        if !message.contains(&text) {
            if !message.is_empty() {
                message.push_str(": ");
            }
            message.push_str(&text);
        }
    }
    message
}
