//! `tracksuit-viewer [MOTION.bvh | LOG.csv] [--screenshot PNG [--frames N] [--hide-body]
//! [--no-ghost]]`: the viewer (`tracksuit view` starts it). Without a file it opens on the
//! simulator with the embedded sample walk.

use std::path::PathBuf;
use std::process::ExitCode;

use tracksuit_viewer::{EngineWorker, ScreenshotPlan, ViewerApp, prepare};

/// The parsed command line.
struct Args {
    source: Option<PathBuf>,
    screenshot: Option<ScreenshotPlan>,
    /// Open with the latency plot shown.
    latency_plot: bool,
}

const USAGE: &str = "usage: tracksuit-viewer [MOTION.bvh | LOG.csv] [--screenshot PNG [--frames N] [--hide-body] [--no-ghost]] [--latency-plot]";

fn parse_args() -> Result<Args, String> {
    let mut source = None;
    let mut screenshot: Option<PathBuf> = None;
    let mut frames = 60u64;
    let mut hide_body = false;
    let mut hide_ghost = false;
    let mut latency_plot = false;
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
    let (setup, engine, source) = prepare(
        args.source.as_deref(),
        tracksuit_viewer::app::viewer_config(),
    )?;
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
