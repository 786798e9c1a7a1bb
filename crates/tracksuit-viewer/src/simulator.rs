//! [`Simulator`]: a motion clip driving six virtual trackers, with the noise, offsets and
//! dropped trackers a user sets, so the reconstruction's error shows with no hardware.

use rand::SeedableRng;
use rand::rngs::StdRng;
use tracksuit_math::{JointTransform, Pose, forward_kinematics};
use tracksuit_mocap::Clip;
use tracksuit_mocap::virtual_trackers::{tracked_joint_indices, trackers_at_joints};
use tracksuit_trackers::{TrackerFrame, TrackerNoise, TrackerOffset, TrackerRole};

use crate::timeline_source::{Dropouts, TimelineSource};

/// What the user set on the simulator's trackers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulatorSettings {
    /// White position noise per reading and axis, millimetres (standard deviation).
    pub noise_mm: f32,
    /// White rotation noise per reading and axis, degrees (standard deviation).
    pub noise_deg: f32,
    /// Rigid tracker-to-joint offset per tracker and axis, millimetres (standard deviation).
    pub offset_mm: f32,
    /// Rigid rotation offset per tracker and axis, degrees (standard deviation).
    pub offset_deg: f32,
}

impl Default for SimulatorSettings {
    /// `tracksuit eval`'s noisy trackers.
    fn default() -> Self {
        Self {
            noise_mm: 5.0,
            noise_deg: 1.0,
            offset_mm: 10.0,
            offset_deg: 3.0,
        }
    }
}

/// A clip's virtual trackers at any time.
pub struct Simulator {
    name: String,
    clip: Clip,
    tracked: [usize; TrackerRole::COUNT],
    settings: SimulatorSettings,
    offsets: [TrackerOffset; TrackerRole::COUNT],
    dropouts: Dropouts,
    rng: StdRng,
}

impl Simulator {
    /// A simulator of `clip` (on the character's joints) called `clip_name`; an error names a
    /// missing tracked joint.
    pub fn new(
        clip: Clip,
        clip_name: &str,
        settings: SimulatorSettings,
    ) -> Result<Self, tracksuit_math::MissingJoint> {
        let tracked = tracked_joint_indices(&clip.skeleton)?;
        let mut simulator = Self {
            name: format!("simulator: {clip_name}"),
            clip,
            tracked,
            settings,
            offsets: [TrackerOffset::IDENTITY; TrackerRole::COUNT],
            dropouts: Dropouts::default(),
            rng: StdRng::seed_from_u64(0),
        };
        simulator.set_settings(settings);
        Ok(simulator)
    }

    /// The clip.
    pub fn clip(&self) -> &Clip {
        &self.clip
    }

    /// The settings in effect.
    pub fn settings(&self) -> SimulatorSettings {
        self.settings
    }

    /// New settings; the offsets are drawn again when their spread changed.
    pub fn set_settings(&mut self, settings: SimulatorSettings) {
        let fresh = settings.offset_mm != self.settings.offset_mm
            || settings.offset_deg != self.settings.offset_deg
            || self.offsets == [TrackerOffset::IDENTITY; TrackerRole::COUNT];
        self.settings = settings;
        if fresh {
            let (pos_m, rot_rad) = (settings.offset_mm * 1e-3, settings.offset_deg.to_radians());
            self.offsets =
                std::array::from_fn(|_| TrackerOffset::random(pos_m, rot_rad, &mut self.rng));
        }
    }

    /// The clip's true pose at `clip_secs` (clamped into the clip).
    pub fn pose_at(&self, clip_secs: f32) -> Option<Pose> {
        self.clip.sample(clip_secs)
    }

    /// The clip's true joints at `clip_secs`.
    pub fn joints_at(&self, clip_secs: f32) -> Option<Vec<JointTransform>> {
        Some(forward_kinematics(
            &self.clip.skeleton,
            &self.pose_at(clip_secs)?,
        ))
    }
}

impl TimelineSource for Simulator {
    fn name(&self) -> &str {
        &self.name
    }

    fn duration_secs(&self) -> f32 {
        self.clip.duration_secs()
    }

    /// The trackers' readings at stream time `stream_secs`, showing the clip at `clip_secs`:
    /// offsets and noise applied, dropped trackers left out.
    fn frame(&mut self, stream_secs: f64, clip_secs: f32) -> TrackerFrame {
        let mut frame = TrackerFrame::empty(stream_secs);
        let Some(world) = self.joints_at(clip_secs) else {
            return frame;
        };
        let noise = TrackerNoise::new(
            self.settings.noise_mm * 1e-3,
            self.settings.noise_deg.to_radians(),
        );
        let poses = trackers_at_joints(&world, &self.tracked);
        for (role, pose) in TrackerRole::ALL.into_iter().zip(poses) {
            let worn = self.offsets[role.index()].apply(pose);
            frame.set_pose(role, Some(noise.apply(worn, &mut self.rng)));
        }
        self.dropouts.apply(frame)
    }

    fn truth_at(&self, clip_secs: f32) -> Option<Vec<JointTransform>> {
        self.joints_at(clip_secs)
    }

    fn simulates(&self) -> bool {
        true
    }

    fn set_simulator(&mut self, settings: SimulatorSettings) {
        self.set_settings(settings);
    }

    fn dropouts(&mut self) -> &mut Dropouts {
        &mut self.dropouts
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use tracksuit_math::character;

    fn still_clip() -> Clip {
        let skeleton = character::skeleton();
        let poses = (0..31)
            .map(|k| Pose::rest(skeleton.len(), Vec3::new(0.0, 0.95, k as f32 * 0.01)))
            .collect();
        Clip {
            skeleton,
            fps: 30.0,
            poses,
        }
    }

    #[test]
    fn exact_settings_put_the_trackers_on_the_joints_and_a_drop_leaves_one_out() {
        let exact = SimulatorSettings {
            noise_mm: 0.0,
            noise_deg: 0.0,
            offset_mm: 0.0,
            offset_deg: 0.0,
        };
        let mut sim = Simulator::new(still_clip(), "a still clip", exact).unwrap();
        let frame = sim.frame(0.0, 0.5);
        let world = sim.joints_at(0.5).unwrap();
        let tracked = tracked_joint_indices(&sim.clip().skeleton).unwrap();
        for role in TrackerRole::ALL {
            let pose = frame.pose(role).unwrap();
            assert!((pose.pos_world - world[tracked[role.index()]].pos_world).length() < 1e-6);
        }
        sim.dropouts().drop_for(TrackerRole::LeftWrist, 1.0, 0.5);
        assert!(sim.frame(1.2, 0.5).pose(TrackerRole::LeftWrist).is_none());
        assert!(sim.frame(1.6, 0.5).pose(TrackerRole::LeftWrist).is_some());
    }

    #[test]
    fn noise_and_offsets_move_the_readings_by_about_their_spread() {
        let mut sim =
            Simulator::new(still_clip(), "a still clip", SimulatorSettings::default()).unwrap();
        let world = sim.joints_at(0.0).unwrap();
        let head = tracked_joint_indices(&sim.clip().skeleton).unwrap()[TrackerRole::Head.index()];
        let apart: f32 = (0..200)
            .map(|k| {
                let frame = sim.frame(k as f64 / 90.0, 0.0);
                (frame.pose(TrackerRole::Head).unwrap().pos_world - world[head].pos_world).length()
            })
            .sum::<f32>()
            / 200.0;
        assert!(
            (0.002..0.06).contains(&apart),
            "head tracker {apart} m from its joint"
        );
    }
}
