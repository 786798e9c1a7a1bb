//! What the gap between the `given` and the `calibrated` body is made of: the shipped engine
//! (model + IK, delay 1, `tracksuit eval`'s `model_ik`) on the same virtual tracker streams,
//! with calibrations chosen part by part, so that lengths, offsets, bone directions and the
//! model's root can be told apart.
//!
//! ```text
//! cargo run --release -p tracksuit-eval --example calibration_gap -- DIR [CLIPS] [exact|noisy] [quick] [no-ik]
//! ```
//!
//! `no-ik` scores the network alone (no foot or wrist IK: `tracksuit eval`'s `model`, the
//! fit still run with the engine's defaults) instead of model + IK.
//!
//! `quick` runs only `given`, `none`, `true_len`, `fit` and `fit_zero_off` (no tracker-root
//! variants).
//!
//! `DIR` holds `.bvh` clips (e.g. `$TRACKSUIT_DATA/bandai-namco/test`); `CLIPS` of them
//! (default 30) are taken evenly spread over the sorted list. Clip `i` of the folder gets the
//! trackers `tracksuit eval` gives it (seed 0). The body model is `TRACKSUIT_BODY_MODEL` or
//! `models/body_int8.onnx` (eval's default). Conditions (model_ik MPJPE cm / local rotation
//! error deg, frame-weighted over the clips):
//!
//! - `given`: the clip's own skeleton as the base, trackers at the joints (eval's `given`).
//! - `none`: the character as it is (no calibration).
//! - `true_len`: the clip's true segment lengths (`BodyProportions::of_skeleton`) on the
//!   character's bone directions, zero offsets; `true_len_true_off` adds the condition's
//!   true tracker offsets (noisy only).
//! - `true_len_fit_off`: true lengths with the motion fit's offsets.
//! - `fit_len`: the fit's lengths with zero offsets; `fit`: the full fit (`FitOptions::default()`,
//!   eval's `calibrated`); `fit_zero_off`: its body with zero offsets; `fit_floor`: the fit
//!   with the ankle height from the floor (`floor_y_m: Some(0.0)`, the default before).
//! - `fit_len_true_ankle` / `true_len_fit_ankle`: the ankle height swapped between the two.
//! - `true_len_clip_hip_shoulder_dirs`: `true_len` with the clip's own hip and shoulder bones
//!   (the only bones whose direction the retargeted clips change, 7-16 degrees);
//!   `true_len_clip_trunk_dirs` adds the clip's spine, chest, neck and head bones (its split of
//!   the trunk); `true_len_clip_spine_split` only the latter; all with trackers at the joints.
//! - `fit_clip_spine_split`: the full fit with the clip's split of the trunk (its spine, chest,
//!   neck and head bones scaled to the fit's pelvis-to-neck and neck-to-head): what the fit
//!   would give if it measured that split.
//! - `*_tracker_root`: the same, with the root at the calibrated pelvis tracker instead of the
//!   network's root output.
//! - With `CALIB_TRUNK_SHAPE=FILE` (a trunk shape file, e.g. `models/trunk_shape.json`, the
//!   mean hip, shoulder and trunk bones of the training bodies): `fit_trunk_shape`, the fit run
//!   with that shape (`FitOptions::trunk`, what `tracksuit eval`'s `calibrated` and `convert`
//!   do), and `true_len_trunk_shape`, the true lengths on it with zero offsets. Every other
//!   condition runs without it.
//!
//! Also printed: the fit's mean absolute segment error against the true lengths, and its
//! mean position offset error. Nothing is written; the motion data stays where it is.

use std::path::{Path, PathBuf};

use rand::SeedableRng;
use rand::rngs::StdRng;
use tracksuit_engine::{
    BodyProportions, BodyShape, Calibration, Engine, EngineConfig, EngineError, FitOptions, Models,
    PoseModel, Segment, fit_calibration,
};
use tracksuit_eval::{ClipStream, TrackerCondition, clip_seed, run_engine};
use tracksuit_infer::{BODY_MEASUREMENTS, BodyModel, ModelOptions};
use tracksuit_math::{Skeleton, TRUNK_BONES, TrunkShape, character};
use tracksuit_mocap::{bvh_files, load_clip};
use tracksuit_trackers::{TrackerOffset, TrackerRole};

