//! Fuzzes the HID report decoder: the example profile (assets/hid/example-6dof.toml) reading
//! the input bytes as one report. A report is an error or poses that are finite, within range
//! and with unit quaternions.
#![no_main]

use std::sync::LazyLock;

use libfuzzer_sys::fuzz_target;
use tracksuit_live::HidProfile;

static PROFILE: LazyLock<HidProfile> = LazyLock::new(|| {
    HidProfile::from_toml_str(include_str!("../../assets/hid/example-6dof.toml"))
        .expect("the example profile parses")
});

fuzz_target!(|data: &[u8]| {
    if let Ok(poses) = PROFILE.parse_report(data) {
        for (role, pose) in poses {
            assert!(pose.is_finite(), "{role:?}: {pose:?}");
            assert!(
                pose.pos_world.abs().max_element() <= 10_000.0,
                "{role:?}: {pose:?}"
            );
            assert!(
                (pose.rot_world.length() - 1.0).abs() < 1e-3,
                "{role:?}: {pose:?}"
            );
        }
    }
});
