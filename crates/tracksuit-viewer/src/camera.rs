//! [`OrbitCamera`]: the viewport's camera, orbiting a target point (drag to orbit, shift-drag
//! or right-drag to pan, scroll to zoom, `F` to frame the character).

use glam::{Mat4, Vec3};

/// Closest and farthest the camera may get to its target, metres.
const DISTANCE_RANGE_M: (f32, f32) = (0.3, 50.0);

/// Steepest look up or down, radians (short of the poles, where the orbit would flip).
const MAX_PITCH: f32 = 1.45;

/// Vertical field of view, radians.
const FOV_Y: f32 = 0.8;

/// A camera looking at `target` from `distance_m` away, turned `yaw` about +Y and tilted
/// `pitch` above the horizon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitCamera {
    /// The point looked at (world, metres).
    pub target: Vec3,
    /// Turn about +Y, radians (0: looking along -Z, from +Z).
    pub yaw: f32,
    /// Height angle above the horizon, radians.
    pub pitch: f32,
    /// Distance from the target, metres.
    pub distance_m: f32,
}

impl Default for OrbitCamera {
    /// A three-quarter view of a standing person at the origin.
    fn default() -> Self {
        Self {
            target: Vec3::new(0.0, 0.95, 0.0),
            yaw: 0.5,
            pitch: 0.2,
            distance_m: 3.6,
        }
    }
}

impl OrbitCamera {
    /// The camera's position (world, metres).
    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + Vec3::new(sy * cp, sp, cy * cp) * self.distance_m
    }

    /// Clip space from world for a viewport of `aspect` (width over height).
    pub fn clip_from_world(&self, aspect: f32) -> Mat4 {
        let view = Mat4::look_at_rh(self.eye(), self.target, Vec3::Y);
        let proj = Mat4::perspective_rh(FOV_Y, aspect.max(1e-3), 0.05, 200.0);
        proj * view
    }

    /// Turns the camera by a drag of `dx`, `dy` points.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx * 0.008;
        self.pitch = (self.pitch + dy * 0.008).clamp(-MAX_PITCH, MAX_PITCH);
    }

    /// Moves the target in the view plane by a drag of `dx`, `dy` points.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        let forward = (self.target - self.eye()).normalize_or_zero();
        let right = forward.cross(Vec3::Y).normalize_or_zero();
        let up = right.cross(forward);
        let scale = self.distance_m * 0.0015;
        self.target += (-right * dx + up * dy) * scale;
    }

    /// Zooms by `steps` scroll steps (positive: closer).
    pub fn zoom(&mut self, steps: f32) {
        let (min, max) = DISTANCE_RANGE_M;
        self.distance_m = (self.distance_m * (-steps * 0.1).exp()).clamp(min, max);
    }

    /// Looks at the middle of `points` from far enough to see them all (keeps the direction).
    pub fn frame(&mut self, points: &[Vec3]) {
        let finite = points.iter().filter(|p| p.is_finite());
        let (min, max) = finite.fold(
            (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        if min.x > max.x {
            return;
        }
        self.target = (min + max) / 2.0;
        let radius = ((max - min).length() / 2.0).max(0.25);
        let (lo, hi) = DISTANCE_RANGE_M;
        self.distance_m = (radius / (FOV_Y / 2.0).tan() * 1.3).clamp(lo, hi);
    }

    /// Moves the target's floor position a `fraction` of the way to `point`'s (follows a
    /// walking character, keeping the height and the view direction).
    pub fn follow(&mut self, point: Vec3, fraction: f32) {
        if point.is_finite() {
            let f = fraction.clamp(0.0, 1.0);
            self.target.x += (point.x - self.target.x) * f;
            self.target.z += (point.z - self.target.z) * f;
        }
    }

    /// Where `point` lands in a viewport of `width` x `height` pixels (origin top left), if in
    /// front of the camera.
    pub fn project(&self, point: Vec3, width: f32, height: f32) -> Option<(f32, f32)> {
        let clip = self.clip_from_world(width / height.max(1.0)) * point.extend(1.0);
        if clip.w <= 1e-6 {
            return None;
        }
        let ndc = clip.truncate() / clip.w;
        Some(((ndc.x + 1.0) / 2.0 * width, (1.0 - ndc.y) / 2.0 * height))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_target_projects_to_the_middle_and_framing_sees_every_point() {
        let mut camera = OrbitCamera::default();
        let (x, y) = camera.project(camera.target, 800.0, 600.0).unwrap();
        assert!((x - 400.0).abs() < 1e-3 && (y - 300.0).abs() < 1e-3);
        let points = [Vec3::new(5.0, 0.0, 5.0), Vec3::new(7.0, 1.8, 5.5)];
        camera.frame(&points);
        for p in points {
            let (x, y) = camera.project(p, 800.0, 600.0).unwrap();
            assert!(
                (0.0..800.0).contains(&x) && (0.0..600.0).contains(&y),
                "{p} at {x}, {y}"
            );
        }
    }

    #[test]
    fn orbit_pan_and_zoom_stay_in_bounds() {
        let mut camera = OrbitCamera::default();
        camera.orbit(0.0, 1e6);
        assert!(camera.pitch <= MAX_PITCH);
        camera.zoom(1e3);
        assert!(camera.distance_m >= DISTANCE_RANGE_M.0);
        camera.zoom(-1e3);
        assert!(camera.distance_m <= DISTANCE_RANGE_M.1);
        let before = camera.target;
        camera.pan(100.0, 0.0);
        assert!((camera.target - before).length() > 0.0);
        assert!(
            (camera.target.y - before.y).abs() < 1e-4,
            "a sideways pan stays level"
        );
        camera.frame(&[Vec3::NAN]);
        assert!(camera.target.is_finite());
        let height = camera.target.y;
        camera.follow(Vec3::new(10.0, 5.0, -4.0), 1.0);
        assert_eq!(camera.target, Vec3::new(10.0, height, -4.0));
        camera.follow(Vec3::NAN, 0.5);
        assert!(camera.target.is_finite());
    }
}
