//! [`SceneBuilder`]: one engine [`Snapshot`] and the user's settings as a [`SceneDraw`]: the
//! skinned body, the ghost, the contact shadow, the six tracker devices with their axes, and a
//! line from a device to the joint it drives where the two disagree.

use glam::{Mat3, Quat, Vec3};
use tracksuit_engine::TrackerStatus;
use tracksuit_math::Skeleton;
use tracksuit_mocap::virtual_trackers::tracked_joint_indices;
use tracksuit_trackers::{TrackerPose, TrackerRole};

use crate::engine_worker::Snapshot;
use crate::renderer::{FlatVertex, Globals, SceneDraw, skin_matrices};
use crate::viewer_state::ViewerState;

/// A tracker device's size (x, y, z), metres: a Vive tracker is about 10 cm across.
const DEVICE_SIZE_M: Vec3 = Vec3::new(0.07, 0.03, 0.05);

/// Length of a device's axes, metres.
const AXIS_M: f32 = 0.09;

/// A device further than this from its joint gets a link line, metres.
const LINK_MIN_M: f32 = 0.02;

/// The mannequin's colour (linear RGBA).
const BODY_COLOR: [f32; 4] = [0.62, 0.42, 0.26, 1.0];

/// The true pose's ghost (RGBA, translucent blue).
const GHOST_COLOR: [f32; 4] = [0.3, 0.6, 1.0, 0.3];

/// The IK-only engine's ghost (RGBA, translucent magenta).
const IK_ONLY_COLOR: [f32; 4] = [0.95, 0.3, 0.8, 0.3];

/// Builds frames for one skeleton (the engine's calibrated one).
pub struct SceneBuilder {
    rest_world: Vec<Vec3>,
    tracked: Option<[usize; TrackerRole::COUNT]>,
    /// The head joint (at the neck's top) and the head's end.
    head: Option<(usize, usize)>,
    mesh_version: u64,
}

impl SceneBuilder {
    /// For `skeleton`, whose mannequin was uploaded as `mesh_version`.
    pub fn new(skeleton: &Skeleton, mesh_version: u64) -> Self {
        Self {
            rest_world: skeleton.rest_positions_world(),
            tracked: tracked_joint_indices(skeleton).ok(),
            head: skeleton.index_of("head").zip(skeleton.index_of("head_end")),
            mesh_version,
        }
    }

    /// Each role's joint in the skeleton, if it has them all.
    pub fn tracked(&self) -> Option<[usize; TrackerRole::COUNT]> {
        self.tracked
    }

    /// The middle of the head (between its joint at the neck's top and its end) in `snapshot`.
    pub fn head_centre(&self, snapshot: &Snapshot) -> Option<Vec3> {
        let (head, end) = self.head?;
        let joints = &snapshot.frame.joints_world;
        Some((joints.get(head)?.pos_world + joints.get(end)?.pos_world) / 2.0)
    }

    /// The frame to draw in a viewport of `aspect` (width over height).
    pub fn build(&self, snapshot: &Snapshot, state: &ViewerState, aspect: f32) -> SceneDraw {
        let joints = &snapshot.frame.joints_world;
        let pelvis = joints.first().map_or(Vec3::ZERO, |j| j.pos_world);
        let globals = Globals {
            clip_from_world: state.camera.clip_from_world(aspect).to_cols_array_2d(),
            light_dir: Vec3::new(0.4, 1.0, 0.3).normalize().extend(0.0).to_array(),
            body_color: BODY_COLOR,
            shadow: [pelvis.x, pelvis.z, 0.45, 0.5],
        };
        let truth = snapshot.truth.as_ref().filter(|_| state.show_truth);
        let ik_only = snapshot.ik_only.as_ref().filter(|_| state.show_ik_only);
        let ghosts = [(truth, GHOST_COLOR), (ik_only, IK_ONLY_COLOR)]
            .into_iter()
            .filter_map(|(joints, color)| Some((skin_matrices(&self.rest_world, joints?), color)))
            .collect();
        let (mut triangles, mut lines) = (Vec::new(), Vec::new());
        if state.show_trackers {
            self.add_trackers(snapshot, &mut triangles, &mut lines);
        }
        SceneDraw {
            globals,
            skin: skin_matrices(&self.rest_world, joints),
            ghosts,
            triangles,
            lines,
            show_body: state.show_body,
            mesh_version: self.mesh_version,
        }
    }

    fn add_trackers(
        &self,
        snapshot: &Snapshot,
        triangles: &mut Vec<FlatVertex>,
        lines: &mut Vec<FlatVertex>,
    ) {
        for role in TrackerRole::ALL {
            let Some(reading) = snapshot.readings[role.index()].filter(TrackerPose::is_finite)
            else {
                continue;
            };
            let color = status_color(snapshot.frame.trackers[role.index()]);
            add_box(triangles, reading.pos_world, reading.rot_world, color);
            add_axes(lines, reading.pos_world, reading.rot_world);
            let joint = self
                .tracked
                .and_then(|t| snapshot.frame.joints_world.get(t[role.index()]))
                .map(|j| j.pos_world);
            if let Some(joint) = joint.filter(|j| j.distance(reading.pos_world) > LINK_MIN_M) {
                add_line(lines, reading.pos_world, joint, [1.0, 0.85, 0.1, 1.0]);
            }
        }
    }
}

/// A device's colour by how the engine used its reading.
fn status_color(status: TrackerStatus) -> [f32; 4] {
    match status {
        TrackerStatus::Ok => [0.15, 0.8, 0.35, 1.0],
        TrackerStatus::Held => [1.0, 0.6, 0.1, 1.0],
        TrackerStatus::Lost => [0.9, 0.15, 0.15, 1.0],
    }
}

fn add_line(lines: &mut Vec<FlatVertex>, a: Vec3, b: Vec3, color: [f32; 4]) {
    lines.push(FlatVertex {
        position: a.to_array(),
        color,
    });
    lines.push(FlatVertex {
        position: b.to_array(),
        color,
    });
}

fn add_axes(lines: &mut Vec<FlatVertex>, at: Vec3, rot: Quat) {
    let axes = Mat3::from_quat(rot);
    let colors = [
        [1.0, 0.2, 0.2, 1.0],
        [0.2, 1.0, 0.2, 1.0],
        [0.3, 0.5, 1.0, 1.0],
    ];
    for (k, color) in colors.into_iter().enumerate() {
        add_line(lines, at, at + axes.col(k) * AXIS_M, color);
    }
}

/// A box of [`DEVICE_SIZE_M`] at `at`, turned by `rot`, lit by its face's normal.
fn add_box(triangles: &mut Vec<FlatVertex>, at: Vec3, rot: Quat, color: [f32; 4]) {
    let half = DEVICE_SIZE_M / 2.0;
    // Each face: its normal axis and sign, then its four corners in order.
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let mut n = [0.0f32; 3];
            n[axis] = sign;
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let quad = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(a, b)| {
                let mut p = n;
                p[u] = a;
                p[v] = b;
                at + rot * (Vec3::from_array(p) * half)
            });
            let light = 0.6 + 0.4 * (rot * Vec3::from_array(n)).y.max(0.0);
            let shade = [
                color[0] * light,
                color[1] * light,
                color[2] * light,
                color[3],
            ];
            for k in [0, 1, 2, 0, 2, 3] {
                triangles.push(FlatVertex {
                    position: quad[k].to_array(),
                    color: shade,
                });
            }
        }
    }
}
