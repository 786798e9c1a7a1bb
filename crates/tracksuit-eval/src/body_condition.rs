//! [`BodyCondition`]: what the engine is told about the performer's body.

/// What the engine knows of the body it poses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyCondition {
    /// The clip's own skeleton is the engine's base, with the default calibration (trackers
    /// at the joints): the body handed over, an oracle no user has.
    Given,
    /// The engine poses the character skeleton calibrated from the tracker stream alone, as
    /// `tracksuit convert` would for a user.
    Calibrated(CalibrationSource),
}

/// Where the `calibrated` condition's calibration comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CalibrationSource {
    /// The clip's own motion, as `tracksuit convert` calibrates a log by default:
    /// `tracksuit_engine::fit_calibration` on the stream's 30 fps frames.
    Motion,
    /// A T-pose second synthesised at the clip's start (same offsets and noise as the clip's
    /// trackers) through `Calibration::from_tpose`.
    TPose,
}

impl BodyCondition {
    /// `given` or `calibrated`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Given => "given",
            Self::Calibrated(_) => "calibrated",
        }
    }

    /// Parses `given` or `calibrated` (calibrated from `source`).
    pub fn from_name(name: &str, source: CalibrationSource) -> Option<Self> {
        match name {
            "given" => Some(Self::Given),
            "calibrated" => Some(Self::Calibrated(source)),
            _ => None,
        }
    }
}

impl CalibrationSource {
    /// `motion` or `tpose`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Motion => "motion",
            Self::TPose => "tpose",
        }
    }
}
