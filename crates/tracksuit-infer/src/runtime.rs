//! Finding and loading the ONNX Runtime shared library, once per process.
//!
//! Search order: `ORT_DYLIB_PATH`; a `.venv` in the current directory or any ancestor, then in
//! the workspace this crate was built from (`.venv/lib/python3.*/site-packages/onnxruntime/capi/
//! libonnxruntime.so*`); then `LD_LIBRARY_PATH` and the system library folders.

use std::ffi::OsStr;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

use crate::InferError;

/// What to run when no runtime library is found.
pub const INSTALL_HINT: &str = "to install it run: python3 -m venv .venv && .venv/bin/pip install \"onnxruntime==1.31.*\" \
(or set ORT_DYLIB_PATH to the path of libonnxruntime.so.*)";

/// The environment variable that names the library file explicitly.
const DYLIB_ENV: &str = "ORT_DYLIB_PATH";

/// System folders searched after `LD_LIBRARY_PATH`.
const SYSTEM_DIRS: &[&str] = &[
    "/usr/lib",
    "/usr/local/lib",
    "/usr/lib/x86_64-linux-gnu",
    "/usr/lib/aarch64-linux-gnu",
];

static RUNTIME: OnceLock<Runtime> = OnceLock::new();
static INIT_LOCK: Mutex<()> = Mutex::new(());

/// The loaded ONNX Runtime: where it came from, its version and the `ort` environment that
/// every session is built in. Obtain it with [`Runtime::get`].
pub struct Runtime {
    path: PathBuf,
    version: String,
    build_info: String,
    environment: ort::environment::Environment,
}

impl Runtime {
    /// Returns the process-wide runtime, finding and loading the library on first use.
    /// A failed attempt is not remembered: a later call searches again.
    pub fn get() -> Result<&'static Runtime, InferError> {
        if let Some(runtime) = RUNTIME.get() {
            return Ok(runtime);
        }
        let _guard = INIT_LOCK
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        if let Some(runtime) = RUNTIME.get() {
            return Ok(runtime);
        }
        let runtime = Runtime::load(&runtime_find()?)?;
        Ok(RUNTIME.get_or_init(|| runtime))
    }

    /// The library file that was loaded.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The ONNX Runtime version, e.g. `"1.31.1"` (`"unknown"` if it could not be determined).
    pub fn version(&self) -> &str {
        &self.version
    }

    /// ONNX Runtime's build information string.
    pub fn build_info(&self) -> &str {
        &self.build_info
    }

    /// The `ort` environment sessions are built in.
    pub(crate) fn environment(&self) -> &ort::environment::Environment {
        &self.environment
    }

    fn load(path: &Path) -> Result<Self, InferError> {
        let load_error = |message: String| InferError::RuntimeLoad {
            path: path.to_path_buf(),
            message,
        };
        let environment = ort::init_from(path)
            .map_err(|e| load_error(e.to_string()))?
            .with_name("tracksuit")
            .build()
            .map_err(|e| load_error(e.to_string()))?;
        let build_info = ort::info().to_string();
        let version = version_parse(&build_info, path).unwrap_or_else(|| "unknown".to_string());
        tracing::info!(path = %path.display(), %version, "loaded ONNX Runtime");
        Ok(Self {
            path: path.to_path_buf(),
            version,
            build_info,
            environment,
        })
    }
}

/// A one-line description of the runtime for `tracksuit doctor`: the loaded library and its
/// version, or the discovery error with what to run.
pub fn describe() -> String {
    match Runtime::get() {
        Ok(runtime) => format!(
            "ONNX Runtime {} loaded from {}",
            runtime.version(),
            runtime.path().display()
        ),
        Err(error) => error.to_string(),
    }
}

/// Every location searched for the library, in order (files and folders, for messages).
pub fn runtime_search_paths() -> Vec<PathBuf> {
    let mut paths = Vec::new();
    if let Some(path) = std::env::var_os(DYLIB_ENV).filter(|p| !p.is_empty()) {
        paths.push(PathBuf::from(path));
    }
    paths.extend(venv_roots().into_iter().map(|root| root.join(".venv")));
    paths.extend(system_dirs());
    paths
}

/// Finds the library file, or says where it looked and what to run.
fn runtime_find() -> Result<PathBuf, InferError> {
    if let Some(path) = std::env::var_os(DYLIB_ENV).filter(|p| !p.is_empty()) {
        let path = PathBuf::from(path);
        if !path.is_file() {
            return Err(InferError::DylibPathInvalid { path });
        }
        tracing::debug!(path = %path.display(), "ONNX Runtime from {DYLIB_ENV}");
        return Ok(path);
    }
    let found = venv_roots()
        .iter()
        .find_map(|root| venv_find(root))
        .or_else(|| system_dirs().iter().find_map(|dir| dir_find(dir)));
    match found {
        Some(path) => {
            tracing::debug!(path = %path.display(), "discovered ONNX Runtime");
            Ok(path)
        }
        None => {
            let searched: Vec<String> = runtime_search_paths()
                .iter()
                .map(|p| format!("  {}", p.display()))
                .collect();
            Err(InferError::RuntimeMissing {
                searched: searched.join("\n"),
            })
        }
    }
}

