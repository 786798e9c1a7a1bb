//! Throughput of `parse_str` on a synthetic BVH: 22 joints x 6 channels x 3000 frames.

use std::fmt::Write as _;
use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use tracksuit_bvh::parse_str;

/// Joints in the synthetic skeleton (a chain).
const JOINTS: usize = 22;
/// Frames of motion.
const FRAMES: usize = 3000;
/// The channels of every joint, as in the Bandai Namco files.
const CHANNELS: &str = "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation";

/// BVH text with a joint chain and pseudo-random values written like real exporters do.
fn synthetic_bvh() -> String {
    let mut text = String::from("HIERARCHY\n");
    for joint in 0..JOINTS {
        let indent = "\t".repeat(joint);
        let keyword = if joint == 0 { "ROOT" } else { "JOINT" };
        let _ = write!(
            text,
            "{indent}{keyword} joint{joint}\n{indent}{{\n{indent}\tOFFSET 0 {joint}.5 -1.25\n{indent}\t{CHANNELS}\n"
        );
    }
    let _ = writeln!(
        text,
        "{}End Site\n{0}{{\n{0}\tOFFSET 0 1 0\n{0}}}",
        "\t".repeat(JOINTS)
    );
    for joint in (0..JOINTS).rev() {
        let _ = writeln!(text, "{}}}", "\t".repeat(joint));
    }
    let _ = write!(text, "MOTION\nFrames: {FRAMES}\nFrame Time: 0.0333333\n");
    let mut state: u64 = 1;
    for _ in 0..FRAMES {
        for channel in 0..JOINTS * 6 {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let value = ((state >> 33) as f64 / (1u64 << 31) as f64 - 0.5) * 360.0;
            let separator = if channel == 0 { "" } else { " " };
            let _ = write!(text, "{separator}{value:.6}");
        }
        text.push('\n');
    }
    text
}

/// Measures `parse_str` in bytes per second.
fn bench_parse(c: &mut Criterion) {
    let text = synthetic_bvh();
    if let Err(error) = parse_str(&text, "synthetic.bvh") {
        panic!("synthetic BVH does not parse: {error}");
    }
    let mut group = c.benchmark_group("bvh_parse");
    group.throughput(Throughput::Bytes(text.len() as u64));
    group.bench_function("parse_str_22x6x3000", |b| {
        b.iter(|| parse_str(black_box(&text), "synthetic.bvh"))
    });
    group.finish();
}

criterion_group!(benches, bench_parse);
criterion_main!(benches);
