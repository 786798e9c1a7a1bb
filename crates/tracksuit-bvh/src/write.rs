//! [`to_string`] and [`write_file`]: [`Bvh`] to BVH text.

use std::fmt::Write as _;
use std::path::Path;

use crate::bvh::Bvh;
use crate::error::BvhError;
use crate::joint::BvhJoint;

/// Writes `bvh` as BVH text, tab-indented, with `\n` line endings.
///
/// Numbers are written in plain decimal (never with an exponent), as the shortest text that
/// reads back to the same `f32`; magnitudes below 1e-9 are written as `0`. Joints are written
/// depth-first from each root, children in index order; frame values follow their joints, so
/// a `Bvh` whose joints are not already in that order reads back reordered but equivalent.
/// A joint whose parent is not an earlier joint is written as a root. Only complete frames
/// in `values` are written. Joint names have line breaks and tabs replaced by `_`.
/// Use [`Bvh::validate`] first (as [`write_file`] does) to make sure the text reads back.
pub fn to_string(bvh: &Bvh) -> String {
    let order = depth_first_order(&bvh.joints);
    let mut out = String::with_capacity(64 * bvh.joints.len() + 10 * bvh.values.len());
    out.push_str("HIERARCHY\n");
    write_hierarchy(&bvh.joints, &order, &mut out);
    write_motion(bvh, &order, &mut out);
    out
}

