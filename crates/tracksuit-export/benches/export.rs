//! Writing a 30 s animation of the character (900 frames at 30 fps) as .glb, .gltf and BVH
//! text, in memory (no disk): the cost `tracksuit convert` pays per file after the models.
//! `cargo bench -p tracksuit-export --bench export`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{Quat, Vec3};
use tracksuit_export::{Animation, GltfWriter, bvh_string, mannequin};
use tracksuit_math::{Pose, character};

const FRAMES: usize = 900;

fn animation() -> Animation {
    let skeleton = character::skeleton();
    let n = skeleton.len();
    let poses: Vec<Pose> = (0..FRAMES)
        .map(|k| {
            let t = k as f32 / 30.0;
            let mut pose = Pose::rest(n, Vec3::new(0.0, 0.95, 0.5 * t));
            for (j, q) in pose.rot_local.iter_mut().enumerate() {
                *q = Quat::from_rotation_x(0.3 * (t + j as f32).sin())
                    * Quat::from_rotation_y(0.2 * (2.0 * t + j as f32).cos());
            }
            pose
        })
        .collect();
    Animation::from_poses(skeleton, 30.0, &poses).expect("valid poses")
}

fn bench(c: &mut Criterion) {
    let animation = animation();
    let mesh = mannequin(animation.skeleton());
    let mut group = c.benchmark_group("export_900_frames");
    group.throughput(Throughput::Elements(FRAMES as u64));
    let mut out = Vec::with_capacity(8 << 20);
    group.bench_function("glb", |b| {
        b.iter(|| {
            out.clear();
            let writer = GltfWriter::new(&animation, &mesh).expect("valid");
            writer.write_glb(&mut out).expect("in memory");
        })
    });
    group.bench_function("gltf_embedded", |b| {
        b.iter(|| {
            out.clear();
            let writer = GltfWriter::new(&animation, &mesh).expect("valid");
            writer.write_gltf_embedded(&mut out).expect("in memory");
        })
    });
    group.bench_function("bvh", |b| b.iter(|| bvh_string(&animation).expect("valid")));
    group.bench_function("mannequin", |b| b.iter(|| mannequin(animation.skeleton())));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
