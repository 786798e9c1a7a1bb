//! The calibration from ordinary motion: the segment lengths and tracker offsets that best
//! explain a stretch of tracker readings ([`fit_calibration_with`], and [`crate::fit_calibration`]
//! through the shipped engine).
//!
//! The fit alternates two steps, a few times (it stops when no length moves by 1 mm):
//! 1. *Pose* the frames with the current calibration ([`BodyPoser`]: the engine's network with
//!    foot and wrist IK and the filter off, so the pose is the network's, not bent to fit),
//!    keeping each joint's world rotation. How well that calibration explains the trackers in
//!    its own poses (the residual of step 2's equations at its lengths and offsets) ranks it:
//!    the fit returns the best ranked calibration it posed, the prior included, and stops when
//!    a round's comes out worse than an earlier one (the network's poses drifted with it).
//! 2. With those rotations fixed, every tracker's position relative to the pelvis tracker is
//!    *linear* in the segment lengths and in the trackers' position offsets:
//!    `T_k - T_pelvis = Σ_bones R_parent(b) · dir_b · L_seg(b) + Rt_k · u_k - Rt_pelvis · u_pelvis`,
//!    with `Rt` the tracker's own rotation and `u` its offset from the joint in the tracker's
//!    frame. That is solved by linear least squares over the frames, ridge-regularised toward
//!    the prior lengths and zero offsets (which only decides what the motion cannot: a split
//!    of a limb that never bends). Each rotation offset is the mean rotation from the posed
//!    joint to its tracker.
//!
//! Position offsets shorter than [`FitOptions::min_offset_m`] (3 cm) are then set to zero:
//! with the network's poses the fit cannot tell them from none.
//!
//! The ankle height (the ankle joint above the toes joint) is invisible to relative positions;
//! it stays the prior's unless [`FitOptions::floor_y_m`] asks for the low percentile of the
//! ankle joints' heights above a known floor.

use std::fmt;

use glam::{Mat3, Quat, Vec3};
use tracksuit_math::Skeleton;
use tracksuit_math::character::tracked_joint_indices;
use tracksuit_trackers::{TrackerFrame, TrackerOffset, TrackerPose, TrackerRole};

use crate::calibration_lsq::NormalEquations;
use crate::{BodyShape, Calibration, CalibrationError};
use tracksuit_math::{BodyProportions, Segment, SegmentMap, TrunkShape};

/// Motion frames posed per contiguous stretch when the capture is subsampled.
const STRETCH_FRAMES: usize = 300;

/// Ridge weight toward the prior length, per squared relative deviation (a length 10 % off
/// its prior costs `1e-2` times this), against the mean squared residual in m².
const LENGTH_PRIOR_WEIGHT: f64 = 1e-5;

/// Weight tying the relative lengths of neighbouring segments together (the split of a limb
/// or of the trunk follows the prior's ratios unless the motion says otherwise), per squared
/// difference of the two segments' length-over-prior ratios.
const SPLIT_PRIOR_WEIGHT: f64 = 1e-5;

/// Segments whose split the motion may not show (a straight limb, a rigid trunk).
const SPLITS: [(Segment, Segment); 4] = [
    (Segment::PelvisToNeck, Segment::NeckToHead),
    (Segment::Thigh, Segment::Shin),
    (Segment::UpperArm, Segment::LowerArm),
    (Segment::Shoulder, Segment::UpperArm),
];

/// The data's mean squared residual (m²) the prior weights are tuned at: exact rotations and
/// trackers with 5 mm noise (0.7 cm RMS).
const REFERENCE_MEAN_SQUARED_RESIDUAL_M2: f64 = 0.007 * 0.007;

/// Ridge weight toward a zero position offset, per m² (3e-3 rather than 1e-3: on held-out
/// clips the worst offset error 3.3 -> 2.6 cm and the segments 1.94 -> 1.86 cm; 1e-2 pushes the
/// exact-pose fit's segments past 1.5 cm).
const OFFSET_PRIOR_WEIGHT: f64 = 3e-3;

