//! `tracksuit info FILE`: what a BVH motion or a tracker log holds.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Result, bail};

use tracksuit_mocap::SourceRig;
use tracksuit_trackers::{ReadMode, TrackerLogReader};

use crate::output::shown;

/// Arguments of `tracksuit info`.
#[derive(clap::Args)]
pub struct Args {
    /// A `.bvh` motion or a `.csv` tracker log.
    file: PathBuf,
    /// For tracker logs: skip and count malformed, implausible and out-of-order rows instead of
    /// stopping at the first.
    #[arg(long)]
    lenient: bool,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode> {
    let is_bvh = args
        .file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("bvh"));
    if is_bvh {
        bvh_info(&args.file)
    } else {
        log_info(&args.file, args.lenient)
    }
}

fn bvh_info(path: &Path) -> Result<ExitCode> {
    let bvh = tracksuit_bvh::read_file(path)?;
    let rig = SourceRig::detect(&bvh).map_or("unknown (not retargetable)", |r| r.kind.name());
    println!("{}", shown(path));
    println!("  rig:      {rig}");
    println!(
        "  joints:   {} ({} channels)",
        bvh.joints.len(),
        bvh.channel_count()
    );
    println!(
        "  frames:   {} at {} fps ({} s)",
        bvh.frame_count,
        number(1.0 / f64::from(bvh.frame_time_secs), 3),
        number(f64::from(bvh.duration_secs()), 2)
    );
    Ok(ExitCode::SUCCESS)
}

/// `value` with `decimals` digits after the point, or in scientific notation when it is huge
/// or tiny, so a wild timestamp never prints hundreds of digits.
fn number(value: f64, decimals: usize) -> String {
    if value == 0.0 || (1e-3..1e9).contains(&value.abs()) {
        format!("{value:.decimals$}")
    } else {
        format!("{value:.3e}")
    }
}

fn log_info(path: &Path, lenient: bool) -> Result<ExitCode> {
    let mode = if lenient {
        ReadMode::Lenient
    } else {
        ReadMode::Strict
    };
    let mut reader = TrackerLogReader::open(path, mode)?;
    let mut per_role: BTreeMap<&'static str, u64> = BTreeMap::new();
    for sample in reader.by_ref() {
        *per_role.entry(sample?.role.name()).or_default() += 1;
    }
    let Some((first, last)) = reader.time_range_secs() else {
        let skipped = reader
            .skip_summary()
            .map_or(String::new(), |s| format!(" (skipped: {s})"));
        bail!("{} has no valid tracker readings{skipped}", shown(path));
    };
    let span = (last - first).max(0.0);
    println!("{}", shown(path));
    for (role, count) in &per_role {
        let rate = if span > 0.0 {
            (*count as f64 - 1.0) / span
        } else {
            0.0
        };
        println!("  {role:12} {count} readings (~{} Hz)", number(rate, 1));
    }
    println!("  time:      {} .. {} s", number(first, 3), number(last, 3));
    if let Some(summary) = reader.skip_summary() {
        println!("  skipped:   {summary}");
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::number;

    #[test]
    fn numbers_stay_short() {
        assert_eq!(number(8.0, 3), "8.000");
        assert_eq!(number(0.0, 3), "0.000");
        assert_eq!(number(1e300, 3), "1.000e300");
        assert_eq!(number(-2.5e12, 3), "-2.500e12");
        assert!(number(1e-300, 3).len() < 12);
    }
}
