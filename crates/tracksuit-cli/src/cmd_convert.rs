//! `tracksuit convert INPUT -o OUTPUT`: tracker logs to character animation (glTF or BVH), one
//! file or a folder of them in parallel, with a progress bar and a summary.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use tracksuit_convert::{AutoCalibration, ConvertError, Converter, SampleOptions};
use tracksuit_engine::{Engine, FitOptions};
use tracksuit_export::OutputFormat;
use tracksuit_fs::check_output_target;
use tracksuit_math::character;
use tracksuit_trackers::ReadMode;

use crate::arg_bounds::{self, capped_threads, cores};
use crate::convert_summary::{Outcome, Skipped, Summary, Task};
use crate::engine_setup::{engine_config, load_calibration, load_models};
use crate::output::shown;
use crate::trunk_shape_args::TrunkShapeArgs;
use crate::{error_message, interrupt};

/// Arguments of `tracksuit convert`.
#[derive(clap::Args)]
pub struct Args {
    /// A tracker log (docs/tracker-log.md), or a folder: every `.csv` in it and below.
    input: PathBuf,
    /// The animation to write: `.glb`, `.gltf` or `.bvh` (by extension); a folder when INPUT
    /// is one (the logs' relative paths are kept, with the extension of --format).
    #[arg(short, long)]
    output: PathBuf,
    /// Output delay in frames, 1..=10. Offline, latency costs nothing: 5 sees four frames
    /// ahead and was the most accurate (models/README.md).
    #[arg(long, default_value_t = 5, value_parser = arg_bounds::delay_frames)]
    delay: usize,
    /// Output frame rate, 1..=1000 (the engine runs the models at 30 fps; other rates are
    /// interpolated).
    #[arg(long, default_value_t = 30.0, value_parser = arg_bounds::fps)]
    fps: f64,
    /// Leave the limbs as the network put them (no foot or wrist IK).
    #[arg(long)]
    no_ik: bool,
    /// No finger motion (the hand model is not run; fingers stay in the rest pose).
    #[arg(long)]
    no_hands: bool,
    /// Skip the One Euro smoothing of the trackers.
    #[arg(long)]
    no_filter: bool,
    /// Calibration file (`tracksuit calibrate`, docs/engine.md): the user's proportions and
    /// tracker offsets. Without it each log calibrates itself from its first minutes.
    #[arg(long)]
    calibration: Option<PathBuf>,
    /// Don't calibrate from the log: pose the character as it is, trackers on its joints.
    #[arg(long, conflicts_with = "calibration")]
    no_calibrate: bool,
    /// The trunk shape a log's calibration gives the body.
    #[command(flatten)]
    trunk: TrunkShapeArgs,
    /// Write the animation on the character's own proportions (for retargeting onto a fixed
    /// avatar): the engine still poses the user's body; the local rotations are written on the
    /// character's skeleton, the root's translation scaled by the ratio of the hip heights.
    #[arg(long)]
    character_proportions: bool,
    /// File type of folder output.
    #[arg(long, value_enum, default_value_t = FormatArg::Glb)]
    format: FormatArg,
    /// Replace outputs that exist (otherwise they are skipped, or an error for one file).
    #[arg(long)]
    force: bool,
    /// Skip malformed, implausible and out-of-order rows (reported) instead of failing the file
    /// at the first one.
    #[arg(long)]
    lenient: bool,
    /// Files converted at once (default: one per core; capped at twice the cores).
    #[arg(long, value_parser = arg_bounds::thread_count)]
    jobs: Option<usize>,
    /// ONNX Runtime threads per file (default: the cores left over by --jobs; capped at twice
    /// the cores).
    #[arg(long, value_parser = arg_bounds::thread_count)]
    threads: Option<usize>,
    /// Body model.
    #[arg(long, default_value = "models/body_int8.onnx")]
    model: PathBuf,
    /// Hand model.
    #[arg(long, default_value = "models/hand.onnx")]
    hand_model: PathBuf,
    /// Print throughput as JSON at the end (model frames per second, end to end).
    #[arg(long)]
    stats: bool,
}

/// Output file types.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum FormatArg {
    Glb,
    Gltf,
    Bvh,
}