/// A fitted position offset shorter than this is taken as zero: the fit's offsets are off by
/// 1.5 cm on average (2.5-3 cm at worst) with the network's poses, so a smaller one cannot be
/// told from none. Measured on 21 + 21 held-out clips (`calibration_gap` example of
/// tracksuit-eval): zeroing the fitted offsets took model + IK from 2.64 to 2.24 cm
/// (bandai-namco, exact trackers) and 3.93 to 3.82 (mixamo), and left the noisy condition
/// (true offsets of 1 cm per axis) as it was (3.03 -> 3.01, 4.15 -> 4.10). Trackers worn
/// further from their joints keep the fitted offset.
pub const MIN_OFFSET_M: f32 = 0.03;

/// Frames (at 30 fps) below which the capture is called too short.
const SHORT_CAPTURE_FRAMES: usize = 300;

/// A knee or elbow whose bend varies less than this (5th to 95th percentile) leaves the
/// split of its limb to the prior.
const MIN_BEND_RANGE_DEG: f32 = 20.0;

/// A fit residual above this is reported as poor.
const HIGH_RESIDUAL_CM: f32 = 3.0;

/// Percentile of the ankle joints' heights taken as the ankle height (planted feet).
const ANKLE_HEIGHT_PERCENTILE: f32 = 0.05;

/// How a motion fit runs.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// Most frames posed (longer captures are subsampled in stretches of 10 s).
    pub max_frames: usize,
    /// Most pose-and-solve rounds.
    pub iterations: usize,
    /// The user's height (top of the head above the floor), metres, for the prior.
    pub height_m: Option<f32>,
    /// Height of the floor in the tracking space (SteamVR standing: 0), to take the ankle
    /// height from the lowest ankle joints above it; `None` (the default): the ankle height
    /// stays the prior's. Off by default because the floor gives the ankle joint's height
    /// above the *sole*, and a skeleton's ankle height is the drop from the ankle to its toes
    /// joint, which motion capture puts above the sole: on held-out clips the floor's estimate
    /// was 6.3 cm off the clips' own (bandai-namco) and made model + IK 3.84 cm where the
    /// prior's gave 2.73 (`calibration_gap` example of tracksuit-eval, docs/engine.md).
    pub floor_y_m: Option<f32>,
    /// A calibration to start from and regularise toward (e.g. [`Calibration::from_tpose`]);
    /// `None`: the base's proportions scaled to `height_m`, or to the head tracker's height.
    pub prior: Option<Calibration>,
    /// Also estimate each tracker's rotation offset, as the mean rotation from the posed
    /// joint to its tracker. Off by default: the network's joint rotations follow its inputs
    /// with a bias of their own, and on held-out clips the estimate came out worse (10-100
    /// degrees) than keeping the prior's (identity: the tracker's own frame is the joint's).
    pub rotation_offsets: bool,
    /// Fitted position offsets shorter than this, metres, are set to zero (see
    /// [`MIN_OFFSET_M`], the default; 0 keeps every fitted offset, e.g. with exact poses).
    pub min_offset_m: f32,
    /// The trunk shape the lengths are fitted on and the calibration keeps (the body models'
    /// [`TrunkShape`]: hip, shoulder and trunk joints the trackers do not show); `None`: the
    /// base's own. It replaces the prior's.
    pub trunk: Option<TrunkShape>,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            max_frames: 3000,
            iterations: 4,
            height_m: None,
            floor_y_m: None,
            prior: None,
            rotation_offsets: false,
            min_offset_m: MIN_OFFSET_M,
            trunk: None,
        }
    }
}