/// Validates `bvh` and writes it to `path` atomically: the text goes to a temporary file in
/// the same directory, which is flushed to disk (`fsync`) and renamed over `path`.
///
/// Errors name `path`. The directory is also synced, best effort.
pub fn write_file(bvh: &Bvh, path: &Path) -> Result<(), BvhError> {
    bvh.validate()?;
    let text = to_string(bvh);
    tracksuit_fs::write_atomically(path, text.as_bytes()).map_err(|source| BvhError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// One step of the depth-first walk: entering a joint or leaving it.
#[derive(Clone, Copy)]
enum Visit {
    /// Entering joint `.0` at depth `.1`.
    Enter(usize, usize),
    /// Leaving joint `.0` at depth `.1`.
    Leave(usize, usize),
}

/// The enter/leave sequence of a depth-first walk over all joints.
fn depth_first_order(joints: &[BvhJoint]) -> Vec<Visit> {
    let mut children = vec![Vec::new(); joints.len()];
    let mut roots = Vec::new();
    for (index, joint) in joints.iter().enumerate() {
        match joint
            .parent
            .filter(|&parent| parent < index)
            .and_then(|parent| children.get_mut(parent))
        {
            Some(siblings) => siblings.push(index),
            None => roots.push(index),
        }
    }
    let mut stack: Vec<Visit> = roots
        .iter()
        .rev()
        .map(|&root| Visit::Enter(root, 0))
        .collect();
    let mut order = Vec::with_capacity(2 * joints.len());
    while let Some(visit) = stack.pop() {
        order.push(visit);
        if let Visit::Enter(index, depth) = visit {
            stack.push(Visit::Leave(index, depth));
            let kids = children.get(index).map(Vec::as_slice).unwrap_or_default();
            stack.extend(
                kids.iter()
                    .rev()
                    .map(|&child| Visit::Enter(child, depth + 1)),
            );
        }
    }
    order
}

/// Writes the `ROOT` / `JOINT` blocks.
fn write_hierarchy(joints: &[BvhJoint], order: &[Visit], out: &mut String) {
    for &visit in order {
        match visit {
            Visit::Enter(index, depth) => {
                if let Some(joint) = joints.get(index) {
                    write_joint_header(joint, index, depth, out);
                }
            }
            Visit::Leave(index, depth) => {
                if let Some(end) = joints.get(index).and_then(|joint| joint.end_site) {
                    indent(out, depth + 1);
                    out.push_str("End Site\n");
                    indent(out, depth + 1);
                    out.push_str("{\n");
                    write_offset(end, depth + 2, out);
                    indent(out, depth + 1);
                    out.push_str("}\n");
                }
                indent(out, depth);
                out.push_str("}\n");
            }
        }
    }
}

/// Writes `ROOT name` / `JOINT name`, `{`, `OFFSET` and `CHANNELS`.
fn write_joint_header(joint: &BvhJoint, index: usize, depth: usize, out: &mut String) {
    indent(out, depth);
    out.push_str(if depth == 0 { "ROOT " } else { "JOINT " });
    out.push_str(&clean_name(&joint.name, index));
    out.push('\n');
    indent(out, depth);
    out.push_str("{\n");
    write_offset(joint.offset, depth + 1, out);
    indent(out, depth + 1);
    let _ = write!(out, "CHANNELS {}", joint.channels.len());
    for channel in &joint.channels {
        out.push(' ');
        out.push_str(channel.keyword());
    }
    out.push('\n');
}

/// Writes an `OFFSET x y z` line.
fn write_offset(offset: glam::Vec3, depth: usize, out: &mut String) {
    indent(out, depth);
    out.push_str("OFFSET");
    for value in offset.to_array() {
        out.push(' ');
        write_number(value, out);
    }
    out.push('\n');
}

/// The name as it can be written on one line; `joint<index>` if it is blank.
fn clean_name(name: &str, index: usize) -> String {
    let cleaned: String = name
        .trim()
        .chars()
        .map(|c| {
            if c.is_whitespace() && c != ' ' {
                '_'
            } else {
                c
            }
        })
        .collect();
    if cleaned.is_empty() {
        format!("joint{index}")
    } else {
        cleaned
    }
}

/// Writes `MOTION`, the header and one line per complete frame.
fn write_motion(bvh: &Bvh, order: &[Visit], out: &mut String) {
    let channel_count = bvh.channel_count();
    let frame_count = match bvh.values.len().checked_div(channel_count) {
        Some(complete) => complete.min(bvh.frame_count),
        None => bvh.frame_count,
    };
    let _ = write!(
        out,
        "MOTION\nFrames: {frame_count}\nFrame Time: {}\n",
        bvh.frame_time_secs
    );
    let spans = written_value_spans(bvh, order);
    for frame in 0..frame_count {
        if channel_count > 0 {
            let row = bvh
                .values
                .get(frame * channel_count..(frame + 1) * channel_count)
                .unwrap_or_default();
            write_frame(row, &spans, out);
        }
    }
}

/// For each joint in written order, the range of its values within a frame.
fn written_value_spans(bvh: &Bvh, order: &[Visit]) -> Vec<std::ops::Range<usize>> {
    let mut starts = Vec::with_capacity(bvh.joints.len());
    let mut start = 0;
    for joint in &bvh.joints {
        starts.push(start..start + joint.channels.len());
        start += joint.channels.len();
    }
    order
        .iter()
        .filter_map(|visit| match visit {
            Visit::Enter(index, _) => starts.get(*index).cloned(),
            Visit::Leave(..) => None,
        })
        .collect()
}

/// Writes one frame line, joint by joint in written order.
fn write_frame(row: &[f32], spans: &[std::ops::Range<usize>], out: &mut String) {
    let mut first = true;
    for span in spans {
        for &value in row.get(span.clone()).unwrap_or_default() {
            if !first {
                out.push(' ');
            }
            first = false;
            write_number(value, out);
        }
    }
    out.push('\n');
}

/// Writes a number in plain decimal, shortest round-trip form; tiny magnitudes as `0`.
fn write_number(value: f32, out: &mut String) {
    if value.abs() < 1e-9 {
        out.push('0');
    } else {
        let _ = write!(out, "{value}");
    }
}

/// Writes `depth` tabs.
fn indent(out: &mut String, depth: usize) {
    out.extend(std::iter::repeat_n('\t', depth));
}
