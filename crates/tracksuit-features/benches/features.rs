//! Frame features of six trackers (one frame, microseconds).

use criterion::{Criterion, criterion_group, criterion_main};
use glam::{Quat, Vec3};
use std::hint::black_box;
use tracksuit_features::frame_features;
use tracksuit_trackers::TrackerPose;

fn bench_features(c: &mut Criterion) {
    let prev: [TrackerPose; 6] = std::array::from_fn(|k| {
        TrackerPose::new(
            Vec3::new(k as f32 * 0.1, 1.0, 0.2),
            Quat::from_rotation_y(0.1 * k as f32),
        )
    });
    let cur = prev.map(|p| {
        TrackerPose::new(
            p.pos_world + Vec3::splat(0.01),
            Quat::from_rotation_x(0.02) * p.rot_world,
        )
    });
    c.bench_function("frame_features", |b| {
        b.iter(|| {
            black_box(frame_features(
                black_box(&prev),
                black_box(&cur),
                1.0 / 30.0,
            ))
        })
    });
}

criterion_group!(benches, bench_features);
criterion_main!(benches);
