//! [`read_glb_animation`]: a glTF's skin and first animation back into an [`Animation`].
//!
//! Reads what [`crate::GltfWriter`] writes, and other files of the same shape: the skeleton is
//! the first skin's joints (in skin order, which must be parents-first), with each joint node's
//! translation as its offset; the animation is the first one, one key per frame at a fixed
//! rate (`LINEAR` or `STEP`), rotation channels on any joints (others keep their node rotation)
//! and a translation channel on the root only. Scale channels are ignored.

use std::collections::HashMap;
use std::path::Path;

use base64::Engine as _;
use glam::{Quat, Vec3};
use gltf::animation::util::ReadOutputs;
use gltf::animation::{Interpolation, Property};
use tracksuit_math::{Pose, Skeleton};

use crate::{Animation, ExportError};

/// Frame rate assumed for a one-key animation without a stated rate.
const SINGLE_KEY_FPS: f32 = 30.0;

/// Reads an animation from `.glb` bytes or `.gltf` text with embedded (data URI) buffers.
pub fn read_glb_animation(bytes: &[u8]) -> Result<Animation, ExportError> {
    let gltf = gltf::Gltf::from_slice(bytes)?;
    let buffers = load_buffers(&gltf)?;
    let skin = gltf
        .document
        .skins()
        .next()
        .ok_or_else(|| unsupported("no skin"))?;
    let (skeleton, node_to_joint, rest_rot) = skin_skeleton(&gltf.document, &skin)?;
    let anim = gltf
        .document
        .animations()
        .next()
        .ok_or_else(|| unsupported("no animation"))?;
    let tracks = read_tracks(&anim, &buffers, &node_to_joint)?;
    let fps = frame_rate(&tracks.times, stated_fps(&anim))?;
    let mut animation = Animation::new(skeleton, fps)?;
    animation.reserve(tracks.times.len());
    let root_rest = animation.skeleton().offsets_in_parent()[0];
    for k in 0..tracks.times.len() {
        let rot_local = (0..rest_rot.len())
            .map(|j| {
                tracks
                    .rotations
                    .get(&j)
                    .and_then(|r| r.get(k))
                    .map_or(rest_rot[j], |q| Quat::from_array(*q))
            })
            .collect();
        let root_pos_world = tracks
            .root
            .as_ref()
            .and_then(|r| r.get(k))
            .map_or(root_rest, |p| Vec3::from_array(*p));
        animation.push(&Pose {
            rot_local,
            root_pos_world,
        })?;
    }
    Ok(animation)
}

/// Reads an animation from a `.glb`, `.gltf` (embedded buffers) or `.bvh` file.
pub fn read_animation_file(path: &Path) -> Result<Animation, ExportError> {
    let io = |source| ExportError::Io {
        path: path.to_path_buf(),
        source,
    };
    match crate::OutputFormat::from_path(path) {
        Some(crate::OutputFormat::Bvh) => {
            crate::animation_from_bvh(&tracksuit_bvh::read_file(path)?)
        }
        Some(_) => read_glb_animation(&std::fs::read(path).map_err(io)?),
        None => Err(ExportError::UnknownFormat(path.to_path_buf())),
    }
}

fn unsupported(what: impl Into<String>) -> ExportError {
    ExportError::UnsupportedGltf(what.into())
}

fn load_buffers(gltf: &gltf::Gltf) -> Result<Vec<Vec<u8>>, ExportError> {
    gltf.document
        .buffers()
        .map(|buffer| match buffer.source() {
            gltf::buffer::Source::Bin => gltf
                .blob
                .clone()
                .ok_or_else(|| unsupported("GLB has no BIN chunk")),
            gltf::buffer::Source::Uri(uri) => decode_data_uri(uri),
        })
        .collect()
}

fn decode_data_uri(uri: &str) -> Result<Vec<u8>, ExportError> {
    let data = uri
        .strip_prefix("data:")
        .and_then(|rest| rest.split_once(";base64,"))
        .map(|(_, data)| data)
        .ok_or_else(|| unsupported("only embedded (base64 data URI) buffers are read"))?;
    base64::engine::general_purpose::STANDARD
        .decode(data)
        .map_err(|e| unsupported(format!("bad base64 buffer: {e}")))
}

/// A skin as a skeleton: the skeleton, glTF node index to joint index, each joint's node rotation.
type SkinSkeleton = (Skeleton, HashMap<usize, usize>, Vec<Quat>);

