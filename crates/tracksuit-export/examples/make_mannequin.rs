//! Regenerates `assets/mannequin/mannequin.glb`: the mannequin on the default character in its
//! rest pose (a one-frame animation). `cargo run -p tracksuit-export --example make_mannequin`
//! (optionally with an output path). The test `mannequin_asset` checks the committed file is
//! what this makes.

use std::path::PathBuf;
use std::process::ExitCode;

use tracksuit_export::{OutputFormat, write_animation};

fn main() -> ExitCode {
    let default =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/mannequin/mannequin.glb");
    let path = std::env::args_os().nth(1).map_or(default, PathBuf::from);
    let animation = tracksuit_export::rest_pose_animation(&tracksuit_math::character::skeleton());
    match write_animation(&path, &animation, OutputFormat::Glb) {
        Ok(()) => {
            println!("wrote {}", path.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
