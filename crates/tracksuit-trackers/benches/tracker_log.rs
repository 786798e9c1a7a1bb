//! Throughput of reading a synthetic tracker log from memory.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{Quat, Vec3};
use tracksuit_trackers::{
    ReadMode, TrackerLogError, TrackerLogReader, TrackerLogWriter, TrackerPose, TrackerRole,
    TrackerSample,
};

const INSTANTS: usize = 90 * 60;

/// One minute of 90 Hz data for all six trackers, as log bytes.
fn synthetic_log() -> Result<(Vec<u8>, u64), TrackerLogError> {
    let mut bytes = Vec::new();
    let mut writer = TrackerLogWriter::from_writer(&mut bytes)?;
    for i in 0..INSTANTS {
        let t = i as f64 / 90.0;
        for role in TrackerRole::ALL {
            let k = role.index() as f32;
            let pos = Vec3::new(0.1 * k, 1.0 + 0.3 * (t as f32).sin(), 0.2 * t as f32);
            let rot = Quat::from_rotation_y(t as f32 + k);
            writer.write_sample(&TrackerSample::new(t, role, TrackerPose::new(pos, rot)))?;
        }
    }
    let rows = writer.rows_written();
    writer.finish()?;
    Ok((bytes, rows))
}

fn count_rows(bytes: &[u8], mode: ReadMode) -> Result<u64, TrackerLogError> {
    let mut count = 0;
    for sample in TrackerLogReader::from_reader(bytes, "bench.csv", mode)? {
        black_box(sample?);
        count += 1;
    }
    Ok(count)
}

fn bench_read(c: &mut Criterion) {
    let (bytes, rows) = match synthetic_log() {
        Ok(log) => log,
        Err(err) => {
            eprintln!("cannot build synthetic log: {err}");
            return;
        }
    };
    let mut group = c.benchmark_group("tracker_log");
    group.throughput(Throughput::Elements(rows));
    for (name, mode) in [
        ("read_strict", ReadMode::Strict),
        ("read_lenient", ReadMode::Lenient),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| count_rows(black_box(&bytes), mode).map_err(|e| e.to_string()))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_read);
criterion_main!(benches);
