//! The IK hot paths: one IK-only frame of the character, one damped leg solve on a pose, and the
//! engine's per-frame floor work (the root reach and the floor step, with feet to correct and
//! with feet already clear of the floor).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{EulerRot, Quat, Vec3};
use std::hint::black_box;
use tracksuit_ik::{
    IkOnly, JointTarget, KneeDamping, LimbChain, LimbTargets, PoleHint, TwoBoneOptions,
    keep_feet_above_floor, lower_root_to_reach, solve_limb,
};
use tracksuit_math::{Pose, Skeleton, character, forward_kinematics};

/// A turned, bent pose to take targets from.
fn source_pose(s: &Skeleton) -> Pose {
    let mut pose = Pose::rest(s.len(), Vec3::new(0.3, 0.88, 0.5));
    for (i, q) in pose.rot_local.iter_mut().enumerate().take(63) {
        *q = Quat::from_euler(EulerRot::YXZ, 0.02 * i as f32, 0.03, -0.01 * i as f32);
    }
    for (name, angle) in [("left_lower_leg", 0.8), ("right_lower_leg", 0.5)] {
        if let Some(j) = s.index_of(name) {
            pose.rot_local[j] = Quat::from_rotation_x(angle);
        }
    }
    pose
}

fn bench_ik(c: &mut Criterion) {
    let s = character::skeleton();
    let source = source_pose(&s);
    let fk = forward_kinematics(&s, &source);
    let t = |name: &str| {
        let j = fk[s.index_of(name).unwrap_or(0)];
        JointTarget::new(j.pos_world, j.rot_world)
    };
    let targets = LimbTargets {
        head: t("head"),
        pelvis: t("pelvis"),
        left_wrist: t("left_hand"),
        right_wrist: t("right_hand"),
        left_ankle: t("left_foot"),
        right_ankle: t("right_foot"),
    };
    let Ok(solver) = IkOnly::new(s.clone(), Pose::rest(s.len(), Vec3::new(0.0, 0.95, 0.0))) else {
        return;
    };
    let Ok(leg) = LimbChain::left_leg(&s) else {
        return;
    };
    let foot_target = t("left_foot").pos_world + Vec3::new(0.03, -0.05, 0.04);
    let damped = TwoBoneOptions {
        knee_damping: KneeDamping::Integral,
    };

    let mut group = c.benchmark_group("ik");
    group.throughput(Throughput::Elements(1));
    group.bench_function("ik_only_frame", |b| {
        b.iter(|| black_box(solver.solve(black_box(&targets))))
    });
    group.bench_function("damped_leg", |b| {
        b.iter(|| {
            black_box(solve_limb(
                &s,
                black_box(&source),
                &leg,
                black_box(foot_target),
                None,
                PoleHint::Keep,
                &damped,
            ))
        })
    });
    bench_floor(&mut group, &s, &source);
    group.finish();
}

/// The floor step on `source` lowered until its feet are 2 cm under the floor (every step
/// works), and on it standing clear (nothing to do); the root reach with both ankles out of
/// reach (the drop at its bound).
fn bench_floor(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    s: &Skeleton,
    source: &Pose,
) {
    let fk = forward_kinematics(s, source);
    let lowest = fk
        .iter()
        .map(|j| j.pos_world.y)
        .fold(f32::INFINITY, f32::min);
    let mut sunk = source.clone();
    sunk.root_pos_world.y -= lowest + 0.02;
    let mut clear = source.clone();
    clear.root_pos_world.y += 0.2 - lowest;
    group.bench_function("floor_step_sunk", |b| {
        b.iter(|| {
            let mut pose = sunk.clone();
            keep_feet_above_floor(s, black_box(&mut pose));
            black_box(pose)
        })
    });
    group.bench_function("floor_step_clear", |b| {
        b.iter(|| {
            let mut pose = clear.clone();
            keep_feet_above_floor(s, black_box(&mut pose));
            black_box(pose)
        })
    });
    let ankle = |name: &str| fk[s.index_of(name).unwrap_or(0)].pos_world - Vec3::Y * 0.3;
    let out_of_reach = [ankle("left_foot"), ankle("right_foot")];
    group.bench_function("root_reach", |b| {
        b.iter(|| {
            let mut pose = source.clone();
            black_box(lower_root_to_reach(s, black_box(&mut pose), out_of_reach))
        })
    });
}

criterion_group!(benches, bench_ik);
criterion_main!(benches);
