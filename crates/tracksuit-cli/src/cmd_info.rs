//! `tracksuit info FILE`: what a BVH motion or a tracker log holds.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Result;

use tracksuit_mocap::SourceRig;
use tracksuit_trackers::{ReadMode, TrackerLogReader};

/// Arguments of `tracksuit info`.
#[derive(clap::Args)]
pub struct Args {
    /// A `.bvh` motion or a `.csv` tracker log.
    file: PathBuf,
    /// For tracker logs: skip and count malformed rows instead of stopping at the first.
    #[arg(long)]
    lenient: bool,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode> {
    let is_bvh = args.file.extension().is_some_and(|e| e.eq_ignore_ascii_case("bvh"));
    if is_bvh { bvh_info(&args.file) } else { log_info(&args.file, args.lenient) }
}

fn bvh_info(path: &Path) -> Result<ExitCode> {
    let bvh = tracksuit_bvh::read_file(path)?;
    let rig = SourceRig::detect(&bvh).map_or("unknown (not retargetable)", |r| r.kind.name());
    println!("{}", path.display());
    println!("  rig:      {rig}");
    println!("  joints:   {} ({} channels)", bvh.joints.len(), bvh.channel_count());
    println!("  frames:   {} at {:.3} fps ({:.2} s)", bvh.frame_count, 1.0 / bvh.frame_time_secs, bvh.duration_secs());
    Ok(ExitCode::SUCCESS)
}

fn log_info(path: &Path, lenient: bool) -> Result<ExitCode> {
    let mode = if lenient { ReadMode::Lenient } else { ReadMode::Strict };
    let mut reader = TrackerLogReader::open(path, mode)?;
    let mut per_role: BTreeMap<&'static str, u64> = BTreeMap::new();
    let (mut first, mut last) = (f64::INFINITY, f64::NEG_INFINITY);
    for sample in reader.by_ref() {
        let sample = sample?;
        *per_role.entry(sample.role.name()).or_default() += 1;
        first = first.min(sample.time_secs);
        last = last.max(sample.time_secs);
    }
    let span = (last - first).max(0.0);
    println!("{}", path.display());
    for (role, count) in &per_role {
        let rate = if span > 0.0 { (*count as f64 - 1.0) / span } else { 0.0 };
        println!("  {role:12} {count} readings (~{rate:.1} Hz)");
    }
    println!("  time:      {first:.3} .. {last:.3} s");
    if let Some(summary) = reader.skip_summary() {
        println!("  skipped:   {summary}");
    }
    Ok(ExitCode::SUCCESS)
}