fn skin_skeleton(doc: &gltf::Document, skin: &gltf::Skin) -> Result<SkinSkeleton, ExportError> {
    let mut parent_of = HashMap::new();
    for node in doc.nodes() {
        for child in node.children() {
            parent_of.insert(child.index(), node.index());
        }
    }
    let joints: Vec<gltf::Node> = skin.joints().collect();
    let node_to_joint: HashMap<usize, usize> = joints
        .iter()
        .enumerate()
        .map(|(j, n)| (n.index(), j))
        .collect();
    let mut names = Vec::new();
    let mut parents = Vec::new();
    let mut offsets = Vec::new();
    let mut rest_rot = Vec::new();
    for (j, node) in joints.iter().enumerate() {
        names.push(
            node.name()
                .map_or_else(|| format!("joint_{j}"), str::to_string),
        );
        parents.push(
            parent_of
                .get(&node.index())
                .and_then(|p| node_to_joint.get(p))
                .copied(),
        );
        let (t, r, _) = node.transform().decomposed();
        offsets.push(Vec3::from_array(t));
        rest_rot.push(Quat::from_array(r));
    }
    Ok((
        Skeleton::new(names, parents, offsets)?,
        node_to_joint,
        rest_rot,
    ))
}

/// Key times and the sampled values per joint.
struct Tracks {
    times: Vec<f32>,
    rotations: HashMap<usize, Vec<[f32; 4]>>,
    root: Option<Vec<[f32; 3]>>,
}

fn read_tracks(
    anim: &gltf::Animation,
    buffers: &[Vec<u8>],
    node_to_joint: &HashMap<usize, usize>,
) -> Result<Tracks, ExportError> {
    let mut tracks = Tracks {
        times: Vec::new(),
        rotations: HashMap::new(),
        root: None,
    };
    for channel in anim.channels() {
        let Some(&joint) = node_to_joint.get(&channel.target().node().index()) else {
            continue;
        };
        if channel.sampler().interpolation() == Interpolation::CubicSpline {
            return Err(unsupported("CUBICSPLINE samplers"));
        }
        let reader = channel.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
        let times: Vec<f32> = reader
            .read_inputs()
            .ok_or_else(|| unsupported("unreadable key times"))?
            .collect();
        if tracks.times.is_empty() {
            tracks.times = times;
        } else if times != tracks.times {
            return Err(unsupported("channels with different key times"));
        }
        let n = tracks.times.len();
        match (channel.target().property(), reader.read_outputs()) {
            (Property::Rotation, Some(ReadOutputs::Rotations(r))) => {
                tracks
                    .rotations
                    .insert(joint, checked_len(r.into_f32().collect(), n)?);
            }
            (Property::Translation, Some(ReadOutputs::Translations(t))) if joint == 0 => {
                tracks.root = Some(checked_len(t.collect(), n)?);
            }
            (Property::Translation, _) => {
                return Err(unsupported(
                    "translation animated on a joint other than the root",
                ));
            }
            (Property::Scale | Property::MorphTargetWeights, _) => {}
            _ => return Err(unsupported("unreadable sampler output")),
        }
    }
    if tracks.times.is_empty() {
        return Err(unsupported(
            "the animation has no keys on the skin's joints",
        ));
    }
    Ok(tracks)
}

fn checked_len<T>(values: Vec<T>, n: usize) -> Result<Vec<T>, ExportError> {
    if values.len() == n {
        Ok(values)
    } else {
        Err(unsupported(format!(
            "{} values for {n} key times",
            values.len()
        )))
    }
}

fn stated_fps(anim: &gltf::Animation) -> Option<f32> {
    let raw = anim.extras().as_ref()?;
    let value: serde_json::Value = serde_json::from_str(raw.get()).ok()?;
    value.get("fps")?.as_f64().map(|f| f as f32)
}

/// The rate of evenly spaced key times (within 1 % of a frame), else an error.
fn frame_rate(times: &[f32], stated: Option<f32>) -> Result<f32, ExportError> {
    let (Some(first), Some(last)) = (times.first(), times.last()) else {
        return Err(unsupported("no key times"));
    };
    if times.len() < 2 {
        return Ok(stated.unwrap_or(SINGLE_KEY_FPS));
    }
    let span = f64::from(last - first);
    let fps = (times.len() - 1) as f64 / span;
    if !(fps.is_finite() && fps > 0.0) {
        return Err(unsupported("key times do not increase"));
    }
    for (k, t) in times.iter().enumerate() {
        if (f64::from(t - first) - k as f64 / fps).abs() > 0.01 / fps {
            return Err(unsupported(format!(
                "key {k} at {t} s is off the fixed rate of {fps:.3} fps"
            )));
        }
    }
    // Prefer the exact stated rate when the keys agree with it.
    Ok(stated
        .filter(|s| (f64::from(*s) - fps).abs() < 1e-3 * fps)
        .unwrap_or(fps as f32))
}
