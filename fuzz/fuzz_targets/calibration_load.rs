//! Fuzzes the calibration reader, `tracksuit_engine::Calibration::load`. It reads only from a
//! path, so each input is written to one file per process first (in the temporary folder).
#![no_main]

use std::path::PathBuf;
use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use tracksuit_engine::Calibration;

fn scratch_file() -> &'static PathBuf {
    static FILE: OnceLock<PathBuf> = OnceLock::new();
    FILE.get_or_init(|| {
        std::env::temp_dir().join(format!(
            "tracksuit-fuzz-calibration-{}.json",
            std::process::id()
        ))
    })
}

fuzz_target!(|data: &[u8]| {
    let path = scratch_file();
    if std::fs::write(path, data).is_err() {
        return;
    }
    if let Ok(calibration) = Calibration::load(path) {
        assert!(
            calibration.scale.is_finite() && calibration.scale > 0.0,
            "scale {}",
            calibration.scale
        );
        for offset in calibration.offsets {
            assert!(
                offset.pos_local.is_finite(),
                "a non-finite offset was loaded: {offset:?}"
            );
            assert!(
                offset.rot_local.is_finite() && offset.rot_local.is_normalized(),
                "a bad rotation was loaded: {offset:?}"
            );
        }
    }
});
