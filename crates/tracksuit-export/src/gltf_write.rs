//! [`GltfWriter`]: an [`Animation`] with a [`SkinnedMesh`] as glTF 2.0, streamed.
//!
//! The document: one node per joint (named as the skeleton's joints, rest translations, no
//! rotation: the character's joint frames are world-aligned in its rest pose), the skinned mesh
//! on its own root node, a skin with inverse bind matrices over every joint, one material, and
//! one animation (`LINEAR`, one key per frame at the animation's rate) with a rotation channel
//! on every joint and a translation channel on the root. Key times are `frame / fps` seconds.
//!
//! The binary buffer is laid out before anything is written, so the JSON (which states every
//! length) comes first and the data then streams from the animation's arrays: writing needs no
//! copy of the animation, and a `.gltf` streams its base64 data URI the same way.

use std::io::{self, Write};

use serde_json::{Value, json};

use crate::{Animation, ExportError, SkinnedMesh};

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_BYTE: u32 = 5121;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;
const GLB_MAGIC: u32 = 0x4654_6C67;
const GLB_JSON: u32 = 0x4E4F_534A;
const GLB_BIN: u32 = 0x004E_4942;
/// The text that stands for the data URI while the `.gltf` JSON is serialised.
const URI_PLACEHOLDER: &str = "@tracksuit-buffer@";

/// The buffer views, in buffer order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum View {
    Positions,
    Normals,
    Joints,
    Weights,
    Indices,
    InverseBind,
    Times,
    Rotations,
    RootTranslations,
}

const VIEWS: [View; 9] = [
    View::Positions,
    View::Normals,
    View::Joints,
    View::Weights,
    View::Indices,
    View::InverseBind,
    View::Times,
    View::Rotations,
    View::RootTranslations,
];

/// A prepared glTF document: checked inputs, buffer layout and JSON, ready to stream.
pub struct GltfWriter<'a> {
    animation: &'a Animation,
    mesh: &'a SkinnedMesh,
    wide_joints: bool,
    wide_indices: bool,
    /// `(offset, length)` of each view of [`VIEWS`], lengths before padding to 4 bytes.
    views: Vec<(usize, usize)>,
    buffer_len: usize,
}

/// The `.glb` bytes of `animation` on `mesh` (see [`GltfWriter`]).
pub fn glb_bytes(animation: &Animation, mesh: &SkinnedMesh) -> Result<Vec<u8>, ExportError> {
    let writer = GltfWriter::new(animation, mesh)?;
    let mut out = Vec::with_capacity(writer.glb_len()? as usize);
    writer.write_glb(&mut out).map_err(io_in_memory)?;
    Ok(out)
}

/// The `.gltf` text of `animation` on `mesh`, its buffer embedded as a base64 data URI.
pub fn gltf_json_embedded(
    animation: &Animation,
    mesh: &SkinnedMesh,
) -> Result<String, ExportError> {
    let writer = GltfWriter::new(animation, mesh)?;
    let mut out = Vec::new();
    writer.write_gltf_embedded(&mut out).map_err(io_in_memory)?;
    String::from_utf8(out).map_err(|e| io_in_memory(io::Error::new(io::ErrorKind::InvalidData, e)))
}

fn io_in_memory(source: io::Error) -> ExportError {
    ExportError::Io {
        path: "<memory>".into(),
        source,
    }
}

fn pad4(n: usize) -> usize {
    n.div_ceil(4) * 4
}

impl<'a> GltfWriter<'a> {
    /// Checks the animation (at least one frame) and the mesh (valid, skinned to the
    /// animation's skeleton) and lays out the buffer.
    pub fn new(animation: &'a Animation, mesh: &'a SkinnedMesh) -> Result<Self, ExportError> {
        if animation.is_empty() {
            return Err(ExportError::EmptyAnimation);
        }
        let joints = animation.skeleton().len();
        mesh.validate(joints)?;
        let wide_joints = joints > 256;
        let wide_indices = mesh.vertex_count() >= 65535;
        let mut writer = Self {
            animation,
            mesh,
            wide_joints,
            wide_indices,
            views: Vec::new(),
            buffer_len: 0,
        };
        let mut offset = 0;
        for view in VIEWS {
            let len = writer.view_len(view);
            writer.views.push((offset, len));
            offset += pad4(len);
        }
        writer.buffer_len = offset;
        Ok(writer)
    }