/// Something about a fit the user should know.
#[derive(Debug, Clone, PartialEq)]
pub enum FitWarning {
    /// Fewer frames than 10 s of motion were usable.
    TooShort {
        /// Usable seconds (at 30 fps).
        secs: f32,
    },
    /// A knee or elbow barely bent, so its limb's split came from the prior.
    LittleBending {
        /// "knees" or "elbows".
        joints: &'static str,
        /// The bend's range (5th to 95th percentile), degrees.
        range_deg: f32,
    },
    /// The trackers are far from any body the fit found.
    HighResidual {
        /// RMS distance, cm.
        rms_cm: f32,
    },
    /// A tracker was never (or rarely) seen: its offset and limb are the prior's.
    MissingTracker(&'static str),
    /// A fitted length fell outside the plausible range and was left at the prior.
    Implausible {
        /// Which length.
        segment: Segment,
        /// What the fit said, metres.
        length_m: f32,
    },
}

impl fmt::Display for FitWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FitWarning::TooShort { secs } => write!(
                f,
                "only {secs:.1} s of usable motion: capture at least 10 s of varied movement"
            ),
            FitWarning::LittleBending { joints, range_deg } => write!(
                f,
                "the {joints} bent only {range_deg:.0} degrees: their segment split comes from the prior"
            ),
            FitWarning::HighResidual { rms_cm } => write!(
                f,
                "fit residual {rms_cm:.1} cm is high: the trackers may have slipped or the log is not one body"
            ),
            FitWarning::MissingTracker(role) => write!(
                f,
                "tracker {role} was missing from most frames: its offset and limb come from the prior"
            ),
            FitWarning::Implausible { segment, length_m } => write!(
                f,
                "the fitted {} ({:.1} cm) is implausible: kept the prior",
                segment.label(),
                length_m * 100.0
            ),
        }
    }
}

/// What a motion fit found.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationFit {
    /// The body and the tracker offsets.
    pub calibration: Calibration,
    /// RMS distance between the trackers and the fitted body, cm (per axis and tracker).
    pub residual_rms_cm: f32,
    /// Frames used.
    pub frames_used: usize,
    /// Pose-and-solve rounds run.
    pub iterations: usize,
    /// What the user should know.
    pub warnings: Vec<FitWarning>,
}

impl CalibrationFit {
    /// The calibration's summary, the residual and the warnings, one line each.
    pub fn summary_lines(&self, base: &Skeleton) -> Vec<String> {
        let mut lines = self.calibration.summary_lines(base);
        lines.push(format!(
            "fit: {} frames, {} rounds, residual {:.2} cm RMS",
            self.frames_used, self.iterations, self.residual_rms_cm
        ));
        lines.extend(self.warnings.iter().map(|w| format!("warning: {w}")));
        lines
    }
}

/// Poses tracker frames with a calibration: the world rotation of every joint of
/// `calibration.skeleton(base)` per frame (`None` for frames it could not pose).
pub trait BodyPoser {
    /// One entry per frame of `frames` (one contiguous stretch).
    fn pose(
        &mut self,
        calibration: &Calibration,
        frames: &[TrackerFrame],
    ) -> Result<Vec<Option<Vec<Quat>>>, CalibrationError>;
}

