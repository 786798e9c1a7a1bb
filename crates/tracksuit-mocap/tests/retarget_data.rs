//! Retargeting checks on the shared motion data (skipped with a message when it is absent).

use std::path::PathBuf;

use glam::Vec3;
use tracksuit_bvh::Bvh;
use tracksuit_math::{character, forward_kinematics};
use tracksuit_mocap::{
    Retargeter, SourceRig, bvh_files, shared_data_dir, source_transforms_world, tpose,
};

fn data_split(set: &str, split: &str) -> Option<PathBuf> {
    let Some(dir) = shared_data_dir() else {
        tracksuit_testkit::skip(
            "TRACKSUIT_DATA (or ~/.cache/tracksuit-data) not found; run ../shared/data/unpack.sh",
        );
        return None;
    };
    Some(dir.join(set).join(split))
}

fn load(paths: &[PathBuf]) -> Vec<(String, Bvh)> {
    paths
        .iter()
        .map(|p| {
            (
                p.display().to_string(),
                tracksuit_bvh::read_file(p).expect("shared data parses"),
            )
        })
        .collect()
}

fn pick(dir: &std::path::Path, every: usize) -> Vec<PathBuf> {
    bvh_files(dir).into_iter().step_by(every).collect()
}

/// Re-derives the Bandai Namco T-pose frames from standing starts and checks the rig's table.
#[test]
fn bandai_alignment_matches_derivation() {
    let Some(dir) = data_split("bandai-namco", "train") else {
        return;
    };
    let starts: Vec<PathBuf> = bvh_files(&dir)
        .into_iter()
        .filter(|p| {
            p.file_name().is_some_and(|n| {
                n.to_string_lossy().contains("walk_") && n.to_string_lossy().ends_with("_001.bvh")
            })
        })
        .collect();
    assert!(
        starts.len() >= 10,
        "expected walk clips in {}",
        dir.display()
    );
    let clips: Vec<Bvh> = load(&starts).into_iter().map(|(_, b)| b).collect();
    let rig = SourceRig::bandai_namco();
    let derived = tpose::derive_tpose_frames(&rig, &clips);
    assert_eq!(derived.len(), 21);
    for (name, q, votes) in derived {
        assert!(
            votes * 3 >= clips.len() * 2,
            "{name}: only {votes}/{} clips agree",
            clips.len()
        );
        assert!(
            q.dot(rig.tpose_frame(&name)).abs() > 1.0 - 1e-5,
            "{name}: derived {q:?}, table {:?}",
            rig.tpose_frame(&name)
        );
    }
}

/// Worst position error (m) of mapped joints and worst bone-direction error (rad) of one clip.
fn retarget_errors(
    rig: &SourceRig,
    name: &str,
    bvh: &Bvh,
    exclude_below: Option<&str>,
) -> (f32, f32) {
    let retargeter = Retargeter::new(rig, bvh, name).expect("rig fits");
    let clip = retargeter.retarget(bvh);
    let skeleton = &clip.skeleton;
    let excluded = |j: usize| {
        let Some(root) = exclude_below.and_then(|n| skeleton.index_of(n)) else {
            return false;
        };
        let mut k = Some(j);
        while let Some(i) = k {
            if i == root {
                return true;
            }
            k = skeleton.parents()[i];
        }
        false
    };
    let (mut worst_pos, mut worst_dir) = (0.0f32, 0.0f32);
    for frame in (0..clip.len()).step_by(7) {
        let ours = forward_kinematics(skeleton, &clip.poses[frame]);
        let theirs = source_transforms_world(bvh, frame, rig.metres_per_unit).expect("frame");
        for (j, src) in retargeter.source_of().iter().enumerate() {
            let Some(s) = *src else { continue };
            if !excluded(j) {
                worst_pos = worst_pos.max((ours[j].pos_world - theirs[s].0).length());
            }
            let (Some(p), Some(sp)) = (
                skeleton.parents()[j],
                skeleton.parents()[j].and_then(|p| retargeter.source_of()[p]),
            ) else {
                continue;
            };
            let (a, b) = (
                ours[j].pos_world - ours[p].pos_world,
                theirs[s].0 - theirs[sp].0,
            );
            if a.length() > 1e-3 && b.length() > 1e-3 {
                worst_dir = worst_dir.max(a.angle_between(b));
            }
        }
    }
    (worst_pos, worst_dir)
}