const FPS: f64 = 30.0;
const TRACKER_RATE_HZ: f32 = 90.0;
/// The conditions of a `quick` run (no tracker-root variants).
const QUICK: [&str; 9] = [
    "given",
    "none",
    "true_len",
    "true_len_clip_hip_shoulder_dirs",
    "true_len_clip_trunk_dirs",
    "true_len_clip_spine_split",
    "fit_clip_spine_split",
    "fit",
    "fit_zero_off",
];

/// The body model with its root output hidden: the engine roots the pose at the pelvis tracker.
struct TrackerRoot(BodyModel);

impl PoseModel for TrackerRoot {
    fn has_root(&self) -> bool {
        false
    }
    fn set_body_measurements(&mut self, m: &[f32; BODY_MEASUREMENTS]) {
        self.0.set_body_measurements(m);
    }
    fn run(
        &mut self,
        windows: &[f32],
        batch: usize,
        body: &mut [f32],
        _root: &mut [f32],
    ) -> Result<(), EngineError> {
        let mut root = vec![0.0; tracksuit_infer::BODY_ROOT_OUTPUT_SIZE * batch];
        if self.0.has_root() {
            self.0.run_with_root_into(windows, batch, body, &mut root)?;
        } else {
            self.0.run_with_root_into(windows, batch, body, &mut [])?;
        }
        Ok(())
    }
}