    fn view_len(&self, view: View) -> usize {
        let v = self.mesh.vertex_count();
        let j = self.animation.skeleton().len();
        let f = self.animation.len();
        match view {
            View::Positions | View::Normals => 12 * v,
            View::Joints => (if self.wide_joints { 8 } else { 4 }) * v,
            View::Weights => 16 * v,
            View::Indices => (if self.wide_indices { 4 } else { 2 }) * self.mesh.indices.len(),
            View::InverseBind => 64 * j,
            View::Times => 4 * f,
            View::Rotations => 16 * f * j,
            View::RootTranslations => 12 * f,
        }
    }

    /// Size of the binary buffer in bytes.
    pub fn buffer_len(&self) -> usize {
        self.buffer_len
    }

    /// Size of the `.glb` file in bytes; errors past the format's 4 GiB limit.
    pub fn glb_len(&self) -> Result<u64, ExportError> {
        let total = 12 + 8 + pad4(self.json(None).len()) as u64 + 8 + self.buffer_len as u64;
        if total > u64::from(u32::MAX) {
            return Err(ExportError::TooLarge {
                format: "GLB",
                bytes: total,
            });
        }
        Ok(total)
    }

    /// Writes the `.glb` (12-byte header, JSON chunk, BIN chunk).
    pub fn write_glb(&self, out: &mut impl Write) -> io::Result<()> {
        let mut json = self.json(None).into_bytes();
        json.resize(pad4(json.len()), b' ');
        let total = 12 + 8 + json.len() + 8 + self.buffer_len;
        let total = u32::try_from(total).map_err(|_| io::Error::other("GLB over 4 GiB"))?;
        for word in [GLB_MAGIC, 2, total, json.len() as u32, GLB_JSON] {
            out.write_all(&word.to_le_bytes())?;
        }
        out.write_all(&json)?;
        out.write_all(&(self.buffer_len as u32).to_le_bytes())?;
        out.write_all(&GLB_BIN.to_le_bytes())?;
        self.write_buffer(out)
    }

    /// Writes the `.gltf` JSON with the buffer as a base64 data URI.
    pub fn write_gltf_embedded(&self, out: &mut impl Write) -> io::Result<()> {
        let text = self.json(Some(URI_PLACEHOLDER));
        let (head, tail) = text
            .split_once(URI_PLACEHOLDER)
            .ok_or_else(|| io::Error::other("data URI placeholder lost"))?;
        out.write_all(head.as_bytes())?;
        out.write_all(b"data:application/octet-stream;base64,")?;
        {
            let mut encoder = base64::write::EncoderWriter::new(
                &mut *out,
                &base64::engine::general_purpose::STANDARD,
            );
            self.write_buffer(&mut encoder)?;
            encoder.finish()?;
        }
        out.write_all(tail.as_bytes())?;
        out.write_all(b"\n")
    }

    /// Streams the binary buffer, each view padded with zeros to 4 bytes.
    fn write_buffer(&self, out: &mut impl Write) -> io::Result<()> {
        let mut chunk = Vec::with_capacity(1 << 16);
        for (view, &(_, len)) in VIEWS.iter().zip(&self.views) {
            self.view_bytes(*view, &mut chunk, out)?;
            flush_chunk(&mut chunk, out)?;
            chunk.resize(pad4(len) - len, 0);
            flush_chunk(&mut chunk, out)?;
        }
        Ok(())
    }