/// The motion fit with any [`BodyPoser`] (the engine's network, or ground truth in tests).
pub fn fit_calibration_with(
    poser: &mut impl BodyPoser,
    base: &Skeleton,
    frames: &[TrackerFrame],
    options: &FitOptions,
) -> Result<CalibrationFit, CalibrationError> {
    let prior = prior_calibration(base, frames, options)?;
    // Every length is fitted along the shaped base's bones, which the poser also poses.
    let shaped = options.trunk.map(|trunk| trunk.apply(base));
    let base = shaped.as_ref().unwrap_or(base);
    let chains = Chains::of(base)?;
    let stretches = stretches(frames, options.max_frames.max(1));
    let mut warnings = missing_trackers(frames);
    let prior_terms = Prior::of(&prior, base);
    let mut current = prior;
    let mut rounds = 0;
    let mut best: Option<Candidate<'_>> = None;
    let mut solved_warnings = Vec::new();
    for pass in 0..=options.iterations.max(1) {
        let posed = pose_stretches(poser, &current, &stretches)?;
        let equations = equations_of(&chains, &posed)?;
        let consistency = equations.mean_squared_residual(&unknowns_of(&current, base));
        let converged = pass > 0
            && best.as_ref().is_some_and(|b| {
                lengths_moved_m(&b.proportions, &current.proportions(base)) < 1e-3
            });
        if best
            .as_ref()
            .is_none_or(|b| consistency < b.mean_squared_m2)
        {
            best = Some(Candidate {
                calibration: current,
                proportions: current.proportions(base),
                posed,
                mean_squared_m2: consistency,
                warnings: std::mem::take(&mut solved_warnings),
            });
        } else if pass > 0 {
            // Posed with its own lengths, the new body explains the trackers worse than an
            // earlier one: the network's poses drifted with it. Keep the earlier body.
            break;
        }
        if pass == options.iterations.max(1) || converged {
            break;
        }
        let Some(candidate) = best.as_ref() else {
            break;
        };
        let solved = solve(
            &chains,
            &equations,
            &candidate.posed,
            &prior_terms,
            &current,
            options.rotation_offsets,
        )?;
        rounds += 1;
        tracing::debug!(
            "calibration round {rounds}: lengths {:?} m, residual {:.2} cm, posed residual before {:.2} cm",
            solved.calibration.proportions(base).lengths_m(),
            solved.residual_rms_cm,
            consistency.sqrt() * 100.0
        );
        solved_warnings = solved.warnings;
        current = solved.calibration;
    }
    let Some(Candidate {
        calibration: mut current,
        posed,
        mean_squared_m2,
        warnings: chosen_warnings,
        ..
    }) = best
    else {
        return Err(CalibrationError::NotEnoughMotion("no round ran".into()));
    };
    let residual_rms_cm = (mean_squared_m2.sqrt() * 100.0) as f32;
    warnings.extend(chosen_warnings);
    for offset in &mut current.offsets {
        if offset.pos_local.length() < options.min_offset_m {
            offset.pos_local = Vec3::ZERO;
        }
    }
    let mut proportions = current.proportions(base);
    if let Some(floor_y) = options.floor_y_m {
        set_ankle_height(&mut proportions, &posed, &current, floor_y, &mut warnings);
    }
    current.body = BodyShape::Measured(proportions);
    warnings.extend(bending_warnings(&chains, &posed));
    let frames_used = posed.len();
    if frames_used < SHORT_CAPTURE_FRAMES {
        warnings.push(FitWarning::TooShort {
            secs: frames_used as f32 / 30.0,
        });
    }
    if residual_rms_cm > HIGH_RESIDUAL_CM {
        warnings.push(FitWarning::HighResidual {
            rms_cm: residual_rms_cm,
        });
    }
    Ok(CalibrationFit {
        calibration: current,
        residual_rms_cm,
        frames_used,
        iterations: rounds,
        warnings,
    })
}

/// One tracker frame with the posed joints' world rotations.
struct Posed<'a> {
    trackers: &'a TrackerFrame,
    rot_world: Vec<Quat>,
}

/// The bones between the pelvis and each tracked joint, with the segment each scales with.
struct Chains {
    /// Per role: (the bone's parent joint, its segment, base bone / base segment length).
    bones: [Vec<(usize, Segment, Vec3)>; TrackerRole::COUNT],
    /// The tracked joints.
    tracked: [usize; TrackerRole::COUNT],
    /// Knee and elbow joints (whose local rotation is the bend): lower legs, lower arms.
    knees: Vec<(usize, usize)>,
    elbows: Vec<(usize, usize)>,
}

impl Chains {
    fn of(base: &Skeleton) -> Result<Self, CalibrationError> {
        let tracked =
            tracked_joint_indices(base).map_err(|e| CalibrationError::Skeleton(e.to_string()))?;
        let map = SegmentMap::of(base);
        let lengths = BodyProportions::of_skeleton(base);
        let pelvis = tracked[TrackerRole::Pelvis.index()];
        let mut bones: [Vec<(usize, Segment, Vec3)>; TrackerRole::COUNT] = Default::default();
        for role in TrackerRole::ALL {
            let mut j = tracked[role.index()];
            while j != pelvis {
                let (Some(parent), Some(segment)) = (base.parents()[j], map.segment_of[j]) else {
                    return Err(CalibrationError::Skeleton(format!(
                        "a chain of known segments from the pelvis to {}",
                        base.names()[tracked[role.index()]]
                    )));
                };
                let coef = base.offsets_in_parent()[j] / lengths.get(segment).max(1e-6);
                bones[role.index()].push((parent, segment, coef));
                j = parent;
            }
        }
        let find = |names: [&str; 2]| -> Vec<(usize, usize)> {
            names
                .iter()
                .filter_map(|n| base.index_of(n))
                .filter_map(|j| Some((j, base.parents()[j]?)))
                .collect()
        };
        Ok(Self {
            bones,
            tracked,
            knees: find(["left_lower_leg", "right_lower_leg"]),
            elbows: find(["left_lower_arm", "right_lower_arm"]),
        })
    }
}

