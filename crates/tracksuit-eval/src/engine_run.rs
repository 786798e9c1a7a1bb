//! [`run_engine`]: a tracker stream through the shipped [`Engine`], as `tracksuit convert`
//! drives it, collected as the body motion it shows.

use tracksuit_engine::{Engine, EngineFrame};
use tracksuit_trackers::TrackerSample;

use crate::{BodyJoints, BodyMotion, EvalError};

/// Samples pushed before the ready frames are run.
const SAMPLES_PER_CHUNK: usize = 4096;
/// Most frames per network batch (`tracksuit convert`'s batch).
const FRAMES_PER_BATCH: usize = 512;
/// Largest distance of an engine frame time from the model-rate grid, in frames.
const GRID_TOLERANCE_FRAMES: f64 = 1e-3;

/// What the engine showed, on the model-rate grid of the clip.
#[derive(Debug, Clone, Default)]
pub struct ShownMotion {
    /// Frame `k` is the pose the engine showed for time `k / fps` (the first frame that showed
    /// it, as `convert`'s output keeps), for `k` in `0..len`.
    pub motion: BodyMotion,
    /// For each shown frame, the grid index of the newest tracker frame when it was shown.
    pub newest: Vec<usize>,
}

/// Streams `samples` through `engine` (reset first): pushed in chunks, the ready frames run in
/// batches ([`Engine::poll_batch`]), then [`Engine::finish`] and the tail. Checks that every
/// frame lies on the `fps` grid from time 0 and that the shown times advance one frame at a
/// time.
pub fn run_engine(
    engine: &mut Engine,
    samples: &[TrackerSample],
    fps: f64,
) -> Result<ShownMotion, EvalError> {
    engine.reset()?;
    let joints = BodyJoints::of(engine.skeleton())?;
    let mut shown = ShownMotion::default();
    for chunk in samples.chunks(SAMPLES_PER_CHUNK) {
        chunk.iter().for_each(|s| engine.push(s));
        drain(engine, &joints, fps, &mut shown)?;
    }
    engine.finish();
    drain(engine, &joints, fps, &mut shown)?;
    Ok(shown)
}

fn drain(
    engine: &mut Engine,
    joints: &BodyJoints,
    fps: f64,
    shown: &mut ShownMotion,
) -> Result<(), EvalError> {
    loop {
        let frames = engine.poll_batch(FRAMES_PER_BATCH)?;
        if frames.is_empty() {
            return Ok(());
        }
        for frame in &frames {
            add(frame, joints, fps, shown)?;
        }
    }
}

fn add(
    frame: &EngineFrame,
    joints: &BodyJoints,
    fps: f64,
    shown: &mut ShownMotion,
) -> Result<(), EvalError> {
    let newest = grid_index(frame.time_secs, fps)?;
    let index = grid_index(frame.shown_time_secs, fps)?;
    match index.cmp(&shown.motion.len()) {
        // Early frames of a delay above 1 show the first frame again until the window fills.
        std::cmp::Ordering::Less => Ok(()),
        std::cmp::Ordering::Equal => {
            shown
                .motion
                .push(joints.select(&frame.joints_world, &frame.pose));
            shown.newest.push(newest);
            Ok(())
        }
        std::cmp::Ordering::Greater => Err(EvalError::Input(format!(
            "the engine skipped from shown frame {} to {index}",
            shown.motion.len()
        ))),
    }
}

/// The model-rate frame index of `time_secs`, or an error off the grid.
fn grid_index(time_secs: f64, fps: f64) -> Result<usize, EvalError> {
    let at = time_secs * fps;
    let index = at.round();
    if !(index >= 0.0 && (at - index).abs() <= GRID_TOLERANCE_FRAMES) {
        return Err(EvalError::Input(format!(
            "engine frame at {time_secs} s is off the clip's {fps} fps grid"
        )));
    }
    Ok(index as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_indices_round_and_refuse_off_grid_times() {
        assert_eq!(grid_index(0.0, 30.0).unwrap(), 0);
        assert_eq!(grid_index(10.0 / 30.0 + 1e-9, 30.0).unwrap(), 10);
        assert!(grid_index(0.5 / 30.0, 30.0).is_err());
        assert!(grid_index(-1.0, 30.0).is_err());
        assert!(grid_index(f64::NAN, 30.0).is_err());
    }
}
