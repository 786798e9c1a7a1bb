//! Parses every BVH file of the shared motion data (`$TRACKSUIT_DATA`, default
//! `~/.cache/tracksuit-data`) and round-trips one file per dataset (every file with
//! `TRACKSUIT_BVH_ROUND_TRIP_ALL=1`). Skips when the data is absent.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use glam::{Quat, Vec3};
use tracksuit_bvh::{Bvh, parse_str, to_string};

/// The datasets and splits expected under the data root.
const DATASETS: [&str; 2] = ["bandai-namco", "mixamo"];
const SPLITS: [&str; 2] = ["train", "test"];

/// `$TRACKSUIT_DATA`, else `~/.cache/tracksuit-data`.
fn data_root() -> PathBuf {
    match std::env::var_os("TRACKSUIT_DATA") {
        Some(root) => PathBuf::from(root),
        None => PathBuf::from(std::env::var_os("HOME").unwrap_or_default())
            .join(".cache/tracksuit-data"),
    }
}

/// The `.bvh` files of one dataset, sorted.
fn dataset_files(root: &Path, dataset: &str) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for split in SPLITS {
        let Ok(entries) = std::fs::read_dir(root.join(dataset).join(split)) else {
            continue;
        };
        files.extend(
            entries
                .filter_map(|entry| entry.ok().map(|entry| entry.path()))
                .filter(|path| {
                    path.extension()
                        .is_some_and(|ext| ext.eq_ignore_ascii_case("bvh"))
                }),
        );
    }
    files.sort();
    files
}

/// Frame lines counted independently of the parser: non-blank lines after `Frame Time`.
fn count_frame_lines(text: &str) -> usize {
    text.lines()
        .skip_while(|line| !line.trim_start().starts_with("Frame Time"))
        .skip(1)
        .filter(|line| !line.trim().is_empty())
        .count()
}

/// Parses and checks one file; the error message on failure.
fn check_file(path: &Path) -> Result<usize, String> {
    let text =
        std::fs::read_to_string(path).map_err(|error| format!("{}: {error}", path.display()))?;
    let bvh = parse_str(&text, &path.display().to_string()).map_err(|error| error.to_string())?;
    let frame_lines = count_frame_lines(&text);
    if frame_lines != bvh.frame_count {
        return Err(format!(
            "{}: {} frame lines, Frames: {}",
            path.display(),
            frame_lines,
            bvh.frame_count
        ));
    }
    if bvh.values.len() != bvh.frame_count * bvh.channel_count()
        || bvh.values.iter().any(|v| !v.is_finite())
    {
        return Err(format!("{}: bad values", path.display()));
    }
    Ok(text.len())
}

/// Checks all files on two threads; returns the failures and the bytes parsed.
fn check_all(files: &[PathBuf]) -> (Vec<String>, usize) {
    let next = AtomicUsize::new(0);
    let failures = Mutex::new(Vec::new());
    let bytes = AtomicUsize::new(0);
    std::thread::scope(|scope| {
        for _ in 0..2 {
            scope.spawn(|| {
                while let Some(path) = files.get(next.fetch_add(1, Ordering::Relaxed)) {
                    match check_file(path) {
                        Ok(size) => _ = bytes.fetch_add(size, Ordering::Relaxed),
                        Err(message) => failures.lock().unwrap().push(message),
                    }
                }
            });
        }
    });
    (failures.into_inner().unwrap(), bytes.into_inner())
}

/// All local transforms of every frame.
fn all_transforms(bvh: &Bvh) -> Vec<Vec<(Vec3, Quat)>> {
    let mut frames = Vec::with_capacity(bvh.frame_count);
    let mut out = Vec::new();
    for frame in 0..bvh.frame_count {
        assert!(bvh.frame_local_transforms(frame, &mut out));
        frames.push(out.clone());
    }
    frames
}

/// Asserts two transform sequences agree within 1e-3 (positions) and 1e-6 (1 - |dot|).
fn assert_transforms_close(
    expected: &[Vec<(Vec3, Quat)>],
    actual: &[Vec<(Vec3, Quat)>],
    context: &str,
) {
    assert_eq!(expected.len(), actual.len(), "{context}: frame count");
    for (frame, (a, b)) in expected.iter().zip(actual).enumerate() {
        for (joint, (&(t, q), &(t2, q2))) in a.iter().zip(b).enumerate() {
            assert!(
                (t - t2).abs().max_element() <= 1e-3,
                "{context}: frame {frame} joint {joint}: {t} vs {t2}"
            );
            let dot = q.dot(q2).abs();
            assert!(
                dot >= 1.0 - 1e-6,
                "{context}: frame {frame} joint {joint}: {q:?} vs {q2:?}"
            );
        }
    }
}

/// Write -> parse, and transforms -> Euler -> write -> parse, both reproduce the transforms.
fn check_round_trip(path: &Path) {
    let context = path.display().to_string();
    let text = std::fs::read_to_string(path).unwrap();
    let bvh = parse_str(&text, &context).unwrap();
    let transforms = all_transforms(&bvh);
    let back = parse_str(&to_string(&bvh), &context).unwrap();
    assert_eq!(back.joints, bvh.joints, "{context}");
    assert_transforms_close(&transforms, &all_transforms(&back), &context);
    let rebuilt = Bvh::from_local_transforms(
        bvh.joints.clone(),
        bvh.frame_time_secs,
        transforms.iter().map(Vec::as_slice),
    )
    .unwrap();
    let reparsed = parse_str(&to_string(&rebuilt), &context).unwrap();
    assert_transforms_close(
        &transforms,
        &all_transforms(&reparsed),
        &format!("{context} (rebuilt)"),
    );
}

#[test]
fn parses_every_shared_bvh_file() {
    let root = data_root();
    let per_dataset: Vec<Vec<PathBuf>> = DATASETS
        .iter()
        .map(|dataset| dataset_files(&root, dataset))
        .collect();
    if per_dataset.iter().all(Vec::is_empty) {
        tracksuit_testkit::skip(format_args!(
            "TRACKSUIT_DATA ({}) not found; run ../shared/data/unpack.sh",
            root.display()
        ));
        return;
    }
    let files: Vec<PathBuf> = per_dataset.concat();
    let start = Instant::now();
    let (failures, bytes) = check_all(&files);
    let seconds = start.elapsed().as_secs_f64();
    println!(
        "parsed {} files, {:.1} MB in {seconds:.2} s",
        files.len(),
        bytes as f64 / 1e6
    );
    assert!(
        failures.is_empty(),
        "{} of {} files failed:\n{}",
        failures.len(),
        files.len(),
        failures.join("\n")
    );
    // One file per dataset by default; every file with TRACKSUIT_BVH_ROUND_TRIP_ALL=1.
    let round_trip_all = std::env::var_os("TRACKSUIT_BVH_ROUND_TRIP_ALL").is_some();
    for dataset_files in &per_dataset {
        let count = if round_trip_all {
            dataset_files.len()
        } else {
            1
        };
        dataset_files
            .iter()
            .take(count)
            .for_each(|path| check_round_trip(path));
    }
}
