//! [`prepare`]: the viewer's engine, tracker source and mannequin for what the user opened (the
//! embedded sample walk, a BVH clip, a tracker log, live VMC trackers), with the shipped models,
//! or IK alone when they cannot load.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use tracksuit_engine::{Calibration, Engine, EngineConfig, FitOptions, Models};
use tracksuit_export::{SkinnedMesh, mannequin};
use tracksuit_infer::{BodyModel, HandModel, ModelOptions, resolve_model_path};
use tracksuit_live::{VmcSource, VmcSourceConfig};
use tracksuit_math::{Pose, Skeleton, TrunkShape, character};
use tracksuit_mocap::{Clip, clip_from_bvh, load_clip};

use crate::live_feed::LiveFeed;
use crate::replay::Replay;
use crate::simulator::{Simulator, SimulatorSettings};
use crate::timeline_source::TimelineSource;

/// The project's own sample walk, built into the binary.
const SAMPLE_BVH: &str = include_str!("../../../assets/samples/procedural_walk.bvh");

/// The default body model (the engine's int8 fast path), its fp32 original and the hand model.
const BODY_MODEL: &str = "models/body_int8.onnx";
const BODY_MODEL_FP32: &str = "models/body.onnx";
const HAND_MODEL: &str = "models/hand.onnx";

/// The trunk shape a calibration gives the body (`docs/engine.md`, "Trunk shape").
const TRUNK_SHAPE: &str = "models/trunk_shape.json";

/// What the window needs besides the engine thread.
pub struct ViewerSetup {
    /// The engine's settings at start.
    pub config: EngineConfig,
    /// The skeleton the engine poses.
    pub skeleton: Skeleton,
    /// Its mannequin (the glTF export's mesh).
    pub mesh: SkinnedMesh,
    /// The source, for the panel.
    pub source_name: String,
    /// Whether the source simulates its trackers (its noise and offset sliders apply, and it
    /// knows the true pose).
    pub simulated: bool,
    /// Whether the readings come live (no timeline to play or scrub).
    pub live: bool,
    /// Something the user should know (e.g. the body model did not load).
    pub notice: Option<String>,
    /// How "calibrate from motion" fits (the body models' trunk shape, as `convert` does).
    pub fit: FitOptions,
}

/// Where the viewer's tracker readings come from.
#[derive(Debug, Clone)]
pub enum SourceChoice {
    /// The embedded sample walk, simulated.
    Sample,
    /// A BVH clip simulated, or a tracker log (`.csv`) replayed.
    File(PathBuf),
    /// Live trackers over VMC.
    Vmc(VmcSourceConfig),
}

/// The setup, the engine and the tracker source for `source`.
pub fn prepare(
    source: SourceChoice,
    config: EngineConfig,
) -> Result<(ViewerSetup, Engine, Box<dyn TimelineSource>)> {
    let source = match source {
        SourceChoice::Sample => load_source(None)?,
        SourceChoice::File(path) => load_source(Some(&path))?,
        SourceChoice::Vmc(config) => Box::new(LiveFeed::new(Box::new(VmcSource::open(config)?))),
    };
    let base = character::skeleton();
    let (engine, notice) = engine(&base, config.clone())?;
    let skeleton = engine.skeleton().clone();
    let setup = ViewerSetup {
        config,
        mesh: mannequin(&skeleton),
        skeleton,
        source_name: source.name().to_owned(),
        simulated: source.simulates(),
        live: source.is_live(),
        notice,
        fit: FitOptions {
            trunk: TrunkShape::load(&resolve_model_path(Path::new(TRUNK_SHAPE)))
                .map_err(|e| tracing::warn!("calibrating without the trunk shape: {e}"))
                .ok(),
            ..FitOptions::default()
        },
    };
    Ok((setup, engine, source))
}

fn load_source(source: Option<&Path>) -> Result<Box<dyn TimelineSource>> {
    let Some(path) = source else {
        let bvh = tracksuit_bvh::parse_str(SAMPLE_BVH, "the embedded sample")?;
        let clip = clip_from_bvh(&bvh, "the embedded sample")?;
        return simulated(clip, "the embedded sample walk");
    };
    let shown = tracksuit_fs::escape::escaped(&path.display().to_string());
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("bvh") => simulated(load_clip(path)?, &shown),
        Some("csv") => Ok(Box::new(Replay::load(path)?)),
        _ => bail!("{shown}: neither a .bvh motion clip nor a .csv tracker log"),
    }
}

fn simulated(clip: Clip, name: &str) -> Result<Box<dyn TimelineSource>> {
    let simulator = Simulator::new(clip, name, SimulatorSettings::default())
        .context("the clip lacks a joint a tracker sits on")?;
    Ok(Box::new(simulator))
}

/// Which body model the network engine runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyModelChoice {
    /// `models/body_int8.onnx`, the engine's default fast path.
    Int8,
    /// `models/body.onnx`, the same network in fp32.
    Fp32,
}

impl BodyModelChoice {
    /// The model file, relative to the workspace (resolved as the CLI resolves it).
    pub fn path(self) -> &'static str {
        match self {
            Self::Int8 => BODY_MODEL,
            Self::Fp32 => BODY_MODEL_FP32,
        }
    }
}

/// The body model of `choice` and the hand model (left out when it cannot load).
pub fn load_models(choice: BodyModelChoice) -> Result<Models> {
    let options = ModelOptions { intra_threads: 1 };
    let body = BodyModel::load(&resolve_model_path(Path::new(choice.path())), &options)?;
    let hand = HandModel::load(&resolve_model_path(Path::new(HAND_MODEL)), &options).ok();
    Ok(Models { body, hand })
}

/// The shipped models' engine, or the IK-only engine (rest pose as the neutral pose) with a
/// notice when they cannot load.
fn engine(base: &Skeleton, config: EngineConfig) -> Result<(Engine, Option<String>)> {
    match load_models(BodyModelChoice::Int8) {
        Ok(models) => Ok((
            Engine::with_calibration(models, base, Calibration::default(), config)?,
            None,
        )),
        Err(e) => {
            let neutral = Pose::rest(base.len(), base.offsets_in_parent()[0]);
            let engine = Engine::ik_only(neutral, base, Calibration::default(), config)?;
            Ok((
                engine,
                Some(format!("IK only: the body model did not load ({e:#})")),
            ))
        }
    }
}
