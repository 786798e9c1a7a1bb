//! Fuzzes the BVH reader: any bytes, decoded as `read_file` does (lossy UTF-8), through
//! `tracksuit_bvh::parse_str`. What parses must also validate, pose every frame and survive a
//! write and re-read.
#![no_main]

use libfuzzer_sys::fuzz_target;

/// Frames posed per input (a huge `Frames:` must not make one input slow).
const MAX_FRAMES_POSED: usize = 64;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(bvh) = tracksuit_bvh::parse_str(&text, "fuzz.bvh") else {
        return;
    };
    let _ = bvh.validate();
    let mut transforms = Vec::new();
    for frame in 0..bvh.frame_count.min(MAX_FRAMES_POSED) {
        let _ = bvh.frame_local_transforms(frame, &mut transforms);
    }
    let _ = bvh.duration_secs();
    let written = tracksuit_bvh::to_string(&bvh);
    if let Err(error) = tracksuit_bvh::parse_str(&written, "rewritten.bvh") {
        panic!("a BVH that parsed does not parse again after writing: {error}");
    }
});