#[test]
fn bandai_retargeting_lands_on_source_joints() {
    let Some(dir) = data_split("bandai-namco", "test") else {
        return;
    };
    let rig = SourceRig::bandai_namco();
    for (name, bvh) in load(&pick(&dir, 15)) {
        let (pos, dir) = retarget_errors(&rig, &name, &bvh, None);
        assert!(
            pos < 1e-3,
            "{name}: mapped joint {:.2} mm from the source",
            pos * 1e3
        );
        assert!(dir < 1e-3, "{name}: bone direction off by {dir} rad");
    }
}

/// Mixamo's `Spine1` is folded into `spine`: joints above it match within 1 mm, and every
/// bone points where the source bone points; below it only the spine chord length differs.
#[test]
fn mixamo_retargeting_lands_on_source_joints() {
    let Some(dir) = data_split("mixamo", "test") else {
        return;
    };
    let rig = SourceRig::mixamo();
    for (name, bvh) in load(&pick(&dir, 2)) {
        let (pos, dir) = retarget_errors(&rig, &name, &bvh, Some("chest"));
        assert!(
            pos < 1e-3,
            "{name}: mapped joint {:.2} mm from the source",
            pos * 1e3
        );
        assert!(dir < 2e-3, "{name}: bone direction off by {dir} rad");
    }
}

/// In the T-pose built from each source: head up, arms out, feet forward, palms down.
fn check_tpose(name: &str, rig: &SourceRig, bvh: &Bvh) {
    let retargeter = Retargeter::new(rig, bvh, name).expect("rig fits");
    let pos = retargeter.source_tpose_positions();
    let canonical = character::skeleton();
    let at = |joint: &str| -> Vec3 {
        let j = canonical.index_of(joint).expect("character joint");
        pos[retargeter.source_of()[j].expect("mapped")]
    };
    let deg = |a: Vec3, b: Vec3| a.angle_between(b).to_degrees();
    assert!(
        deg(at("head") - at("neck"), Vec3::Y) < 10.0,
        "{name}: head not up"
    );
    assert!(
        deg(at("chest") - at("pelvis"), Vec3::Y) < 1.0,
        "{name}: trunk not up"
    );
    for (side, out) in [("left", Vec3::X), ("right", Vec3::NEG_X)] {
        assert!(
            deg(
                at(&format!("{side}_hand")) - at(&format!("{side}_upper_arm")),
                out
            ) < 1.0,
            "{name}: {side} arm"
        );
        assert!(
            deg(
                at(&format!("{side}_foot")) - at(&format!("{side}_upper_leg")),
                Vec3::NEG_Y
            ) < 1.0,
            "{name}: {side} leg"
        );
        let foot = at(&format!("{side}_toes")) - at(&format!("{side}_foot"));
        assert!(
            deg(Vec3::new(foot.x, 0.0, foot.z), Vec3::Z) < 1.0,
            "{name}: {side} foot not forward"
        );
    }
    if rig.kind == tracksuit_mocap::RigKind::Mixamo {
        // Palms down: the palm's normal, (middle base - wrist) x (index base - pinky base) for the
        // left hand and the mirror for the right, points down.
        for (side, sign) in [("left", -1.0), ("right", 1.0)] {
            let across = at(&format!("{side}_index_1")) - at(&format!("{side}_pinky_1"));
            let along = at(&format!("{side}_middle_1")) - at(&format!("{side}_hand"));
            let normal = across.cross(along) * sign;
            assert!(
                deg(normal, Vec3::NEG_Y) < 30.0,
                "{name}: {side} palm normal {normal:?}"
            );
        }
    }
}