impl FormatArg {
    fn format(self) -> OutputFormat {
        match self {
            FormatArg::Glb => OutputFormat::Glb,
            FormatArg::Gltf => OutputFormat::Gltf,
            FormatArg::Bvh => OutputFormat::Bvh,
        }
    }
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode> {
    anyhow::ensure!(args.input.exists(), "{} does not exist", shown(&args.input));
    interrupt::install();
    let (tasks, skipped) = plan(&args)?;
    let single = !args.input.is_dir();
    if single && let Some((task, _)) = skipped.first() {
        bail!("{} exists; pass --force to replace it", shown(&task.output));
    }
    let workers = Workers::for_tasks(&args, tasks.len());
    let started = Instant::now();
    let (outcomes, load_secs) = if tasks.is_empty() {
        (Vec::new(), 0.0)
    } else {
        convert_all(&args, &tasks, workers)?
    };
    let summary = Summary::of(
        &tasks,
        &outcomes,
        &skipped,
        started.elapsed().as_secs_f64(),
        load_secs,
    );
    let base = character::skeleton();
    summary.print(single, args.fps, args.delay, args.stats.then_some(&base));
    if args.stats {
        println!(
            "{}",
            serde_json::to_string(&summary.stats_json(workers.jobs, workers.threads))?
        );
    }
    Ok(summary.exit_code())
}

/// Files converted at once, and ONNX Runtime threads for each.
#[derive(Debug, Clone, Copy)]
struct Workers {
    jobs: usize,
    threads: usize,
}

impl Workers {
    /// From `--jobs` and `--threads` (capped, with a message) for `tasks` files.
    fn for_tasks(args: &Args, tasks: usize) -> Self {
        let jobs = args
            .jobs
            .map_or_else(cores, |n| capped_threads("jobs", n))
            .min(tasks)
            .max(1);
        let threads = args
            .threads
            .map_or_else(|| (cores() / jobs).max(1), |n| capped_threads("threads", n));
        Self { jobs, threads }
    }
}

/// The tasks to run and those skipped because their output exists (with the reason).
fn plan(args: &Args) -> Result<(Vec<Task>, Vec<Skipped>)> {
    let pairs = if args.input.is_dir() {
        let format = args.format.format();
        let output_is_folder =
            args.output.is_dir() || std::fs::symlink_metadata(&args.output).is_err();
        anyhow::ensure!(
            output_is_folder,
            "{} is not a folder; a folder of logs needs an output folder",
            shown(&args.output)
        );
        let logs = log_files(&args.input)?;
        anyhow::ensure!(
            !logs.is_empty(),
            "no tracker logs (*.csv) in {} or below",
            shown(&args.input)
        );
        logs.into_iter()
            .map(|input| {
                let relative = input
                    .strip_prefix(&args.input)
                    .unwrap_or(&input)
                    .with_extension(format.extension());
                (input, args.output.join(relative), format)
            })
            .collect()
    } else if args.output.is_dir() {
        let format = args.format.format();
        let name = Path::new(args.input.file_name().unwrap_or_default())
            .with_extension(format.extension());
        vec![(args.input.clone(), args.output.join(name), format)]
    } else {
        let format = OutputFormat::from_path(&args.output).with_context(|| {
            format!(
                "{}: the output must end in .glb, .gltf or .bvh",
                shown(&args.output)
            )
        })?;
        vec![(args.input.clone(), args.output.clone(), format)]
    };
    let single = !args.input.is_dir();
    let mut tasks = Vec::new();
    let mut skipped = Vec::new();
    for (input, output, format) in pairs {
        let bytes = std::fs::metadata(&input).map(|m| m.len()).unwrap_or(0);
        // A device, pipe or folder in the way fails the file (here at once for a single file,
        // else in run_task); AtomicFile checks again when it starts and when it commits.
        let exists = match check_output_target(&output) {
            Ok(target) => target.exists(),
            Err(e) if single => return Err(e.into()),
            Err(_) => false,
        };
        let task = Task {
            input,
            output,
            format,
            bytes,
        };
        if exists && !args.force {
            skipped.push((task, "the output exists (--force replaces it)".to_string()));
        } else {
            tasks.push(task);
        }
    }
    Ok((tasks, skipped))
}

/// Every `.csv` regular file in `dir` and below (a link to one included), sorted. Links to
/// folders are not followed, as `find` does not, so a link loop cannot be walked; they are
/// counted in a note.
pub fn log_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let mut folders = vec![dir.to_path_buf()];
    let mut linked_folders = 0usize;
    while let Some(folder) = folders.pop() {
        let listing_error = || format!("cannot list {}", shown(&folder));
        for entry in std::fs::read_dir(&folder).with_context(listing_error)? {
            let entry = entry.with_context(listing_error)?;
            let path = entry.path();
            let kind = entry.file_type().with_context(listing_error)?;
            let is_csv = path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
            if kind.is_dir() {
                folders.push(path);
            } else if kind.is_symlink() && path.is_dir() {
                linked_folders += 1;
            } else if is_csv && path.is_file() {
                files.push(path);
            }
        }
    }
    if linked_folders > 0 {
        eprintln!(
            "note: {linked_folders} symbolic link(s) to folders not followed under {}",
            shown(dir)
        );
    }
    files.sort();
    Ok(files)
}

