//! Forward kinematics of the full character skeleton (64 joints), microseconds per frame.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{Quat, Vec3};
use std::hint::black_box;
use tracksuit_math::{Pose, character, forward_kinematics_into};

fn bench_fk(c: &mut Criterion) {
    let skeleton = character::skeleton();
    let mut pose = Pose::rest(skeleton.len(), Vec3::new(0.0, 0.95, 0.0));
    for (i, q) in pose.rot_local.iter_mut().enumerate() {
        *q = Quat::from_euler(
            glam::EulerRot::ZXY,
            0.01 * i as f32,
            0.02,
            -0.015 * i as f32,
        );
    }
    let mut out = Vec::with_capacity(skeleton.len());
    let mut group = c.benchmark_group("fk");
    group.throughput(Throughput::Elements(1));
    group.bench_function("character_frame", |b| {
        b.iter(|| {
            forward_kinematics_into(&skeleton, black_box(&pose), &mut out);
            black_box(&out);
        })
    });
    group.finish();
}

criterion_group!(benches, bench_fk);
criterion_main!(benches);
