//! Blender headless: finding it, running one of the `tests/blender/*.py` scripts and reading
//! the `TRACKSUIT ...` lines the scripts print (`tests/blender/common.py` writes them).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use glam::Vec3;

use crate::{find_on_path, repo_root, tail};

/// Longest a single Blender run may take.
pub const TIMEOUT: Duration = Duration::from_secs(180);

/// Blender from `$BLENDER`, else `blender` on `PATH`.
pub fn find_blender() -> Option<PathBuf> {
    if let Some(path) = std::env::var_os("BLENDER").filter(|p| !p.is_empty()) {
        return Some(PathBuf::from(path));
    }
    find_on_path("blender")
}

/// Runs `tests/blender/SCRIPT` under `blender` with `args` after `--`, its output kept in
/// `work/LABEL.stdout|stderr`; returns stdout, or an error with the tail of both streams.
pub fn run_script(
    blender: &Path,
    script: &str,
    args: &[String],
    work: &Path,
    label: &str,
) -> Result<String, String> {
    let out_path = work.join(format!("{label}.stdout"));
    let err_path = work.join(format!("{label}.stderr"));
    let mut child = Command::new(blender)
        .args([
            "-b",
            "--factory-startup",
            "--python-exit-code",
            "3",
            "--python",
        ])
        .arg(repo_root().join("tests/blender").join(script))
        .arg("--")
        .args(args)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out_path).map_err(|e| e.to_string())?)
        .stderr(std::fs::File::create(&err_path).map_err(|e| e.to_string())?)
        .spawn()
        .map_err(|e| format!("cannot start {}: {e}", blender.display()))?;
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().map_err(|e| e.to_string())? {
            break Some(status);
        }
        if started.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let stdout = std::fs::read_to_string(&out_path).unwrap_or_default();
    let stderr = std::fs::read_to_string(&err_path).unwrap_or_default();
    let output = format!(
        "--- stdout (tail) ---\n{}\n--- stderr (tail) ---\n{}",
        tail(&stdout, 40),
        tail(&stderr, 40)
    );
    eprintln!(
        "{label}: Blender took {:.1} s",
        started.elapsed().as_secs_f32()
    );
    match status {
        Some(s) if s.success() => Ok(stdout),
        Some(s) => Err(format!("Blender failed ({s}) on {label}\n{output}")),
        None => Err(format!("Blender ran over {TIMEOUT:?} on {label}\n{output}")),
    }
}

/// What a script reported (each field is set by its line; see `tests/blender/*.py`).
#[derive(Debug, Default, PartialEq)]
pub struct Report {
    pub armatures: Option<usize>,
    pub bones: Option<usize>,
    pub bone_names: Vec<String>,
    pub meshes: Option<usize>,
    pub skinned_vertices: Option<usize>,
    pub frame_range: Option<(f32, f32)>,
    pub fps: Option<f32>,
    /// `(frame, bone, world head in Blender axes, metres)`
    pub heads: Vec<(usize, String, Vec3)>,
    /// `(frame, min, max)` of the deformed mesh
    pub mesh_bounds: Vec<(usize, Vec3, Vec3)>,
    pub missing: Vec<String>,
}

impl Report {
    /// Reads the `TRACKSUIT ` lines of `stdout` (others are Blender's own); an unknown or
    /// malformed one is an error naming it.
    pub fn parse(stdout: &str) -> Result<Report, String> {
        let mut report = Report::default();
        for line in stdout.lines() {
            let Some(rest) = line.strip_prefix("TRACKSUIT ") else {
                continue;
            };
            report
                .add_line(rest)
                .map_err(|why| format!("{why} in line {line:?}"))?;
        }
        Ok(report)
    }

