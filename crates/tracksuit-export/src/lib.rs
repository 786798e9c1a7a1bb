//! Character animation export: glTF 2.0 (`.glb`, `.gltf`) with the project's own skinned
//! mannequin, and BVH.
//!
//! - [`Animation`]: a character animation at a fixed rate in flat arrays (the converter's
//!   output in memory); [`Animation::push`] rejects poses of the wrong size or with
//!   non-finite numbers.
//! - [`mannequin`]: the project's mesh, generated for any proportions of the skeleton
//!   (`assets/mannequin/mannequin.glb` is the default character's, made by
//!   `cargo run -p tracksuit-export --example make_mannequin`).
//! - [`GltfWriter`], [`glb_bytes`], [`gltf_json_embedded`]: glTF 2.0 that passes the Khronos
//!   glTF-Validator with no errors or warnings; [`bvh_string`]: BVH through `tracksuit-bvh`.
//! - [`write_animation`]: any of them to a file, atomically (temporary name, then rename).
//! - [`read_glb_animation`], [`read_animation_file`]: files back into an [`Animation`].
//!
//! `docs/export.md` says what the files contain and how to check them.

#![warn(missing_docs)]

mod animation;
mod bvh_out;
mod capsule;
mod error;
mod format;
mod gltf_read;
mod gltf_write;
mod mannequin;
mod mesh;
mod write;

pub use animation::{Animation, hip_height_m, rest_pose_animation};
pub use bvh_out::{animation_from_bvh, animation_to_bvh, bvh_string};
pub use error::ExportError;
pub use format::OutputFormat;
pub use gltf_read::{read_animation_file, read_glb_animation};
pub use gltf_write::{GltfWriter, glb_bytes, gltf_json_embedded};
pub use mannequin::{MANNEQUIN_COLOR, mannequin};
pub use mesh::SkinnedMesh;
pub use write::{write_animation, write_animation_with_mesh};
