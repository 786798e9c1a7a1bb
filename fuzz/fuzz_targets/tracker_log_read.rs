//! Fuzzes the tracker-log reader over `Read`: `TrackerLogReader::from_reader` on the input
//! bytes, strict and lenient, reading every row to the end.
#![no_main]

use libfuzzer_sys::fuzz_target;
use tracksuit_trackers::{ReadMode, TrackerLogReader};

fn read_all(log: &[u8], mode: ReadMode) {
    let Ok(mut reader) = TrackerLogReader::from_reader(log, "fuzz.csv", mode) else {
        return;
    };
    let mut rows = 0usize;
    for sample in reader.by_ref() {
        match sample {
            Ok(sample) => {
                assert!(
                    sample.time_secs.is_finite(),
                    "a non-finite time was returned: {sample:?}"
                );
                assert!(
                    sample.pose.is_finite(),
                    "a non-finite pose was returned: {sample:?}"
                );
                rows += 1;
            }
            Err(error) => drop(error.to_string()),
        }
    }
    assert!(
        rows <= log.len() / 2,
        "{rows} rows from {} bytes",
        log.len()
    );
    let _ = reader.skip_summary();
}

fuzz_target!(|data: &[u8]| {
    read_all(data, ReadMode::Strict);
    read_all(data, ReadMode::Lenient);
});
