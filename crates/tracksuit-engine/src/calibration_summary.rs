//! [`Calibration::summary_lines`]: what a calibration says about the user, in words.

use tracksuit_math::Skeleton;
use tracksuit_trackers::TrackerRole;

use crate::{BodyShape, Calibration, Segment};

impl Calibration {
    /// Height, every segment length and every tracker offset, one line each, for people
    /// (what `tracksuit calibrate` prints).
    pub fn summary_lines(&self, base: &Skeleton) -> Vec<String> {
        let proportions = self.proportions(base);
        let how = match self.body {
            BodyShape::AsBase => "the base skeleton as it is",
            BodyShape::Scaled(_) => "the base skeleton scaled uniformly",
            BodyShape::Measured(_) => "measured segment by segment",
        };
        let mut lines = vec![format!(
            "height: {:.1} cm ({how})",
            self.height_m(base) * 100.0
        )];
        if self.trunk.is_some() {
            lines.push(
                "  hips, shoulders and spine joints placed by the body models' trunk shape".into(),
            );
        }
        for segment in Segment::ALL {
            lines.push(format!(
                "  {:<15} {:6.1} cm",
                segment.label(),
                proportions.get(segment) * 100.0
            ));
        }
        for role in TrackerRole::ALL {
            let offset = &self.offsets[role.index()];
            let p = offset.pos_local * 1000.0;
            // The rotation's angle, 0..180 degrees (either sign of the quaternion).
            let angle_deg = 2.0 * offset.rot_local.w.abs().min(1.0).acos().to_degrees();
            lines.push(format!(
                "  tracker {:<12} offset ({:6.1}, {:6.1}, {:6.1}) mm, turned {:5.1} deg",
                role.name(),
                p.x,
                p.y,
                p.z,
                angle_deg
            ));
        }
        lines
    }
}