/// One converter per worker: its own engine and model sessions.
fn converter(args: &Args, threads: usize) -> Result<Converter> {
    let models = load_models(&args.model, &args.hand_model, !args.no_hands, threads)?;
    let config = engine_config(args.delay, !args.no_hands, !args.no_filter, !args.no_ik);
    let calibration = load_calibration(args.calibration.as_deref())?;
    let engine = Engine::with_calibration(models, &character::skeleton(), calibration, config)?;
    let mut converter = Converter::new(engine, args.fps, read_mode(args));
    converter.set_character_proportions(args.character_proportions);
    Ok(converter)
}

/// The per-log calibration step, unless a file is given or `--no-calibrate`.
fn auto_calibration(args: &Args) -> Result<Option<AutoCalibration>> {
    if args.calibration.is_some() || args.no_calibrate {
        return Ok(None);
    }
    Ok(Some(AutoCalibration {
        sample: SampleOptions {
            mode: read_mode(args),
            ..SampleOptions::default()
        },
        fit: FitOptions {
            trunk: args.trunk.load()?,
            ..FitOptions::default()
        },
    }))
}

fn read_mode(args: &Args) -> ReadMode {
    if args.lenient {
        ReadMode::Lenient
    } else {
        ReadMode::Strict
    }
}

/// Every task's outcome, and the seconds spent loading the models.
fn convert_all(args: &Args, tasks: &[Task], workers: Workers) -> Result<(Vec<Outcome>, f64)> {
    let auto = auto_calibration(args)?;
    let loading = Instant::now();
    let Workers { jobs, threads } = workers;
    let converters: Vec<Mutex<Converter>> = (0..jobs)
        .map(|_| converter(args, threads).map(Mutex::new))
        .collect::<Result<_>>()?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .context("cannot start the worker threads")?;
    let load_secs = loading.elapsed().as_secs_f64();
    let progress = progress_bar(tasks.iter().map(|t| t.bytes).sum());
    let counts = Mutex::new((0usize, 0u64));
    let started = Instant::now();
    let outcomes = pool.install(|| {
        tasks
            .par_iter()
            .map(|task| {
                let worker = rayon::current_thread_index().unwrap_or(0) % jobs;
                let outcome = match converters[worker].lock() {
                    Ok(mut converter) => run_task(&mut converter, task, auto.as_ref(), &progress),
                    Err(_) => Outcome::Failed("a worker failed earlier".into()),
                };
                if let (Outcome::Converted(report, _), Ok(mut counts)) = (&outcome, counts.lock()) {
                    counts.0 += 1;
                    counts.1 += report.model_frames;
                    let rate = counts.1 as f64 / started.elapsed().as_secs_f64().max(1e-9);
                    progress.set_message(format!(
                        "{}/{} files, {} frames, {rate:.0} frames/s",
                        counts.0,
                        tasks.len(),
                        counts.1
                    ));
                }
                outcome
            })
            .collect()
    });
    progress.finish_and_clear();
    Ok((outcomes, load_secs))
}

/// Converts one log, calibrating the body from it first with `auto`.
fn run_task(
    converter: &mut Converter,
    task: &Task,
    auto: Option<&AutoCalibration>,
    progress: &ProgressBar,
) -> Outcome {
    if interrupt::requested() {
        return Outcome::Interrupted;
    }
    if let Err(e) = check_output_target(&task.output) {
        return Outcome::Failed(error_message(&e.into()));
    }
    if let Some(dir) = task.output.parent().filter(|d| !d.as_os_str().is_empty())
        && let Err(e) = std::fs::create_dir_all(dir)
    {
        return Outcome::Failed(format!("cannot create {}: {e}", shown(dir)));
    }
    let estimate = match auto.map(|a| a.calibrate(converter, &task.input, &interrupt::requested)) {
        None => None,
        Some(Ok(estimate)) => Some(estimate),
        Some(Err(ConvertError::Interrupted)) => return Outcome::Interrupted,
        Some(Err(e)) => return Outcome::Failed(error_message(&e.into())),
    };
    match converter.convert(
        &task.input,
        &task.output,
        task.format,
        &|bytes| progress.inc(bytes),
        &interrupt::requested,
    ) {
        Ok(report) => Outcome::Converted(report, estimate),
        Err(ConvertError::Interrupted) => Outcome::Interrupted,
        Err(e) => Outcome::Failed(error_message(&e.into())),
    }
}

fn progress_bar(total_bytes: u64) -> ProgressBar {
    let bar = ProgressBar::new(total_bytes);
    let style = ProgressStyle::with_template(
        "{spinner} [{elapsed_precise}] {wide_bar} {percent:>3}% {msg}, {eta} left",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    bar
}
