//! `tracksuit-viewer [MOTION.bvh | LOG.csv | --vmc-in [ADDR:]PORT] [--screenshot PNG [--frames
//! N] [--hide-body] [--no-ghost]]`: the viewer (`tracksuit view` starts it). Without a file it
//! opens on the simulator with the embedded sample walk; with `--vmc-in` on live VMC trackers.

use std::path::PathBuf;
use std::process::ExitCode;

use tracksuit_live::{RoleMap, VmcSourceConfig, parse_vmc_in};
use tracksuit_viewer::{EngineWorker, ScreenshotPlan, SourceChoice, ViewerApp, prepare};

/// The parsed command line.
struct Args {
    source: SourceChoice,
    screenshot: Option<ScreenshotPlan>,
    /// Open with the latency plot shown.
    latency_plot: bool,
}

const USAGE: &str = "usage: tracksuit-viewer [MOTION.bvh | LOG.csv | --vmc-in [ADDR:]PORT [--tracker-map FILE] [--allow-from ADDR]] [--screenshot PNG [--frames N] [--hide-body] [--no-ghost]] [--latency-plot]";

fn parse_args() -> Result<Args, String> {
    let mut source = None;
    let mut screenshot: Option<PathBuf> = None;
    let mut frames = 60u64;
    let mut hide_body = false;
    let mut hide_ghost = false;
    let mut latency_plot = false;
    let mut vmc: Option<VmcSourceConfig> = None;
    let mut tracker_map: Option<PathBuf> = None;
    let mut allow_from = None;
    let mut args = std::env::args_os().skip(1);
    while let Some(arg) = args.next() {
        match arg.to_str() {
            Some("--screenshot") => screenshot = Some(args.next().ok_or(USAGE)?.into()),
            Some("--frames") => {
                let n = args.next().ok_or(USAGE)?;
                frames = n
                    .to_str()
                    .and_then(|s| s.parse().ok())
                    .filter(|n| (1..=100_000).contains(n))
                    .ok_or("--frames takes a number of frames, 1 to 100000")?;
            }
            Some("--hide-body") => hide_body = true,
            Some("--no-ghost") => hide_ghost = true,
            Some("--latency-plot") => latency_plot = true,
            Some("--vmc-in") => {
                let text = args.next().ok_or(USAGE)?;
                let bind = parse_vmc_in(&text.to_string_lossy())?;
                vmc = Some(VmcSourceConfig {
                    bind,
                    ..VmcSourceConfig::default()
                });
            }
            Some("--tracker-map") => tracker_map = Some(args.next().ok_or(USAGE)?.into()),
            Some("--allow-from") => {
                let text = args.next().ok_or(USAGE)?;
                let text = text.to_string_lossy();
                allow_from = Some(text.parse().map_err(|_| {
                    format!(
                        "--allow-from `{}`: not an IP address",
                        tracksuit_fs::escape::escaped(&text)
                    )
                })?);
            }
            Some("-h" | "--help") => return Err(USAGE.into()),
            Some(flag) if flag.starts_with('-') => {
                return Err(format!(
                    "unknown option {}\n{USAGE}",
                    tracksuit_fs::escape::escaped(flag)
                ));
            }
            _ if source.is_none() => source = Some(PathBuf::from(arg)),
            _ => return Err(USAGE.into()),
        }
    }
    let source = match (vmc, source) {
        (Some(_), Some(_)) => return Err(format!("a file or --vmc-in, not both\n{USAGE}")),
        (Some(mut config), None) => {
            if let Some(path) = tracker_map {
                config.roles = RoleMap::load(&path).map_err(|e| e.to_string())?;
            }
            config.allow_from = allow_from;
            SourceChoice::Vmc(config)
        }
        (None, Some(path)) => SourceChoice::File(path),
        (None, None) => SourceChoice::Sample,
    };
    Ok(Args {
        source,
        screenshot: screenshot.map(|path| ScreenshotPlan::new(path, frames, hide_body, hide_ghost)),
        latency_plot,
    })
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .init();
    let args = match parse_args() {
        Ok(a) => a,
        Err(message) => {
            eprintln!("{message}");
            return ExitCode::from(2);
        }
    };
    match run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: Args) -> anyhow::Result<()> {
    let (setup, engine, source) = prepare(args.source, tracksuit_viewer::app::viewer_config())?;
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1280.0, 720.0])
            .with_title("tracksuit"),
        depth_buffer: 24,
        ..eframe::NativeOptions::default()
    };
    eframe::run_native(
        "tracksuit",
        options,
        Box::new(move |cc| {
            let ctx = cc.egui_ctx.clone();
            let worker = EngineWorker::start(engine, source, setup.fit.clone(), move || {
                ctx.request_repaint()
            });
            let mut app = ViewerApp::new(cc, worker, setup, args.screenshot);
            app.state_mut().show_latency_plot = args.latency_plot;
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| anyhow::anyhow!("the window could not open: {e}"))
}