struct Totals {
    names: Vec<String>,
    sums: Vec<(f64, f64)>,
    frames: f64,
    segment_err_cm: Vec<f64>,
    offset_err_cm: Vec<f64>,
    /// Per character joint: the summed angle between its bone in the clip and in the character.
    bone_angle_deg: Vec<f64>,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let dir = PathBuf::from(
        args.get(1)
            .ok_or("usage: calibration_gap DIR [CLIPS] [exact|noisy]")?,
    );
    let count: usize = args.get(2).map_or(Ok(30), |s| s.parse())?;
    let condition = TrackerCondition::from_name(args.get(3).map_or("exact", String::as_str))
        .ok_or("trackers: exact or noisy")?;
    let quick = args.iter().skip(4).any(|a| a == "quick");
    let ik = !args.iter().skip(4).any(|a| a == "no-ik");
    let model_path = std::env::var("TRACKSUIT_BODY_MODEL")
        .unwrap_or_else(|_| "models/body_int8.onnx".to_string());
    let load = || BodyModel::load(Path::new(&model_path), &ModelOptions { intra_threads: 1 });
    let mut models = Some(Models {
        body: load()?,
        hand: None,
    });
    let files = bvh_folder(&dir)?;
    let step = (files.len() as f64 / count.max(1) as f64).max(1.0);
    let chosen: Vec<usize> = (0..count.min(files.len()))
        .map(|k| (k as f64 * step) as usize)
        .collect();
    let mut totals = Totals {
        names: Vec::new(),
        sums: Vec::new(),
        frames: 0.0,
        segment_err_cm: vec![0.0; Segment::COUNT],
        offset_err_cm: Vec::new(),
        bone_angle_deg: vec![0.0; character::skeleton().len()],
    };
    let character = character::skeleton();
    let trunk = match std::env::var("CALIB_TRUNK_SHAPE") {
        Ok(file) => Some(TrunkShape::load(Path::new(&file))?),
        Err(_) => None,
    };
    for &index in &chosen {
        let path = &files[index];
        let clip = load_clip(path)?;
        let seed = clip_seed(0, index);
        let stream = ClipStream::new(&clip, condition, seed, TRACKER_RATE_HZ, FPS as f32)?;
        let true_offsets = condition
            .options(&mut StdRng::seed_from_u64(seed))
            .offsets
            .unwrap_or([TrackerOffset::IDENTITY; TrackerRole::COUNT]);
        let config = EngineConfig {
            model_rate_hz: FPS,
            hands: false,
            delay: 1,
            ..EngineConfig::default()
        };
        // The conditions are scored with this one; the fit runs with `config`.
        let scored = EngineConfig {
            foot_ik: ik,
            wrist_ik: ik,
            ..config.clone()
        };
        let frames = stream.frames_at(FPS)?;
        let mut engine = Engine::with_calibration(
            models.take().ok_or("models lost")?,
            &character,
            Calibration::default(),
            config.clone(),
        )?;
        let fit = fit_calibration(&mut engine, &frames, &FitOptions::default());
        let with_floor = FitOptions {
            floor_y_m: Some(0.0),
            ..FitOptions::default()
        };
        let fit_trunk = trunk.map(|trunk| {
            let options = FitOptions {
                trunk: Some(trunk),
                ..FitOptions::default()
            };
            fit_calibration(&mut engine, &frames, &options)
                .map_or(Calibration::default(), |f| f.calibration)
        });
        // Not run in a quick pass (its condition is left out there).
        let fit_floor = if quick {
            Calibration::default()
        } else {
            fit_calibration(&mut engine, &frames, &with_floor)
                .map_or(Calibration::default(), |f| f.calibration)
        };
        models = engine.into_models();
        let fit = match fit {
            Ok(f) => f.calibration,
            Err(e) => {
                eprintln!("{}: fit failed ({e}), character used", path.display());
                Calibration::default()
            }
        };
        add_bone_angles(&character, &clip.skeleton, &mut totals.bone_angle_deg);
        let truth_lengths = BodyProportions::of_skeleton(&clip.skeleton);
        let fit_lengths = fit.proportions(&character);
        for s in Segment::ALL {
            totals.segment_err_cm[s.index()] +=
                f64::from((fit_lengths.get(s) - truth_lengths.get(s)).abs()) * 100.0;
        }
        let offset_err: f64 = (0..TrackerRole::COUNT)
            .map(|k| f64::from((fit.offsets[k].pos_local - true_offsets[k].pos_local).length()))
            .sum::<f64>()
            / TrackerRole::COUNT as f64;
        totals.offset_err_cm.push(offset_err * 100.0);
        let zero = [TrackerOffset::IDENTITY; TrackerRole::COUNT];
        let with = |body: BodyShape, offsets| Calibration {
            body,
            trunk: None,
            offsets,
        };
        let measured = BodyShape::Measured;
        let mut fit_true_ankle = fit_lengths;
        fit_true_ankle.set(
            Segment::AnkleHeight,
            truth_lengths.get(Segment::AnkleHeight),
        );
        let mut true_fit_ankle = truth_lengths;
        true_fit_ankle.set(Segment::AnkleHeight, fit_lengths.get(Segment::AnkleHeight));
        println!(
            "ankle height cm: true {:.1} fit {:.1} character {:.1}",
            truth_lengths.get(Segment::AnkleHeight) * 100.0,
            fit_lengths.get(Segment::AnkleHeight) * 100.0,
            BodyProportions::of_skeleton(&character).get(Segment::AnkleHeight) * 100.0
        );
        let mut conditions: Vec<(&str, Skeleton, Calibration)> = vec![
            ("given", clip.skeleton.clone(), Calibration::default()),
            ("none", character.clone(), Calibration::default()),
            (
                "true_len",
                character.clone(),
                with(measured(truth_lengths), zero),
            ),
            (
                "true_len_fit_off",
                character.clone(),
                with(measured(truth_lengths), fit.offsets),
            ),
            (
                "fit_len",
                character.clone(),
                with(measured(fit_lengths), zero),
            ),
            (
                "fit_len_true_ankle",
                character.clone(),
                with(measured(fit_true_ankle), zero),
            ),
            (
                "true_len_fit_ankle",
                character.clone(),
                with(measured(true_fit_ankle), zero),
            ),
            ("fit", character.clone(), fit),
            ("fit_zero_off", character.clone(), with(fit.body, zero)),
            ("fit_floor", character.clone(), fit_floor),
        ];
        conditions.push((
            "true_len_clip_hip_shoulder_dirs",
            with_clip_bones(
                &character,
                &clip.skeleton,
                &truth_lengths,
                HIP_SHOULDER_BONES,
            ),
            Calibration::default(),
        ));
        conditions.push((
            "true_len_clip_trunk_dirs",
            with_clip_bones(&character, &clip.skeleton, &truth_lengths, &TRUNK_BONES),
            Calibration::default(),
        ));
        conditions.push((
            "true_len_clip_spine_split",
            with_clip_bones(&character, &clip.skeleton, &truth_lengths, SPINE_BONES),
            Calibration::default(),
        ));
        conditions.push((
            "fit_clip_spine_split",
            with_trunk_split_of(&character, &clip.skeleton, &fit_lengths, &truth_lengths),
            with(BodyShape::AsBase, fit.offsets),
        ));
        if condition == TrackerCondition::Noisy {
            conditions.push((
                "true_len_true_off",
                character.clone(),
                with(measured(truth_lengths), true_offsets),
            ));
        }
        if quick {
            conditions.retain(|(name, _, _)| QUICK.contains(name));
        }
        if let (Some(trunk), Some(fit_trunk)) = (trunk, fit_trunk) {
            conditions.push(("fit_trunk_shape", character.clone(), fit_trunk));
            conditions.push((
                "true_len_trunk_shape",
                character.clone(),
                Calibration {
                    trunk: Some(trunk),
                    ..with(measured(truth_lengths), zero)
                },
            ));
        }
        let mut results = Vec::new();
        for (name, base, calibration) in &conditions {
            let roots: &[bool] = if quick { &[false] } else { &[false, true] };
            for &tracker_root in roots {
                let shown = if tracker_root {
                    let model = Box::new(TrackerRoot(load()?));
                    let mut e =
                        Engine::with_pose_model(model, None, base, *calibration, scored.clone())?;
                    run_engine(&mut e, &stream.samples, FPS)?
                } else {
                    let mut e = Engine::with_calibration(
                        models.take().ok_or("models lost")?,
                        base,
                        *calibration,
                        scored.clone(),
                    )?;
                    let shown = run_engine(&mut e, &stream.samples, FPS)?;
                    models = e.into_models();
                    shown
                };
                let label = if tracker_root {
                    format!("{name}_tracker_root")
                } else {
                    name.to_string()
                };
                results.push((label, shown));
            }
        }
        let frames = results
            .iter()
            .map(|(_, s)| s.motion.len())
            .fold(stream.truth.len(), usize::min);
        let truth = stream.truth.slice(0..frames);
        let mut line = format!(
            "{:>4} {:<40}",
            index,
            path.file_name().unwrap_or_default().to_string_lossy()
        );
        for (k, (label, shown)) in results.iter().enumerate() {
            let score = shown.motion.slice(0..frames).score(&truth, FPS);
            if totals.names.len() <= k {
                totals.names.push(label.clone());
                totals.sums.push((0.0, 0.0));
            }
            totals.sums[k].0 += score.mpjpe_cm * frames as f64;
            totals.sums[k].1 += score.mpjre_deg * frames as f64;
            line += &format!(" {label}={:.2}/{:.1}", score.mpjpe_cm, score.mpjre_deg);
        }
        totals.frames += frames as f64;
        println!("{line} offset_err={offset_err:.3}");
    }
    report(&totals, chosen.len(), condition, ik);
    Ok(())
}

