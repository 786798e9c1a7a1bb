//! [`CalibratedBody`]: the skeleton a calibrated engine poses for a performer, so that a model
//! can be trained on what it meets in use.
//!
//! The engine never sees the performer's skeleton: it poses the character's bones with the
//! segment lengths a calibration measured ([`BodyProportions`] applied to the character), and
//! tells the model that skeleton's measurements. A copy built with a `CalibratedBody` keeps its
//! trackers and targets from the performer's own skeleton (the truth), and records beside them
//! the skeleton the engine would pose: the performer's nine segment lengths, each off by a
//! normal error like a fit's, on the character's bone directions.

use rand::Rng;
use rand_distr::StandardNormal;

use tracksuit_math::{BodyProportions, Segment, Skeleton, character};

/// How the calibrated skeleton of a copy is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibratedBody {
    /// Standard deviation of each segment length's error (metres; the motion fit's mean error
    /// is 1.4-2.4 cm per segment on held-out bodies).
    pub length_sigma_m: f32,
}

impl CalibratedBody {
    /// The largest error drawn, in standard deviations.
    const CLAMP_SIGMAS: f32 = 3.0;

    /// The skeleton a calibration of `performer` gives: its segment lengths with random errors,
    /// on the character's bones. Lengths stay within each segment's plausible range.
    pub fn skeleton<R: Rng>(&self, performer: &Skeleton, rng: &mut R) -> Skeleton {
        let truth = BodyProportions::of_skeleton(performer);
        let mut lengths = *truth.lengths_m();
        for (segment, length) in Segment::ALL.iter().zip(lengths.iter_mut()) {
            let unit: f32 = rng.sample(StandardNormal);
            let (lo, hi) = segment.range_m();
            let drawn =
                *length + unit.clamp(-Self::CLAMP_SIGMAS, Self::CLAMP_SIGMAS) * self.length_sigma_m;
            *length = drawn.clamp(lo, hi);
        }
        BodyProportions::from_lengths(lengths).apply(&character::skeleton())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn exact_lengths_give_the_performers_segments_on_the_characters_bones() {
        let base = character::skeleton();
        let offsets = base.offsets_in_parent().iter().map(|o| *o * 1.1).collect();
        let performer = base.with_offsets(offsets).unwrap();
        let body = CalibratedBody {
            length_sigma_m: 0.0,
        };
        let posed = body.skeleton(&performer, &mut rand::rngs::StdRng::seed_from_u64(1));
        let (want, got) = (
            BodyProportions::of_skeleton(&performer),
            BodyProportions::of_skeleton(&posed),
        );
        for (w, g) in want.lengths_m().iter().zip(got.lengths_m()) {
            assert!((w - g).abs() < 1e-4, "{w} vs {g}");
        }
    }

    #[test]
    fn errors_have_about_the_asked_spread() {
        let performer = character::skeleton();
        let truth = BodyProportions::of_skeleton(&performer);
        let body = CalibratedBody {
            length_sigma_m: 0.02,
        };
        let mut rng = rand::rngs::StdRng::seed_from_u64(2);
        let mut sq = 0.0;
        let mut n = 0;
        for _ in 0..200 {
            let got = BodyProportions::of_skeleton(&body.skeleton(&performer, &mut rng));
            for (t, g) in truth.lengths_m().iter().zip(got.lengths_m()) {
                sq += (t - g).powi(2);
                n += 1;
            }
        }
        let rms = (sq / n as f32).sqrt();
        assert!((0.015..0.025).contains(&rms), "rms error {rms} m");
    }
}