    fn add_line(&mut self, rest: &str) -> Result<(), String> {
        let words: Vec<&str> = rest.split_whitespace().collect();
        let num = |i: usize| -> Result<f32, String> {
            words
                .get(i)
                .and_then(|w| w.parse::<f64>().ok())
                .map(|v| v as f32)
                .ok_or_else(|| format!("no number at word {i}"))
        };
        let count = |i: usize| -> Result<usize, String> {
            words
                .get(i)
                .and_then(|w| w.parse().ok())
                .ok_or_else(|| format!("no count at word {i}"))
        };
        let vec =
            |i: usize| -> Result<Vec3, String> { Ok(Vec3::new(num(i)?, num(i + 1)?, num(i + 2)?)) };
        let name = |i: usize| -> Result<String, String> {
            words
                .get(i)
                .map(|w| w.to_string())
                .ok_or_else(|| format!("no name at word {i}"))
        };
        match (words.first().copied(), words.len()) {
            (Some("armatures"), 2) => self.armatures = Some(count(1)?),
            (Some("bones"), 2) => self.bones = Some(count(1)?),
            (Some("bone"), 2) => self.bone_names.push(name(1)?),
            (Some("meshes"), 2) => self.meshes = Some(count(1)?),
            (Some("skinned_vertices"), 2) => self.skinned_vertices = Some(count(1)?),
            (Some("frame_range"), 3) => self.frame_range = Some((num(1)?, num(2)?)),
            (Some("fps"), 2) => self.fps = Some(num(1)?),
            (Some("head"), 6) => self.heads.push((count(1)?, name(2)?, vec(3)?)),
            (Some("mesh_bounds"), 8) => self.mesh_bounds.push((count(1)?, vec(2)?, vec(5)?)),
            (Some("missing"), 2) => self.missing.push(name(1)?),
            _ => return Err("unexpected report".into()),
        }
        Ok(())
    }
}

/// `[0, 1, 2]` as `"0,1,2"`, the scripts' list arguments.
pub fn csv_arg<T: ToString>(items: &[T]) -> String {
    items
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join(",")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_every_line_kind_and_ignores_blenders_own() {
        let stdout = "Blender 3.4.1\nTRACKSUIT armatures 1\nTRACKSUIT bones 64\nTRACKSUIT bone pelvis\n\
            TRACKSUIT meshes 1\nTRACKSUIT skinned_vertices 3484\nTRACKSUIT frame_range 1.0 48.0\nTRACKSUIT fps 30.0\n\
            TRACKSUIT head 3 pelvis 0.5 -1.25 0.93\nTRACKSUIT mesh_bounds 3 -1 -2 0 1 2 1.8\nTRACKSUIT missing toe\nBlender quit\n";
        let r = Report::parse(stdout).unwrap();
        assert_eq!(
            (r.armatures, r.bones, r.meshes, r.skinned_vertices),
            (Some(1), Some(64), Some(1), Some(3484))
        );
        assert_eq!(r.bone_names, ["pelvis"]);
        assert_eq!((r.frame_range, r.fps), (Some((1.0, 48.0)), Some(30.0)));
        assert_eq!(
            r.heads,
            [(3, "pelvis".to_string(), Vec3::new(0.5, -1.25, 0.93))]
        );
        assert_eq!(
            r.mesh_bounds,
            [(3, Vec3::new(-1.0, -2.0, 0.0), Vec3::new(1.0, 2.0, 1.8))]
        );
        assert_eq!(r.missing, ["toe"]);
    }

    #[test]
    fn a_malformed_or_unknown_line_is_an_error_naming_it() {
        for bad in [
            "TRACKSUIT head 3 pelvis 0.5 x 0.9",
            "TRACKSUIT bones",
            "TRACKSUIT colour red",
        ] {
            let err = Report::parse(bad).unwrap_err();
            assert!(err.contains(bad), "{err}");
        }
    }

    #[test]
    fn list_arguments_are_comma_separated() {
        assert_eq!(csv_arg(&[0, 16, 47]), "0,16,47");
        assert_eq!(csv_arg(&["pelvis", "head"]), "pelvis,head");
    }
}