/// Contiguous stretches covering at most `max_frames` frames, spread over the capture.
fn stretches(frames: &[TrackerFrame], max_frames: usize) -> Vec<&[TrackerFrame]> {
    if frames.len() <= max_frames {
        return vec![frames];
    }
    let count = (max_frames / STRETCH_FRAMES).max(1);
    let length = max_frames.clamp(1, STRETCH_FRAMES);
    let spacing = (frames.len() - length) as f64 / (count.max(2) - 1) as f64;
    (0..count)
        .map(|k| {
            let start = ((k as f64 * spacing) as usize).min(frames.len() - length);
            &frames[start..start + length]
        })
        .collect()
}

fn pose_stretches<'a>(
    poser: &mut impl BodyPoser,
    calibration: &Calibration,
    stretches: &[&'a [TrackerFrame]],
) -> Result<Vec<Posed<'a>>, CalibrationError> {
    let mut out = Vec::new();
    for stretch in stretches {
        let rotations = poser.pose(calibration, stretch)?;
        for (frame, rot) in stretch.iter().zip(rotations) {
            let pelvis_seen =
                frame.poses[TrackerRole::Pelvis.index()].is_some_and(|p| p.is_finite());
            if let (Some(rot_world), true) = (rot, pelvis_seen) {
                out.push(Posed {
                    trackers: frame,
                    rot_world,
                });
            }
        }
    }
    Ok(out)
}

/// The calibration to start from and regularise toward, its lengths measured (on `base`,
/// before any trunk shape) and its trunk [`FitOptions::trunk`].
fn prior_calibration(
    base: &Skeleton,
    frames: &[TrackerFrame],
    options: &FitOptions,
) -> Result<Calibration, CalibrationError> {
    let body = match options.prior {
        Some(prior) => BodyShape::Measured(prior.proportions(base)),
        None => {
            let base_lengths = BodyProportions::of_skeleton(base);
            let scale = match options.height_m {
                Some(height) => height / base_lengths.height_m(base),
                None => head_height_scale(base, frames, options.floor_y_m.unwrap_or(0.0))?,
            };
            BodyShape::Measured(base_lengths.scaled(scale.clamp(0.5, 1.5)))
        }
    };
    Ok(Calibration {
        body,
        trunk: options.trunk,
        offsets: options
            .prior
            .map_or(Calibration::default().offsets, |p| p.offsets),
    })
}

/// The user's size from the head tracker: its high percentile over the base's head joint.
fn head_height_scale(
    base: &Skeleton,
    frames: &[TrackerFrame],
    floor_y: f32,
) -> Result<f32, CalibrationError> {
    let tracked =
        tracked_joint_indices(base).map_err(|e| CalibrationError::Skeleton(e.to_string()))?;
    let head_rest_y = base.rest_positions_world()[tracked[TrackerRole::Head.index()]].y;
    let mut heights: Vec<f32> = frames
        .iter()
        .filter_map(|f| f.poses[TrackerRole::Head.index()])
        .filter(|p| p.is_finite())
        .map(|p| p.pos_world.y - floor_y)
        .collect();
    if heights.is_empty() || head_rest_y <= 0.1 {
        return Err(CalibrationError::MissingTracker(TrackerRole::Head.name()));
    }
    Ok(percentile(&mut heights, 0.9) / head_rest_y)
}

/// One least-squares round's result.
struct Solved {
    calibration: Calibration,
    residual_rms_cm: f32,
    warnings: Vec<FitWarning>,
}

