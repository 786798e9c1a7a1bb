//! [`ScreenshotPlan`]: `--screenshot PATH --frames N` draws N frames, saves the window as a
//! PNG and beside it a JSON file of where the tracked joints and the tracker devices landed in
//! the image (physical pixels), so a test can check the picture against the pose.

use std::collections::BTreeMap;
use std::path::PathBuf;

use glam::Vec3;
use serde::Serialize;
use tracksuit_trackers::TrackerRole;

use crate::camera::OrbitCamera;
use crate::engine_worker::Snapshot;

/// What to capture, and what the last drawn frame showed.
#[derive(Debug, Clone)]
pub struct ScreenshotPlan {
    /// The PNG to write (the JSON goes beside it, `.json`).
    pub path: PathBuf,
    /// Frames drawn (with the engine running) before the capture.
    pub frames: u64,
    /// Draw without the character (a reference frame for the test).
    pub hide_body: bool,
    /// Draw without the ghost of the true pose.
    pub hide_ghost: bool,
    requested: bool,
    points: Points,
    frame_ms: FrameTimes,
}

/// Percentiles of the time between drawn frames, milliseconds.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct FrameTimes {
    /// Frames measured.
    pub frames: usize,
    /// Median.
    pub p50: f32,
    /// 90th percentile.
    pub p90: f32,
    /// 99th percentile.
    pub p99: f32,
}

impl FrameTimes {
    /// The percentiles of `intervals_ms` (NaN-free; empty gives zeros).
    pub fn of(intervals_ms: &[f32]) -> Self {
        let mut sorted: Vec<f32> = intervals_ms
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .collect();
        sorted.sort_by(f32::total_cmp);
        let at = |q: f32| {
            sorted
                .get(((sorted.len() as f32 - 1.0) * q).round().max(0.0) as usize)
                .copied()
                .unwrap_or(0.0)
        };
        Self {
            frames: sorted.len(),
            p50: at(0.5),
            p90: at(0.9),
            p99: at(0.99),
        }
    }
}

/// Where things landed in the image, physical pixels from the top left.
#[derive(Debug, Clone, Default, Serialize)]
struct Points {
    /// The joints under the trackers, by role name.
    joints: BTreeMap<String, [f32; 2]>,
    /// The tracker devices, by role name.
    trackers: BTreeMap<String, [f32; 2]>,
    /// The viewport: left, top, right, bottom.
    viewport: [f32; 4],
}

/// The sidecar file.
#[derive(Serialize)]
struct Sidecar<'a> {
    width: usize,
    height: usize,
    hide_body: bool,
    frame_ms: FrameTimes,
    #[serde(flatten)]
    points: &'a Points,
}

impl ScreenshotPlan {
    /// A capture to `path` after `frames` frames.
    pub fn new(path: PathBuf, frames: u64, hide_body: bool, hide_ghost: bool) -> Self {
        Self {
            path,
            frames,
            hide_body,
            hide_ghost,
            requested: false,
            points: Points::default(),
            frame_ms: FrameTimes::default(),
        }
    }

    /// Keeps the frame times measured up to the capture.
    pub fn set_frame_times(&mut self, frame_ms: FrameTimes) {
        self.frame_ms = frame_ms;
    }

    /// True once, when `frames_drawn` reaches the plan's frames.
    pub fn due(&mut self, frames_drawn: u64) -> bool {
        let due = !self.requested && frames_drawn >= self.frames;
        self.requested |= due;
        due
    }

    /// Records where this frame's joints (`tracked`: each role's joint in the snapshot's
    /// skeleton; and the middle of the head, `head_centre`) and trackers land in the viewport `rect` (points) at `pixels_per_point`.
    pub fn note_viewport(
        &mut self,
        rect: egui::Rect,
        pixels_per_point: f32,
        camera: &OrbitCamera,
        snapshot: &Snapshot,
        tracked: Option<[usize; TrackerRole::COUNT]>,
        head_centre: Option<Vec3>,
    ) {
        let to_pixels = |p: Vec3| {
            camera
                .project(p, rect.width(), rect.height())
                .map(|(x, y)| {
                    [
                        (rect.left() + x) * pixels_per_point,
                        (rect.top() + y) * pixels_per_point,
                    ]
                })
        };
        let mut points = Points {
            viewport: [rect.left(), rect.top(), rect.right(), rect.bottom()]
                .map(|v| v * pixels_per_point),
            ..Points::default()
        };
        for role in TrackerRole::ALL {
            let at = tracked
                .and_then(|t| snapshot.frame.joints_world.get(t[role.index()]))
                .and_then(|j| to_pixels(j.pos_world));
            if let Some(at) = at {
                points.joints.insert(role.name().to_owned(), at);
            }
            if let Some(at) = snapshot.readings[role.index()].and_then(|r| to_pixels(r.pos_world)) {
                points.trackers.insert(role.name().to_owned(), at);
            }
        }
        if let Some(at) = head_centre.and_then(to_pixels) {
            points.joints.insert("head_centre".to_owned(), at);
        }
        self.points = points;
    }
}

/// Writes the image as PNG and the sidecar JSON.
pub fn save_screenshot(plan: &ScreenshotPlan, image: &egui::ColorImage) -> anyhow::Result<()> {
    let [width, height] = image.size;
    let rgba: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
    let png = image::RgbaImage::from_raw(width as u32, height as u32, rgba)
        .ok_or_else(|| anyhow::anyhow!("the screenshot's pixels do not fill {width} x {height}"))?;
    png.save(&plan.path)?;
    let sidecar = Sidecar {
        width,
        height,
        hide_body: plan.hide_body,
        frame_ms: plan.frame_ms,
        points: &plan.points,
    };
    let t = plan.frame_ms;
    println!(
        "frame time over {} frames ({width} x {height}): p50 {:.1} ms, p90 {:.1} ms, p99 {:.1} ms",
        t.frames, t.p50, t.p90, t.p99
    );
    std::fs::write(
        plan.path.with_extension("json"),
        serde_json::to_string_pretty(&sidecar)?,
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_of_frame_times() {
        let times: Vec<f32> = (1..=100).map(|k| k as f32).collect();
        let t = FrameTimes::of(&times);
        assert_eq!((t.frames, t.p50, t.p90, t.p99), (100, 51.0, 90.0, 99.0));
        assert_eq!(FrameTimes::of(&[f32::NAN]).frames, 0);
    }
}
