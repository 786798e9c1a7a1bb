//! Fuzzes the calibration reader, `tracksuit_engine::Calibration::from_json_str` (what
//! `Calibration::load` parses a file's text with).
#![no_main]

use libfuzzer_sys::fuzz_target;
use tracksuit_engine::{BodyShape, Calibration};

fuzz_target!(|data: &[u8]| {
    // the file reader checks the size, then reads the text as UTF-8 and parses it with this
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(calibration) = Calibration::from_json_str(text, "fuzz") {
        match calibration.body {
            BodyShape::AsBase => {}
            BodyShape::Scaled(scale) => {
                assert!(scale.is_finite() && scale > 0.0, "scale {scale}")
            }
            BodyShape::Measured(body) => assert!(
                body.lengths_m().iter().all(|l| l.is_finite() && *l > 0.0),
                "segment lengths {body:?}"
            ),
        }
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
