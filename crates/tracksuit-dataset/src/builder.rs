//! [`build_dataset`]: motion folders to the training arrays of `docs/dataset.md`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;

use tracksuit_features::{BODY_MEASUREMENTS, FRAME_FEATURES, ROOT_POSE_LEN, WINDOW_FRAMES};
use tracksuit_math::{Skeleton, TrunkShape, character};
use tracksuit_mocap::{bvh_files, load_clip};

use crate::body::{BodyClipArrays, body_clip_arrays};
use crate::hands::{HAND_CONTEXT_FRAMES, HandClipArrays, hand_clip_arrays};
use crate::manifest::{ClipRecord, write_manifest, write_skeleton};
use crate::stats::ColumnStats;
use crate::{DatasetError, DatasetOptions, TrackerAugmentation};
use tracksuit_fs::npy::{NpyType, NpyWriter, write_f32_array};

/// Numbers in one body target frame (20 joints x 6D).
const BODY_TARGET: usize = 120;
/// Numbers in one finger target (30 joints x 6D).
const FINGER_TARGET: usize = 180;

/// Where the motion comes from.
#[derive(Debug, Clone, Default)]
pub struct DatasetInputs {
    /// Folders of BVH files for the body model (tracker windows and body targets).
    pub body_dirs: Vec<PathBuf>,
    /// Folders of BVH files with fingers for the hand model.
    pub hand_dirs: Vec<PathBuf>,
}

impl DatasetInputs {
    /// The BVH files of the body and hand folders, sorted within each folder.
    pub fn files(&self) -> Result<(Vec<PathBuf>, Vec<PathBuf>), DatasetError> {
        Ok((list(&self.body_dirs)?, list(&self.hand_dirs)?))
    }
}

fn list(dirs: &[PathBuf]) -> Result<Vec<PathBuf>, DatasetError> {
    let mut out = Vec::new();
    for dir in dirs {
        if !dir.is_dir() {
            return Err(DatasetError::Read {
                path: dir.clone(),
                error: "not a folder".into(),
            });
        }
        out.extend(bvh_files(dir));
    }
    Ok(out)
}

/// What was built.
#[derive(Debug, Clone, Default)]
pub struct DatasetSummary {
    /// Body clips used.
    pub body_clips: usize,
    /// Body windows written (all copies).
    pub body_windows: usize,
    /// Hand clips used.
    pub hand_clips: usize,
    /// Hand samples written.
    pub hand_samples: usize,
    /// Files that could not be used, with the reason.
    pub failed: Vec<(PathBuf, String)>,
    /// Wall time of the build.
    pub seconds: f64,
}

/// A file that could not be used, and why.
type Failed = (PathBuf, String);

/// One loaded clip: its record and its arrays.
type Loaded<T> = Result<(ClipRecord, T), Failed>;

/// Builds the dataset into `out_dir`, calling `on_file` after each file is processed.
pub fn build_dataset(
    inputs: &DatasetInputs,
    out_dir: &Path,
    options: &DatasetOptions,
    on_file: &(dyn Fn(&Path) + Sync),
) -> Result<DatasetSummary, DatasetError> {
    let started = Instant::now();
    options.validate()?;
    let (body_files, hand_files) = inputs.files()?;
    if body_files.is_empty() && hand_files.is_empty() {
        return Err(DatasetError::Empty(
            "no .bvh files in the given folders".into(),
        ));
    }
    std::fs::create_dir_all(out_dir).map_err(|e| DatasetError::Write {
        path: out_dir.to_path_buf(),
        error: e.to_string(),
    })?;
    let body: Vec<Loaded<Vec<BodyClipArrays>>> = body_files
        .par_iter()
        .enumerate()
        .map(|(id, path)| {
            let out = load_body(path, id, options);
            on_file(path);
            out
        })
        .collect();
    let hands: Vec<Loaded<HandClipArrays>> = hand_files
        .par_iter()
        .map(|path| {
            let out = load_hands(path, options);
            on_file(path);
            out
        })
        .collect();
    let mut summary = DatasetSummary::default();
    let (body_ok, body_failed) = split(body);
    let (hands_ok, hands_failed) = split(hands);
    summary.failed = body_failed.into_iter().chain(hands_failed).collect();
    summary.body_clips = body_ok.len();
    summary.hand_clips = hands_ok.len();
    summary.body_windows = write_body(out_dir, &body_ok, options)?;
    summary.hand_samples = write_hands(out_dir, &hands_ok)?;
    write_skeleton(out_dir)?;
    write_trunk_shape(out_dir, &body_ok)?;
    summary.seconds = started.elapsed().as_secs_f64();
    write_manifest(
        out_dir,
        options,
        &summary,
        &body_ok.iter().map(|c| &c.0).collect::<Vec<_>>(),
        &hands_ok.iter().map(|c| &c.0).collect::<Vec<_>>(),
    )?;
    Ok(summary)
}

fn split<T>(loaded: Vec<Loaded<T>>) -> (Vec<(ClipRecord, T)>, Vec<Failed>) {
    let mut ok = Vec::new();
    let mut failed = Vec::new();
    for item in loaded {
        match item {
            Ok(v) => ok.push(v),
            Err(e) => failed.push(e),
        }
    }
    (ok, failed)
}