    /// Appends one view's bytes to `chunk`, flushing it to `out` as it fills.
    fn view_bytes(&self, view: View, chunk: &mut Vec<u8>, out: &mut impl Write) -> io::Result<()> {
        let m = self.mesh;
        let a = self.animation;
        let mut put = |bytes: &[u8], chunk: &mut Vec<u8>| -> io::Result<()> {
            chunk.extend_from_slice(bytes);
            if chunk.len() >= 1 << 16 {
                flush_chunk(chunk, out)
            } else {
                Ok(())
            }
        };
        match view {
            View::Positions => m
                .positions
                .iter()
                .flatten()
                .try_for_each(|x| put(&x.to_le_bytes(), chunk)),
            View::Normals => m
                .normals
                .iter()
                .flatten()
                .try_for_each(|x| put(&x.to_le_bytes(), chunk)),
            View::Joints if self.wide_joints => m
                .joints
                .iter()
                .flatten()
                .try_for_each(|x| put(&x.to_le_bytes(), chunk)),
            View::Joints => m
                .joints
                .iter()
                .flatten()
                .try_for_each(|x| put(&[*x as u8], chunk)),
            View::Weights => m
                .weights
                .iter()
                .flatten()
                .try_for_each(|x| put(&x.to_le_bytes(), chunk)),
            View::Indices if self.wide_indices => m
                .indices
                .iter()
                .try_for_each(|x| put(&x.to_le_bytes(), chunk)),
            View::Indices => m
                .indices
                .iter()
                .try_for_each(|x| put(&(*x as u16).to_le_bytes(), chunk)),
            View::InverseBind => inverse_bind_matrices(a)
                .iter()
                .flatten()
                .try_for_each(|x| put(&x.to_le_bytes(), chunk)),
            View::Times => (0..a.len()).try_for_each(|k| put(&key_time(a, k).to_le_bytes(), chunk)),
            View::Rotations => (0..a.skeleton().len()).try_for_each(|j| {
                a.joint_rotations(j)
                    .flatten()
                    .try_for_each(|x| put(&x.to_le_bytes(), chunk))
            }),
            View::RootTranslations => a
                .root_positions()
                .iter()
                .flatten()
                .try_for_each(|x| put(&x.to_le_bytes(), chunk)),
        }
    }

    /// The document's JSON; `uri` names the buffer (a `.gltf`), `None` for a `.glb`'s BIN chunk.
    fn json(&self, uri: Option<&str>) -> String {
        let doc = self.document(uri);
        // Serialising a `Value` built from finite numbers and strings cannot fail.
        serde_json::to_string(&doc).unwrap_or_default()
    }

    fn document(&self, uri: Option<&str>) -> Value {
        let a = self.animation;
        let joints = a.skeleton().len();
        let mut nodes = joint_nodes(a);
        nodes.push(json!({ "name": "mannequin", "mesh": 0, "skin": 0 }));
        let mut buffer = json!({ "byteLength": self.buffer_len });
        if let Some(uri) = uri {
            buffer["uri"] = json!(uri);
        }
        json!({
            "asset": { "version": "2.0", "generator": concat!("tracksuit-export ", env!("CARGO_PKG_VERSION")) },
            "scene": 0,
            "scenes": [{ "name": "tracksuit", "nodes": [joints, 0] }],
            "nodes": nodes,
            "meshes": [{
                "name": "mannequin",
                "primitives": [{
                    "attributes": { "POSITION": 0, "NORMAL": 1, "JOINTS_0": 2, "WEIGHTS_0": 3 },
                    "indices": 4,
                    "material": 0,
                    "mode": 4
                }]
            }],
            "materials": [{
                "name": "mannequin",
                "pbrMetallicRoughness": { "baseColorFactor": self.mesh.base_color, "metallicFactor": 0.0, "roughnessFactor": 0.6 }
            }],
            "skins": [{ "name": "tracksuit", "inverseBindMatrices": 5, "skeleton": 0, "joints": (0..joints).collect::<Vec<_>>() }],
            "animations": [self.animation_json()],
            "accessors": self.accessors(),
            "bufferViews": self.buffer_views(),
            "buffers": [buffer]
        })
    }