/// The bones whose direction the retargeted clips change: pelvis -> hips, chest -> shoulders
/// (the first six of [`TRUNK_BONES`], the trunk shape's bones).
const HIP_SHOULDER_BONES: &[&str] = TRUNK_BONES.as_slice().split_at(6).0;

/// The trunk's bones: pelvis -> spine -> chest -> neck -> head (the rest of [`TRUNK_BONES`]).
const SPINE_BONES: &[&str] = TRUNK_BONES.as_slice().split_at(6).1;

/// The character with `lengths`, its trunk split as the clip's: the clip's spine, chest and
/// neck bones scaled to `lengths`' pelvis-to-neck, its head bone to the neck-to-head.
fn with_trunk_split_of(
    character: &Skeleton,
    clip: &Skeleton,
    lengths: &BodyProportions,
    truth: &BodyProportions,
) -> Skeleton {
    let skeleton = lengths.apply(character);
    let mut offsets = skeleton.offsets_in_parent().to_vec();
    let ratio = |s: Segment| lengths.get(s) / truth.get(s).max(1e-3);
    for &name in SPINE_BONES {
        let segment = if name == "head" {
            Segment::NeckToHead
        } else {
            Segment::PelvisToNeck
        };
        if let (Some(j), Some(k)) = (skeleton.index_of(name), clip.index_of(name)) {
            offsets[j] = clip.offsets_in_parent()[k] * ratio(segment);
        }
    }
    skeleton.with_offsets(offsets).unwrap_or(skeleton)
}