fn record(path: &Path, frames: usize) -> ClipRecord {
    ClipRecord {
        path: path.to_path_buf(),
        frames,
    }
}

fn load_body(path: &Path, id: usize, options: &DatasetOptions) -> Loaded<Vec<BodyClipArrays>> {
    let fail = |e: String| (path.to_path_buf(), e);
    let clip = load_clip(path)
        .map_err(|e| fail(e.to_string()))?
        .resampled(options.fps);
    if clip.len() < WINDOW_FRAMES + 1 {
        return Err(fail(format!(
            "{} frames at {} fps: shorter than one window",
            clip.len(),
            options.fps
        )));
    }
    let exact = DatasetOptions {
        augmentation: TrackerAugmentation::default(),
        ..options.clone()
    };
    let augmented = (0..options.copies).map(|copy| body_clip_arrays(&clip, id, copy, options));
    let clean = options
        .exact_copy
        .then(|| body_clip_arrays(&clip, id, options.copies, &exact));
    let copies = augmented
        .chain(clean)
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| fail(e.to_string()))?;
    Ok((record(path, clip.len()), copies))
}

fn load_hands(path: &Path, options: &DatasetOptions) -> Loaded<HandClipArrays> {
    let fail = |e: String| (path.to_path_buf(), e);
    let clip = load_clip(path)
        .map_err(|e| fail(e.to_string()))?
        .resampled(options.fps);
    if clip.len() < HAND_CONTEXT_FRAMES {
        return Err(fail(format!(
            "{} frames: shorter than the hand model's context",
            clip.len()
        )));
    }
    let arrays = hand_clip_arrays(&clip).map_err(|e| fail(e.to_string()))?;
    Ok((record(path, clip.len()), arrays))
}

/// Writes `trunk_shape.json`: the mean hip, shoulder and trunk bones of the distinct source
/// skeletons of the body clips (not their resized copies), per metre of height
/// ([`TrunkShape::mean_of`]), which `training/` ships beside the body model. None without
/// body clips.
fn write_trunk_shape(
    out: &Path,
    clips: &[(ClipRecord, Vec<BodyClipArrays>)],
) -> Result<(), DatasetError> {
    let character = character::skeleton();
    let skeletons: Vec<Skeleton> = clips
        .iter()
        .filter_map(|(_, copies)| copies.first())
        .filter_map(|copy| character.with_offsets(copy.offsets.clone()).ok())
        .collect();
    if skeletons.is_empty() {
        return Ok(());
    }
    let path = out.join("trunk_shape.json");
    let write_error = |error: String| DatasetError::Write {
        path: path.clone(),
        error,
    };
    let (shape, distinct) =
        TrunkShape::mean_of(&skeletons).map_err(|e| write_error(e.to_string()))?;
    shape
        .save(&path, distinct)
        .map_err(|e| write_error(e.to_string()))
}

/// Window starts of a clip copy of `frames` frames.
fn window_starts(frames: usize, stride: usize) -> impl Iterator<Item = usize> {
    (0..(frames + 1).saturating_sub(WINDOW_FRAMES)).step_by(stride)
}