    fn animation_json(&self) -> Value {
        let joints = self.animation.skeleton().len();
        let samplers: Vec<Value> = (0..=joints)
            .map(|k| json!({ "input": 6, "output": 7 + k, "interpolation": "LINEAR" }))
            .collect();
        let mut channels: Vec<Value> = (0..joints)
            .map(|j| json!({ "sampler": j, "target": { "node": j, "path": "rotation" } }))
            .collect();
        channels.push(json!({ "sampler": joints, "target": { "node": 0, "path": "translation" } }));
        json!({ "name": "tracksuit", "samplers": samplers, "channels": channels, "extras": { "fps": self.animation.fps() } })
    }

    fn accessors(&self) -> Vec<Value> {
        let a = self.animation;
        let m = self.mesh;
        let (v, f, joints) = (m.vertex_count(), a.len(), a.skeleton().len());
        let (lo, hi) = m.bounds();
        let joint_type = if self.wide_joints {
            UNSIGNED_SHORT
        } else {
            UNSIGNED_BYTE
        };
        let index_type = if self.wide_indices {
            UNSIGNED_INT
        } else {
            UNSIGNED_SHORT
        };
        let mut out = vec![
            json!({ "bufferView": 0, "componentType": FLOAT, "count": v, "type": "VEC3", "min": lo, "max": hi }),
            json!({ "bufferView": 1, "componentType": FLOAT, "count": v, "type": "VEC3" }),
            json!({ "bufferView": 2, "componentType": joint_type, "count": v, "type": "VEC4" }),
            json!({ "bufferView": 3, "componentType": FLOAT, "count": v, "type": "VEC4" }),
            json!({ "bufferView": 4, "componentType": index_type, "count": m.indices.len(), "type": "SCALAR" }),
            json!({ "bufferView": 5, "componentType": FLOAT, "count": joints, "type": "MAT4" }),
            json!({ "bufferView": 6, "componentType": FLOAT, "count": f, "type": "SCALAR",
                    "min": [key_time(a, 0)], "max": [key_time(a, f - 1)] }),
        ];
        for j in 0..joints {
            out.push(json!({ "bufferView": 7, "byteOffset": 16 * f * j, "componentType": FLOAT, "count": f, "type": "VEC4" }));
        }
        out.push(json!({ "bufferView": 8, "componentType": FLOAT, "count": f, "type": "VEC3" }));
        out
    }

    fn buffer_views(&self) -> Vec<Value> {
        VIEWS
            .iter()
            .zip(&self.views)
            .map(|(view, &(offset, len))| {
                let mut v = json!({ "buffer": 0, "byteOffset": offset, "byteLength": len });
                match view {
                    View::Positions | View::Normals | View::Joints | View::Weights => {
                        v["target"] = json!(ARRAY_BUFFER)
                    }
                    View::Indices => v["target"] = json!(ELEMENT_ARRAY_BUFFER),
                    _ => {}
                }
                v
            })
            .collect()
    }
}

fn flush_chunk(chunk: &mut Vec<u8>, out: &mut impl Write) -> io::Result<()> {
    out.write_all(chunk)?;
    chunk.clear();
    Ok(())
}

/// Key time of frame `k` in seconds.
fn key_time(animation: &Animation, k: usize) -> f32 {
    (k as f64 / f64::from(animation.fps())) as f32
}

/// One glTF node per joint: name, rest translation, children.
fn joint_nodes(animation: &Animation) -> Vec<Value> {
    let skeleton = animation.skeleton();
    (0..skeleton.len())
        .map(|j| {
            let mut node = json!({ "name": skeleton.names()[j], "translation": skeleton.offsets_in_parent()[j].to_array() });
            let children: Vec<usize> = skeleton.children(j).collect();
            if !children.is_empty() {
                node["children"] = json!(children);
            }
            node
        })
        .collect()
}

/// Column-major inverse bind matrices: joint frames are world-aligned at rest, so each is a
/// translation by minus the joint's rest position.
fn inverse_bind_matrices(animation: &Animation) -> Vec<[f32; 16]> {
    animation
        .skeleton()
        .rest_positions_world()
        .iter()
        .map(|p| glam::Mat4::from_translation(-*p).to_cols_array())
        .collect()
}