/// Unknowns: the segment lengths, then each role's position offset in its tracker's frame.
const UNKNOWNS: usize = Segment::COUNT + 3 * TrackerRole::COUNT;

fn offset_column(role: TrackerRole) -> usize {
    Segment::COUNT + 3 * role.index()
}

/// What the ridge terms pull toward: the prior's lengths, and zero position offsets. Not the
/// prior's offsets: a T-pose calibration's absorb every difference between the user's
/// proportions and the base's (measured: 7.9 cm on the reproportioned sample walk), and pulling
/// toward them took the exact-pose fit's segments from 1.1 to 6.3 cm off. Its rotation offsets
/// are kept (they are the T-pose's strength) unless `FitOptions::rotation_offsets`.
struct Prior {
    lengths: BodyProportions,
}

impl Prior {
    fn of(calibration: &Calibration, base: &Skeleton) -> Self {
        Self {
            lengths: calibration.proportions(base),
        }
    }
}

/// The least-squares solution with the priors, their weights times `strength`.
fn regularised_solution(
    data: &NormalEquations,
    prior_terms: &Prior,
    strength: f64,
) -> Result<Vec<f64>, CalibrationError> {
    let prior = &prior_terms.lengths;
    let mut regularised = data.clone();
    let inverse = |s: Segment| 1.0 / f64::from(prior.get(s)).max(1e-3);
    for segment in Segment::ALL {
        let weight = strength * LENGTH_PRIOR_WEIGHT * inverse(segment).powi(2);
        regularised.add_prior(segment.index(), f64::from(prior.get(segment)), weight);
    }
    for (a, b) in SPLITS {
        regularised.add_coupling(
            (a.index(), inverse(a)),
            (b.index(), inverse(b)),
            strength * SPLIT_PRIOR_WEIGHT,
        );
    }
    for k in Segment::COUNT..UNKNOWNS {
        regularised.add_prior(k, 0.0, strength * OFFSET_PRIOR_WEIGHT);
    }
    regularised
        .solve()
        .ok_or_else(|| CalibrationError::NotEnoughMotion("the motion does not fix the body".into()))
}

