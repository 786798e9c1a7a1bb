//! Fuzzes the VMC decoder: `decode_vmc_packet` on the input bytes as one UDP packet. Every
//! packet is counted once, and every reading it returns is finite, within range, with a unit
//! quaternion and a bounded serial.
#![no_main]

use libfuzzer_sys::fuzz_target;
use tracksuit_live::{SourceStats, decode_vmc_packet};

fuzz_target!(|data: &[u8]| {
    let mut stats = SourceStats::default();
    let mut readings = Vec::new();
    decode_vmc_packet(data, &mut stats, &mut readings);
    assert_eq!(stats.packets, 1);
    for reading in &readings {
        assert!(reading.pose.is_finite(), "{reading:?}");
        assert!(
            reading.pose.pos_world.abs().max_element() <= 10_000.0,
            "{reading:?}"
        );
        assert!(
            (reading.pose.rot_world.length() - 1.0).abs() < 1e-3,
            "{reading:?}"
        );
        assert!(!reading.serial.is_empty() && reading.serial.len() <= 128);
    }
    assert!(
        readings.len() <= data.len() / 32,
        "{} readings from {} bytes",
        readings.len(),
        data.len()
    );
});
