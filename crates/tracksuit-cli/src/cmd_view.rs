//! `tracksuit view [MOTION.bvh | LOG.csv | --vmc-in [ADDR:]PORT]`: starts the desktop viewer,
//! the `tracksuit-viewer` binary built beside this one (`cargo build --release -p
//! tracksuit-viewer`; `./tracksuit view` builds it), so this CLI itself needs no egui, wgpu or
//! display.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use anyhow::{Context, Result, bail};

use crate::output::shown;

/// Arguments of `tracksuit view`.
#[derive(clap::Args)]
pub struct Args {
    /// A BVH motion clip to simulate trackers from, or a tracker log to replay (default: the
    /// embedded sample walk, simulated).
    motion: Option<PathBuf>,
    /// Save a screenshot of the window after --frames frames and close (PNG, with a JSON of
    /// where the tracked joints landed beside it).
    #[arg(long)]
    screenshot: Option<PathBuf>,
    /// Live VMC trackers instead of a file: a port on this computer, or ADDRESS:PORT
    /// (docs/live.md).
    #[arg(long, value_name = "[ADDR:]PORT", conflicts_with = "motion")]
    vmc_in: Option<String>,
    /// Tracker map for VMC serials that are not role names (docs/live.md).
    #[arg(long, value_name = "FILE", requires = "vmc_in")]
    tracker_map: Option<PathBuf>,
    /// Accept VMC packets from this address only.
    #[arg(long, value_name = "ADDR", requires = "vmc_in")]
    allow_from: Option<std::net::IpAddr>,
    /// Frames to draw before the screenshot.
    #[arg(long, default_value_t = 60, requires = "screenshot")]
    frames: u64,
}

/// The viewer binary beside the running one.
fn viewer_binary() -> Result<PathBuf> {
    let me = std::env::current_exe().context("cannot find this program's own path")?;
    let viewer = me.with_file_name(format!("tracksuit-viewer{}", std::env::consts::EXE_SUFFIX));
    if !viewer.is_file() {
        bail!(
            "the viewer is not built: {} is missing (build it with `cargo build --release -p tracksuit-viewer`, or run `./tracksuit view`, which does)",
            shown(&viewer)
        );
    }
    Ok(viewer)
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode> {
    if let Some(motion) = &args.motion {
        anyhow::ensure!(motion.exists(), "{} does not exist", shown(motion));
    }
    let viewer = viewer_binary()?;
    let mut command = Command::new(&viewer);
    if let Some(motion) = &args.motion {
        command.arg(motion);
    }
    if let Some(vmc_in) = &args.vmc_in {
        command.arg("--vmc-in").arg(vmc_in);
    }
    if let Some(map) = &args.tracker_map {
        command.arg("--tracker-map").arg(map);
    }
    if let Some(allowed) = &args.allow_from {
        command.arg("--allow-from").arg(allowed.to_string());
    }
    if let Some(png) = &args.screenshot {
        command
            .arg("--screenshot")
            .arg(png)
            .arg("--frames")
            .arg(args.frames.to_string());
    }
    let status = command
        .status()
        .with_context(|| format!("cannot start {}", shown(Path::new(&viewer))))?;
    Ok(match status.code() {
        Some(0) => ExitCode::SUCCESS,
        Some(code) => ExitCode::from(u8::try_from(code).unwrap_or(1)),
        None => ExitCode::FAILURE,
    })
}