/// Step 2 of the fit: lengths and position offsets by least squares, rotation offsets by
/// averaging, with the rotations of `posed` fixed.
fn solve(
    chains: &Chains,
    equations: &NormalEquations,
    posed: &[Posed<'_>],
    prior: &Prior,
    current: &Calibration,
    estimate_rotations: bool,
) -> Result<Solved, CalibrationError> {
    let data = equations.scaled(1.0 / equations.rows() as f64);
    // Priors as strong as the model's own error is large: tuned at the residual of exact
    // rotations and tracker noise, and stronger with the square of the misfit when the poses
    // explain the trackers less well (their errors are systematic, not averaged away over
    // frames). Measured on held-out clips: the square halved the offset errors of a linear
    // strengthening (docs/engine.md, Calibration).
    let first = regularised_solution(&data, prior, 1.0)?;
    let misfit = equations.mean_squared_residual(&first) / REFERENCE_MEAN_SQUARED_RESIDUAL_M2;
    let x = if misfit > 1.0 {
        regularised_solution(&data, prior, misfit * misfit)?
    } else {
        first
    };
    let residual_rms_cm = (equations.mean_squared_residual(&x).sqrt() * 100.0) as f32;
    let mut warnings = Vec::new();
    let mut lengths = prior.lengths;
    for segment in Segment::ALL {
        let length_m = x[segment.index()] as f32;
        let (min, max) = segment.range_m();
        if (min..=max).contains(&length_m) {
            lengths.set(segment, length_m);
        } else {
            warnings.push(FitWarning::Implausible { segment, length_m });
        }
    }
    let offsets = std::array::from_fn(|k| {
        let role = TrackerRole::ALL[k];
        let c = offset_column(role);
        let in_tracker = Vec3::new(x[c] as f32, x[c + 1] as f32, x[c + 2] as f32);
        let kept = current.offsets[k].rot_local;
        let rot = if estimate_rotations {
            mean_rotation_offset(chains, posed, role).unwrap_or(kept)
        } else {
            kept
        };
        TrackerOffset::new(rot * in_tracker, rot)
    });
    Ok(Solved {
        calibration: Calibration {
            body: BodyShape::Measured(lengths),
            trunk: current.trunk,
            offsets,
        },
        residual_rms_cm,
        warnings,
    })
}

/// The least-squares rows of every posed frame (an error when there are none).
fn equations_of(chains: &Chains, posed: &[Posed<'_>]) -> Result<NormalEquations, CalibrationError> {
    let mut equations = NormalEquations::new(UNKNOWNS);
    let mut row = [0.0f64; UNKNOWNS];
    for frame in posed {
        add_frame_rows(chains, frame, &mut equations, &mut row);
    }
    if equations.rows() == 0 {
        return Err(CalibrationError::NotEnoughMotion(
            "no frame had the pelvis and another tracker".into(),
        ));
    }
    Ok(equations)
}

/// `calibration` as the unknowns of the least squares: its lengths, then each position offset
/// in its tracker's frame.
fn unknowns_of(calibration: &Calibration, base: &Skeleton) -> Vec<f64> {
    let lengths = calibration.proportions(base);
    let mut x = vec![0.0; UNKNOWNS];
    for segment in Segment::ALL {
        x[segment.index()] = f64::from(lengths.get(segment));
    }
    for role in TrackerRole::ALL {
        let offset = &calibration.offsets[role.index()];
        let in_tracker = offset.rot_local.inverse() * offset.pos_local;
        let c = offset_column(role);
        for i in 0..3 {
            x[c + i] = f64::from(in_tracker[i]);
        }
    }
    x
}

/// A calibration the fit posed the frames with, and how well its body explains the trackers
/// in those poses.
struct Candidate<'a> {
    calibration: Calibration,
    proportions: BodyProportions,
    posed: Vec<Posed<'a>>,
    /// Mean squared tracker residual of this calibration in its own poses, m².
    mean_squared_m2: f64,
    /// The warnings of the solve that found it.
    warnings: Vec<FitWarning>,
}

/// The three rows per tracker (but the pelvis) of one posed frame.
fn add_frame_rows(
    chains: &Chains,
    frame: &Posed<'_>,
    equations: &mut NormalEquations,
    row: &mut [f64; UNKNOWNS],
) {
    let Some(pelvis) = reading(frame.trackers, TrackerRole::Pelvis) else {
        return;
    };
    let pelvis_rot = Mat3::from_quat(pelvis.rot_world);
    for role in TrackerRole::ALL {
        if role == TrackerRole::Pelvis {
            continue;
        }
        let Some(tracker) = reading(frame.trackers, role) else {
            continue;
        };
        let mut columns = [Vec3::ZERO; Segment::COUNT];
        for (parent, segment, coef) in &chains.bones[role.index()] {
            let Some(q) = frame.rot_world.get(*parent) else {
                return;
            };
            columns[segment.index()] += *q * *coef;
        }
        let tracker_rot = Mat3::from_quat(tracker.rot_world);
        let target = tracker.pos_world - pelvis.pos_world;
        for axis in 0..3 {
            row.fill(0.0);
            for (slot, column) in row.iter_mut().zip(&columns) {
                *slot = f64::from(column[axis]);
            }
            let (own, pelvis_col) = (offset_column(role), offset_column(TrackerRole::Pelvis));
            for i in 0..3 {
                row[own + i] = f64::from(tracker_rot.row(axis)[i]);
                row[pelvis_col + i] = -f64::from(pelvis_rot.row(axis)[i]);
            }
            equations.add_row(row, f64::from(target[axis]));
        }
    }
}

/// A finite reading of `role`, if any.
fn reading(frame: &TrackerFrame, role: TrackerRole) -> Option<TrackerPose> {
    frame.poses[role.index()].filter(|p| p.is_finite())
}

/// The mean rotation from the posed joint to its tracker (`joint^-1 * tracker`).
fn mean_rotation_offset(chains: &Chains, posed: &[Posed<'_>], role: TrackerRole) -> Option<Quat> {
    let joint = chains.tracked[role.index()];
    let mut sum = Quat::from_xyzw(0.0, 0.0, 0.0, 0.0);
    let mut first: Option<Quat> = None;
    for frame in posed {
        let (Some(tracker), Some(q)) = (reading(frame.trackers, role), frame.rot_world.get(joint))
        else {
            continue;
        };
        let offset = (q.inverse() * tracker.rot_world).normalize();
        let reference = *first.get_or_insert(offset);
        sum += if offset.dot(reference) < 0.0 {
            -offset
        } else {
            offset
        };
    }
    (sum.length() > 1e-6).then(|| sum.normalize())
}

/// Largest change of any segment length, metres.
fn lengths_moved_m(a: &BodyProportions, b: &BodyProportions) -> f32 {
    Segment::ALL
        .iter()
        .map(|s| (a.get(*s) - b.get(*s)).abs())
        .fold(0.0, f32::max)
}

/// Roles seen in fewer than half the frames.
fn missing_trackers(frames: &[TrackerFrame]) -> Vec<FitWarning> {
    TrackerRole::ALL
        .into_iter()
        .filter(|role| {
            let seen = frames
                .iter()
                .filter(|f| reading(f, *role).is_some())
                .count();
            seen * 2 < frames.len().max(1)
        })
        .map(|role| FitWarning::MissingTracker(role.name()))
        .collect()
}

/// The ankle height from the lowest ankle joints above the floor.
fn set_ankle_height(
    proportions: &mut BodyProportions,
    posed: &[Posed<'_>],
    calibration: &Calibration,
    floor_y: f32,
    warnings: &mut Vec<FitWarning>,
) {
    let mut heights = Vec::new();
    for frame in posed {
        for role in [TrackerRole::LeftAnkle, TrackerRole::RightAnkle] {
            if let Some(tracker) = reading(frame.trackers, role) {
                let joint = calibration.joint_from_tracker(role, &tracker);
                heights.push(joint.pos_world.y - floor_y);
            }
        }
    }
    if heights.is_empty() {
        return;
    }
    let height_m = percentile(&mut heights, ANKLE_HEIGHT_PERCENTILE);
    let (min, max) = Segment::AnkleHeight.range_m();
    if (min..=max).contains(&height_m) {
        proportions.set(Segment::AnkleHeight, height_m);
    } else {
        warnings.push(FitWarning::Implausible {
            segment: Segment::AnkleHeight,
            length_m: height_m,
        });
    }
}

/// Warnings for knees and elbows that barely bent.
fn bending_warnings(chains: &Chains, posed: &[Posed<'_>]) -> Vec<FitWarning> {
    let mut out = Vec::new();
    for (joints, name) in [(&chains.knees, "knees"), (&chains.elbows, "elbows")] {
        let mut ranges = Vec::new();
        for &(j, parent) in joints.iter() {
            let mut angles: Vec<f32> = posed
                .iter()
                .filter_map(|f| bend_deg(f, j, parent))
                .collect();
            if angles.len() >= 2 {
                let low = percentile(&mut angles, 0.05);
                let high = percentile(&mut angles, 0.95);
                ranges.push(high - low);
            }
        }
        let range_deg = ranges.into_iter().fold(f32::MAX, f32::min);
        if range_deg < MIN_BEND_RANGE_DEG {
            out.push(FitWarning::LittleBending {
                joints: name,
                range_deg,
            });
        }
    }
    out
}

/// The bend of joint `j` (its rotation relative to its parent), degrees.
fn bend_deg(frame: &Posed<'_>, j: usize, parent: usize) -> Option<f32> {
    let parent = frame.rot_world.get(parent)?;
    let own = frame.rot_world.get(j)?;
    let local = parent.inverse() * *own;
    Some(2.0 * local.w.abs().min(1.0).acos().to_degrees())
}

/// The `p` quantile (0..1) of `values` (reordered).
fn percentile(values: &mut [f32], p: f32) -> f32 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f32::total_cmp);
    let at = ((values.len() - 1) as f32 * p).round() as usize;
    values[at.min(values.len() - 1)]
}