/// The character with `lengths`, its `bones` (offsets in the parent) taken from `clip`.
fn with_clip_bones(
    character: &Skeleton,
    clip: &Skeleton,
    lengths: &BodyProportions,
    bones: &[&str],
) -> Skeleton {
    let skeleton = lengths.apply(character);
    let mut offsets = skeleton.offsets_in_parent().to_vec();
    for name in bones {
        if let (Some(j), Some(k)) = (skeleton.index_of(name), clip.index_of(name)) {
            offsets[j] = clip.offsets_in_parent()[k];
        }
    }
    skeleton.with_offsets(offsets).unwrap_or(skeleton)
}

/// The sorted `.bvh` files of `dir` (`tracksuit_mocap::bvh_files`), an error if it is no folder.
fn bvh_folder(dir: &Path) -> Result<Vec<PathBuf>, Box<dyn std::error::Error>> {
    if !dir.is_dir() {
        return Err(format!("{} is not a folder", dir.display()).into());
    }
    Ok(bvh_files(dir))
}

/// Whether `name` is a finger joint of the character.
fn is_finger(name: &str) -> bool {
    character::FINGERS.iter().any(|f| name.contains(f))
}

/// Adds, per joint of `character`, the angle between its bone (offset in the parent) and the
/// same joint's bone in `clip` (matched by name), degrees.
fn add_bone_angles(character: &Skeleton, clip: &Skeleton, sums: &mut [f64]) {
    for (j, name) in character.names().iter().enumerate() {
        let Some(k) = clip.index_of(name) else {
            continue;
        };
        let (a, b) = (
            character.offsets_in_parent()[j],
            clip.offsets_in_parent()[k],
        );
        if j > 0 && a.length() > 1e-4 && b.length() > 1e-4 {
            sums[j] += f64::from(a.angle_between(b).to_degrees());
        }
    }
}

fn report(totals: &Totals, clips: usize, condition: TrackerCondition, ik: bool) {
    println!(
        "\n{} clips, {} frames, trackers {}; {} delay 1 (MPJPE cm / local rot deg):",
        clips,
        totals.frames,
        condition.name(),
        if ik { "model_ik" } else { "model (no IK)" }
    );
    for (name, (p, r)) in totals.names.iter().zip(&totals.sums) {
        println!(
            "  {name:<32} {:6.2} / {:6.2}",
            p / totals.frames,
            r / totals.frames
        );
    }
    let n = clips.max(1) as f64;
    println!("fit's mean |segment error| vs the clip's true lengths (cm):");
    for s in Segment::ALL {
        println!(
            "  {:<16} {:5.2}",
            s.label(),
            totals.segment_err_cm[s.index()] / n
        );
    }
    let character = character::skeleton();
    let mut angles: Vec<(f64, &str)> = totals
        .bone_angle_deg
        .iter()
        .zip(character.names())
        .filter(|(_, name)| !is_finger(name))
        .map(|(a, name)| (a / n, name.as_str()))
        .collect();
    angles.sort_by(|a, b| b.0.total_cmp(&a.0));
    println!("bones whose direction differs most from the character's (mean angle, deg):");
    for (angle, name) in angles.iter().take(10) {
        println!("  {name:<18} {angle:5.1}");
    }
    let offsets: f64 = totals.offset_err_cm.iter().sum::<f64>() / n;
    println!("fit's mean position offset error (cm, per tracker): {offsets:.2}");
}