#[test]
fn tpose_from_each_source_is_upright_with_palms_down() {
    for (set, rig, every) in [
        ("bandai-namco", SourceRig::bandai_namco(), 40),
        ("mixamo", SourceRig::mixamo(), 3),
    ] {
        let Some(dir) = data_split(set, "test") else {
            return;
        };
        for (name, bvh) in load(&pick(&dir, every)) {
            check_tpose(&name, &rig, &bvh);
        }
    }
}

/// Bandai has no fingers, so its palms are checked in motion: arms hanging at the start of a
/// walk, the palm (the hand's -Y axis in the character's convention) faces the thigh.
#[test]
fn bandai_palms_face_the_body_when_arms_hang() {
    let Some(dir) = data_split("bandai-namco", "train") else {
        return;
    };
    let starts: Vec<PathBuf> = bvh_files(&dir)
        .into_iter()
        .filter(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().contains("_walk_"))
        })
        .step_by(4)
        .collect();
    let rig = SourceRig::bandai_namco();
    let (mut inward, mut total) = (0, 0);
    for (name, bvh) in load(&starts) {
        let clip = Retargeter::new(&rig, &bvh, &name)
            .expect("rig fits")
            .retarget(&bvh);
        let world = clip.world_transforms(0).expect("frame 0");
        let pelvis = world[0];
        for (side, j) in [("left_hand", 1.0f32), ("right_hand", -1.0)] {
            let hand = world[clip.skeleton.index_of(side).expect("hand")];
            let palm_in_pelvis = pelvis.rot_world.inverse() * (hand.rot_world * Vec3::NEG_Y);
            total += 1;
            if palm_in_pelvis.x * j < 0.0 {
                inward += 1;
            }
        }
    }
    assert!(total > 0);
    assert!(
        inward * 10 >= total * 9,
        "palms face the body in only {inward}/{total} hanging arms"
    );
}

/// Every file of both datasets loads through rig detection and retargeting, with finite poses.
#[test]
fn every_shared_file_retargets() {
    let Some(root) = shared_data_dir() else {
        tracksuit_testkit::skip(
            "TRACKSUIT_DATA (or ~/.cache/tracksuit-data) not found; run ../shared/data/unpack.sh",
        );
        return;
    };
    let files: Vec<PathBuf> = [
        "bandai-namco/train",
        "bandai-namco/test",
        "mixamo/train",
        "mixamo/test",
    ]
    .iter()
    .flat_map(|split| bvh_files(&root.join(split)))
    .collect();
    assert!(
        files.len() > 3000,
        "expected the whole shared data, found {} files",
        files.len()
    );
    let failures: Vec<String> = std::thread::scope(|scope| {
        let halves: Vec<_> = files
            .chunks(files.len().div_ceil(2))
            .map(|chunk| {
                scope.spawn(move || {
                    chunk
                        .iter()
                        .filter_map(|p| check_file(p).err())
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        halves
            .into_iter()
            .flat_map(|h| {
                h.join()
                    .unwrap_or_else(|_| vec!["a worker panicked".into()])
            })
            .collect()
    });
    assert!(
        failures.is_empty(),
        "{} files failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

fn check_file(path: &std::path::Path) -> Result<(), String> {
    let clip = tracksuit_mocap::load_clip(path).map_err(|e| e.to_string())?;
    if clip.is_empty() || !clip.poses.iter().all(|p| p.is_finite()) {
        return Err(format!("{}: empty or non-finite poses", path.display()));
    }
    // The actor's proportions, in the T-pose: head 0.3-1 m above the pelvis, legs 0.5-1.2 m.
    let rest = clip.skeleton.rest_positions_world();
    let at = |name: &str| {
        clip.skeleton
            .index_of(name)
            .map(|j| rest[j])
            .unwrap_or(Vec3::NAN)
    };
    let head = at("head").y - at("pelvis").y;
    let leg = at("left_upper_leg").y - at("left_foot").y;
    if (0.3..1.0).contains(&head) && (0.5..1.2).contains(&leg) {
        Ok(())
    } else {
        Err(format!(
            "{}: implausible proportions: head {head:.2} m above the pelvis, leg {leg:.2} m",
            path.display()
        ))
    }
}