fn write_body(
    out: &Path,
    clips: &[(ClipRecord, Vec<BodyClipArrays>)],
    options: &DatasetOptions,
) -> Result<usize, DatasetError> {
    let count: usize = clips
        .iter()
        .flat_map(|(_, c)| c)
        .map(|a| window_starts(a.frames, options.stride).count())
        .sum();
    let mut inputs = NpyWriter::create(
        &out.join("body_inputs.npy"),
        NpyType::F32,
        &[count, WINDOW_FRAMES, FRAME_FEATURES],
    )?;
    let mut targets = NpyWriter::create(
        &out.join("body_targets.npy"),
        NpyType::F32,
        &[count, WINDOW_FRAMES, BODY_TARGET],
    )?;
    let mut roots = NpyWriter::create(
        &out.join("body_root_targets.npy"),
        NpyType::F32,
        &[count, WINDOW_FRAMES, ROOT_POSE_LEN],
    )?;
    let mut clip_of = NpyWriter::create(&out.join("body_window_clip.npy"), NpyType::I32, &[count])?;
    let mut start_of =
        NpyWriter::create(&out.join("body_window_start.npy"), NpyType::I32, &[count])?;
    let mut copy_of = NpyWriter::create(&out.join("body_window_copy.npy"), NpyType::I32, &[count])?;
    let mut measurements = NpyWriter::create(
        &out.join("body_measurements.npy"),
        NpyType::F32,
        &[count, BODY_MEASUREMENTS],
    )?;
    let mut input_stats = ColumnStats::new(FRAME_FEATURES);
    let mut target_stats = ColumnStats::new(BODY_TARGET);
    let mut root_stats = ColumnStats::new(ROOT_POSE_LEN);
    let mut measurement_stats = ColumnStats::new(BODY_MEASUREMENTS);
    for (clip_id, (_, copies)) in clips.iter().enumerate() {
        for (copy, arrays) in copies.iter().enumerate() {
            input_stats.add_rows(&arrays.features);
            target_stats.add_rows(&arrays.targets);
            root_stats.add_rows(&arrays.roots);
            for start in window_starts(arrays.frames, options.stride) {
                inputs.write_f32(
                    &arrays.features
                        [start * FRAME_FEATURES..(start + WINDOW_FRAMES) * FRAME_FEATURES],
                )?;
                targets.write_f32(
                    &arrays.targets[start * BODY_TARGET..(start + WINDOW_FRAMES) * BODY_TARGET],
                )?;
                roots.write_f32(
                    &arrays.roots[start * ROOT_POSE_LEN..(start + WINDOW_FRAMES) * ROOT_POSE_LEN],
                )?;
                clip_of.write_i32(&[clip_id as i32])?;
                start_of.write_i32(&[start as i32])?;
                copy_of.write_i32(&[copy as i32])?;
                measurements.write_f32(arrays.measurements.values())?;
                measurement_stats.add_rows(arrays.measurements.values());
            }
        }
    }
    for w in [
        inputs,
        targets,
        roots,
        clip_of,
        start_of,
        copy_of,
        measurements,
    ] {
        w.finish()?;
    }
    write_stats(out, "body_input", &input_stats)?;
    write_stats(out, "body_target", &target_stats)?;
    write_stats(out, "body_root_target", &root_stats)?;
    write_stats(out, "body_measurement", &measurement_stats)?;
    let joints = tracksuit_math::character::JOINT_COUNT;
    let offsets: Vec<f32> = clips
        .iter()
        .flat_map(|(_, c)| c[0].offsets.iter().flat_map(|v| v.to_array()))
        .collect();
    write_f32_array(
        &out.join("body_clip_offsets.npy"),
        &[clips.len(), joints, 3],
        &offsets,
    )?;
    write_copy_offsets(out, "body_copy_offsets.npy", clips, |a| &a.copy_offsets)?;
    write_copy_offsets(out, "body_copy_posed_offsets.npy", clips, |a| {
        &a.posed_offsets
    })?;
    Ok(count)
}

/// `[clips, copies, joints, 3]`: one skeleton per copy of every clip (every clip has the same
/// number of copies).
fn write_copy_offsets(
    out: &Path,
    name: &str,
    clips: &[(ClipRecord, Vec<BodyClipArrays>)],
    offsets_of: impl Fn(&BodyClipArrays) -> &[glam::Vec3],
) -> Result<(), DatasetError> {
    let copies = clips.first().map_or(0, |(_, c)| c.len());
    let values: Vec<f32> = clips
        .iter()
        .flat_map(|(_, c)| c.iter().flat_map(&offsets_of))
        .flat_map(|v| v.to_array())
        .collect();
    write_f32_array(
        &out.join(name),
        &[
            clips.len(),
            copies,
            tracksuit_math::character::JOINT_COUNT,
            3,
        ],
        &values,
    )?;
    Ok(())
}

fn write_hands(out: &Path, clips: &[(ClipRecord, HandClipArrays)]) -> Result<usize, DatasetError> {
    let count: usize = clips
        .iter()
        .map(|(_, a)| a.frames + 1 - HAND_CONTEXT_FRAMES)
        .sum();
    let mut inputs = NpyWriter::create(
        &out.join("hand_inputs.npy"),
        NpyType::F32,
        &[count, HAND_CONTEXT_FRAMES, BODY_TARGET],
    )?;
    let mut targets = NpyWriter::create(
        &out.join("hand_targets.npy"),
        NpyType::F32,
        &[count, FINGER_TARGET],
    )?;
    let mut clip_of = NpyWriter::create(&out.join("hand_sample_clip.npy"), NpyType::I32, &[count])?;
    let mut input_stats = ColumnStats::new(BODY_TARGET);
    let mut target_stats = ColumnStats::new(FINGER_TARGET);
    for (clip_id, (_, arrays)) in clips.iter().enumerate() {
        input_stats.add_rows(&arrays.body);
        target_stats.add_rows(&arrays.fingers);
        for t in 1..arrays.frames - 1 {
            inputs.write_f32(&arrays.body[(t - 1) * BODY_TARGET..(t + 2) * BODY_TARGET])?;
            targets.write_f32(&arrays.fingers[t * FINGER_TARGET..(t + 1) * FINGER_TARGET])?;
            clip_of.write_i32(&[clip_id as i32])?;
        }
    }
    for w in [inputs, targets, clip_of] {
        w.finish()?;
    }
    write_stats(out, "hand_input", &input_stats)?;
    write_stats(out, "hand_target", &target_stats)?;
    Ok(count)
}

fn write_stats(out: &Path, prefix: &str, stats: &ColumnStats) -> Result<(), DatasetError> {
    let (mean, std) = stats.mean_std();
    write_f32_array(
        &out.join(format!("{prefix}_mean.npy")),
        &[mean.len()],
        &mean,
    )?;
    write_f32_array(&out.join(format!("{prefix}_std.npy")), &[std.len()], &std)?;
    Ok(())
}