/// The current directory, its ancestors, then the workspace root this crate was built in.
fn venv_roots() -> Vec<PathBuf> {
    let mut roots: Vec<PathBuf> = Vec::new();
    if let Ok(cwd) = std::env::current_dir() {
        roots.extend(cwd.ancestors().map(Path::to_path_buf));
    }
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let workspace = workspace.canonicalize().unwrap_or(workspace);
    if !roots.contains(&workspace) {
        roots.push(workspace);
    }
    roots
}

/// `root/.venv/lib/python3.*/site-packages/onnxruntime/capi/libonnxruntime.so*`.
fn venv_find(root: &Path) -> Option<PathBuf> {
    let lib = root.join(".venv").join("lib");
    let mut pythons = dir_names(&lib, |name| name.starts_with("python3."));
    pythons.sort();
    pythons.iter().rev().find_map(|python| {
        let capi = lib
            .join(python)
            .join("site-packages")
            .join("onnxruntime")
            .join("capi");
        dir_find(&capi)
    })
}

/// `libonnxruntime.so`, else the newest-named `libonnxruntime.so.1*`, in `dir`.
fn dir_find(dir: &Path) -> Option<PathBuf> {
    let exact = dir.join("libonnxruntime.so");
    if exact.is_file() {
        return Some(exact);
    }
    let mut versioned = dir_names(dir, |name| name.starts_with("libonnxruntime.so.1"));
    versioned.sort();
    versioned
        .pop()
        .map(|name| dir.join(name))
        .filter(|path| path.is_file())
}

/// `LD_LIBRARY_PATH` folders, then the system folders.
fn system_dirs() -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::env::var_os("LD_LIBRARY_PATH")
        .map(|paths| {
            std::env::split_paths(&paths)
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        })
        .unwrap_or_default();
    dirs.extend(SYSTEM_DIRS.iter().map(PathBuf::from));
    dirs
}

/// Names of entries in `dir` accepted by `keep`; empty when `dir` cannot be read.
fn dir_names(dir: &Path, keep: impl Fn(&str) -> bool) -> Vec<String> {
    let Ok(entries) = fs::read_dir(dir) else {
        return Vec::new();
    };
    entries
        .filter_map(|entry| entry.ok())
        .filter_map(|entry| entry.file_name().to_str().map(str::to_string))
        .filter(|name| keep(name))
        .collect()
}

/// The version from the build info (`git-branch=rel-1.31.1`), else from the file name
/// (`libonnxruntime.so.1.31.1`).
fn version_parse(build_info: &str, path: &Path) -> Option<String> {
    let from_info = build_info
        .split([',', ' '])
        .find_map(|part| part.trim().strip_prefix("git-branch=rel-"))
        .map(str::to_string);
    from_info.or_else(|| {
        path.file_name()
            .and_then(OsStr::to_str)
            .and_then(|name| name.strip_prefix("libonnxruntime.so."))
            .filter(|v| !v.is_empty())
            .map(str::to_string)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn version_from_build_info_or_file_name() {
        let info = "ORT Build Info: git-branch=rel-1.31.1, git-commit-id=abc, build type=Release";
        assert_eq!(
            version_parse(info, Path::new("x")).as_deref(),
            Some("1.31.1")
        );
        let path = Path::new("/a/libonnxruntime.so.1.32.0");
        assert_eq!(version_parse("no branch", path).as_deref(), Some("1.32.0"));
        assert_eq!(version_parse("", Path::new("/a/libonnxruntime.so")), None);
    }

    #[test]
    fn dir_find_prefers_unversioned_then_newest() {
        let dir = tempfile::tempdir().expect("tempdir");
        assert_eq!(dir_find(dir.path()), None);
        for name in [
            "libonnxruntime.so.1.30.0",
            "libonnxruntime.so.1.31.1",
            "libonnxruntime_providers_shared.so",
        ] {
            fs::write(dir.path().join(name), b"").expect("write");
        }
        assert_eq!(
            dir_find(dir.path()),
            Some(dir.path().join("libonnxruntime.so.1.31.1"))
        );
        fs::write(dir.path().join("libonnxruntime.so"), b"").expect("write");
        assert_eq!(
            dir_find(dir.path()),
            Some(dir.path().join("libonnxruntime.so"))
        );
    }

    #[test]
    fn venv_find_walks_python_site_packages() {
        let root = tempfile::tempdir().expect("tempdir");
        assert_eq!(venv_find(root.path()), None);
        let capi = root
            .path()
            .join(".venv/lib/python3.11/site-packages/onnxruntime/capi");
        fs::create_dir_all(&capi).expect("mkdir");
        fs::write(capi.join("libonnxruntime.so.1.31.1"), b"").expect("write");
        assert_eq!(
            venv_find(root.path()),
            Some(capi.join("libonnxruntime.so.1.31.1"))
        );
    }

    #[test]
    fn missing_runtime_message_says_what_to_run() {
        let error = InferError::RuntimeMissing {
            searched: "  /nowhere".to_string(),
        };
        let message = error.to_string();
        assert!(
            message
                .contains("python3 -m venv .venv && .venv/bin/pip install \"onnxruntime==1.31.*\"")
        );
        assert!(message.contains("ORT_DYLIB_PATH"));
    }
}
