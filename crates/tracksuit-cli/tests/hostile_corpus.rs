//! The hostile-input corpus (`scripts/hostile_corpus.py`, docs/hostile-input.md) through every
//! command that reads it, each run under a time and a memory limit: no panic, no hang, no
//! crash, a clean error naming the file (or, where the manifest allows, a success that reports
//! what it repaired), no control characters on the terminal and nothing left in the output
//! folder. One table at the end lists every failure. `convert` runs need ONNX Runtime and skip
//! with a message without it.
//!
//! Knobs: `TRACKSUIT_CORPUS_FILTER` (run only files whose name contains it),
//! `TRACKSUIT_CORPUS_TIMEOUT_S` (default 15), `TRACKSUIT_CORPUS_WORKERS` (default: cores, 2..=4).

use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use tracksuit_fs::escape::escaped;
use tracksuit_testkit::repo_root;

/// Address space a command may use (ONNX Runtime's threads reserve a lot of it).
const MEMORY_LIMIT_BYTES: u64 = 4 << 30;
/// The most of each stream the checks read; more than this is itself a failure.
const MAX_STREAM_BYTES: u64 = 1 << 20;
/// The longest acceptable line of an error message, beyond the file's path.
const MAX_ERROR_LINE_BYTES: usize = 1024;
/// The most stderr lines an error may take.
const MAX_ERROR_LINES: usize = 5;
/// Words that say a success repaired or dropped something.
const REPAIR_WORDS: [&str; 5] = ["skipped", "dropped", "repaired", "ignored", "removed"];

/// What the manifest expects of a command reading a file.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Expect {
    /// The file is valid: success.
    Ok,
    /// A clean error.
    Error,
    /// Success (with a report where the manifest asks for one) or a clean error.
    OkOrError,
}

impl Expect {
    fn parse(word: &str) -> Expect {
        match word {
            "ok" => Expect::Ok,
            "error" => Expect::Error,
            "ok_or_error" => Expect::OkOrError,
            other => panic!("manifest: unknown expectation {other:?}"),
        }
    }
}

/// One file of the corpus, as the manifest describes it.
#[derive(Debug, Clone)]
struct Entry {
    path: PathBuf,
    format: String,
    mutation: String,
    expect: Expect,
    expect_lenient: Expect,
    repair: bool,
    error_mentions: Vec<String>,
}

/// The generated corpus: its folder, its files, and the valid log calibrations are tried on.
struct Corpus {
    _dir: tempfile::TempDir,
    root: PathBuf,
    entries: Vec<Entry>,
    calibration_log: PathBuf,
    counts: serde_json::Value,
}

/// The commands that read a file.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Run {
    Info,
    InfoLenient,
    ConvertGlb,
    ConvertGlbLenient,
    ConvertBvh,
    Retarget,
    Trackers,
    ConvertCalibration,
    Calibrate,
}

impl Run {
    fn for_format(format: &str) -> &'static [Run] {
        match format {
            "bvh" => &[
                Run::Info,
                Run::InfoLenient,
                Run::Retarget,
                Run::Trackers,
                Run::ConvertGlb,
            ],
            "csv" => &[
                Run::Info,
                Run::InfoLenient,
                Run::ConvertGlb,
                Run::ConvertGlbLenient,
                Run::ConvertBvh,
                Run::Calibrate,
            ],
            "calibration" => &[Run::ConvertCalibration],
            other => panic!("manifest: unknown format {other:?}"),
        }
    }

    fn needs_runtime(self) -> bool {
        matches!(
            self,
            Run::ConvertGlb
                | Run::ConvertGlbLenient
                | Run::ConvertBvh
                | Run::ConvertCalibration
                | Run::Calibrate
        )
    }

    fn lenient(self) -> bool {
        matches!(self, Run::InfoLenient | Run::ConvertGlbLenient)
    }

    /// The output file the command writes, if any.
    fn output_name(self) -> Option<&'static str> {
        match self {
            Run::Info | Run::InfoLenient => None,
            Run::ConvertGlb | Run::ConvertGlbLenient | Run::ConvertCalibration => Some("x.glb"),
            Run::ConvertBvh | Run::Retarget => Some("x.bvh"),
            Run::Trackers => Some("x.csv"),
            Run::Calibrate => Some("x.json"),
        }
    }

    /// The command line for `file`, writing into `out`.
    fn args(self, file: &Path, out: &Path, calibration_log: &Path) -> Vec<String> {
        let file = file.display().to_string();
        let output = self
            .output_name()
            .map(|name| out.join(name).display().to_string());
        let convert = |input: &str, extra: &[&str]| {
            let mut args = vec![
                "convert".to_string(),
                input.to_string(),
                "-o".into(),
                output.clone().unwrap_or_default(),
            ];
            args.extend(["--jobs", "1", "--threads", "1"].map(String::from));
            args.extend(extra.iter().map(|s| s.to_string()));
            args
        };
        match self {
            Run::Info => vec!["info".into(), file],
            Run::InfoLenient => vec!["info".into(), file, "--lenient".into()],
            Run::ConvertGlb | Run::ConvertBvh => convert(&file, &[]),
            Run::ConvertGlbLenient => convert(&file, &["--lenient"]),
            Run::ConvertCalibration => convert(
                &calibration_log.display().to_string(),
                &["--calibration", &file],
            ),
            Run::Calibrate => vec![
                "calibrate".into(),
                file,
                "-o".into(),
                output.unwrap_or_default(),
                "--threads".into(),
                "1".into(),
            ],
            Run::Retarget | Run::Trackers => {
                let word = if self == Run::Retarget {
                    "retarget"
                } else {
                    "trackers"
                };
                vec![word.into(), file, "-o".into(), output.unwrap_or_default()]
            }
        }
    }
}

/// What a command did.
#[derive(Debug, Default)]
struct Outcome {
    /// Exit code; `None` when killed by a signal or on timeout.
    code: Option<i32>,
    /// The signal that ended it.
    signal: Option<i32>,
    timed_out: bool,
    stdout: Vec<u8>,
    stderr: Vec<u8>,
    stdout_bytes: u64,
    stderr_bytes: u64,
    /// Files in the output folder afterwards (names).
    left_behind: Vec<String>,
    /// The size of the expected output file, if it exists.
    output_bytes: Option<u64>,
}

/// One failed check: which file, which command, what went wrong.
#[derive(Debug, Clone)]
struct Failure {
    file: String,
    run: String,
    problem: String,
}

fn generate_corpus() -> Corpus {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let root = dir.path().join("corpus");
    let script = repo_root().join("scripts/hostile_corpus.py");
    let status = Command::new("python3")
        .arg(&script)
        .arg(&root)
        .stdout(Stdio::null())
        .status()
        .expect("python3 runs");
    assert!(status.success(), "{} failed: {status}", script.display());
    let manifest: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root.join("manifest.json")).expect("the manifest"),
    )
    .expect("the manifest is JSON");
    let entries = manifest["files"]
        .as_array()
        .expect("a file list")
        .iter()
        .map(|e| entry(&root, e))
        .collect();
    let calibration_log = root.join(
        manifest["calibration_log"]
            .as_str()
            .expect("calibration_log"),
    );
    Corpus {
        _dir: dir,
        root,
        entries,
        calibration_log,
        counts: manifest["counts"].clone(),
    }
}

fn entry(root: &Path, value: &serde_json::Value) -> Entry {
    let text = |key: &str| {
        value[key]
            .as_str()
            .unwrap_or_else(|| panic!("manifest entry lacks {key}: {value}"))
            .to_string()
    };
    let expect = Expect::parse(&text("expect"));
    Entry {
        path: root.join(text("file")),
        format: text("format"),
        mutation: text("mutation"),
        expect,
        expect_lenient: value["expect_lenient"]
            .as_str()
            .map_or(expect, Expect::parse),
        repair: value["repair"].as_bool().unwrap_or(false),
        error_mentions: value["error_mentions"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|m| m.as_str().map(String::from))
            .collect(),
    }
}

fn env_number(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn runtime_available() -> bool {
    match tracksuit_infer::Runtime::get() {
        Ok(_) => true,
        Err(e) => {
            tracksuit_testkit::skip(format_args!("the convert runs of the hostile corpus: {e}"));
            false
        }
    }
}

/// Limits the child's address space (Linux); a failed allocation then aborts it, which the
/// checks report as a crash instead of letting it take the machine's memory.
fn limit_memory(command: &mut Command) {
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt;
        // SAFETY: setrlimit is async-signal-safe and touches no memory of the parent.
        unsafe {
            command.pre_exec(|| {
                let limit = libc::rlimit {
                    rlim_cur: MEMORY_LIMIT_BYTES as libc::rlim_t,
                    rlim_max: MEMORY_LIMIT_BYTES as libc::rlim_t,
                };
                if libc::setrlimit(libc::RLIMIT_AS, &limit) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
    }
    #[cfg(not(unix))]
    let _ = command;
}

#[cfg(unix)]
fn signal_of(status: &ExitStatus) -> Option<i32> {
    use std::os::unix::process::ExitStatusExt;
    status.signal()
}

#[cfg(not(unix))]
fn signal_of(_status: &ExitStatus) -> Option<i32> {
    None
}

/// The first `MAX_STREAM_BYTES` of a file, and its full size.
fn read_capped(path: &Path) -> (Vec<u8>, u64) {
    let size = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
    let mut bytes = Vec::new();
    if let Ok(file) = File::open(path) {
        let _ = file.take(MAX_STREAM_BYTES).read_to_end(&mut bytes);
    }
    (bytes, size)
}

/// Runs the binary with `args` in `scratch` (streams) writing into `out`, killing it at `timeout`.
fn run_command(
    args: &[String],
    scratch: &Path,
    out: &Path,
    output_name: Option<&str>,
    timeout: Duration,
) -> Outcome {
    let stdout_path = scratch.join("stdout");
    let stderr_path = scratch.join("stderr");
    let mut command = Command::new(env!("CARGO_BIN_EXE_tracksuit"));
    command
        .current_dir(repo_root())
        .args(args)
        .env("NO_COLOR", "1")
        .env_remove("RUST_BACKTRACE")
        .env_remove("RUST_LOG")
        .stdin(Stdio::null())
        .stdout(File::create(&stdout_path).expect("a stdout file"))
        .stderr(File::create(&stderr_path).expect("a stderr file"));
    limit_memory(&mut command);
    let mut child = command.spawn().expect("the binary starts");
    let started = Instant::now();
    let mut outcome = Outcome::default();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait on the child") {
            break Some(status);
        }
        if started.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            outcome.timed_out = true;
            break None;
        }
        std::thread::sleep(Duration::from_millis(15));
    };
    if let Some(status) = status {
        outcome.code = status.code();
        outcome.signal = signal_of(&status);
    }
    (outcome.stdout, outcome.stdout_bytes) = read_capped(&stdout_path);
    (outcome.stderr, outcome.stderr_bytes) = read_capped(&stderr_path);
    outcome.left_behind = files_in(out);
    outcome.output_bytes = output_name
        .and_then(|name| std::fs::metadata(out.join(name)).ok())
        .map(|m| m.len());
    outcome
}

/// Every file below `dir`, as paths relative to it.
fn files_in(dir: &Path) -> Vec<String> {
    let mut found = Vec::new();
    let mut folders = vec![dir.to_path_buf()];
    while let Some(folder) = folders.pop() {
        for entry in std::fs::read_dir(&folder).into_iter().flatten().flatten() {
            let path = entry.path();
            if path.is_dir() {
                folders.push(path);
            } else {
                found.push(
                    path.strip_prefix(dir)
                        .unwrap_or(&path)
                        .display()
                        .to_string(),
                );
            }
        }
    }
    found.sort();
    found
}

/// The control characters in `bytes` other than newline and tab (escape, CR, NUL, BEL, ...).
fn control_characters(bytes: &[u8]) -> Vec<u8> {
    let mut found: Vec<u8> = bytes
        .iter()
        .copied()
        .filter(|&b| (b < 0x20 && b != b'\n' && b != b'\t') || b == 0x7f)
        .collect();
    let text = String::from_utf8_lossy(bytes);
    // C1 controls (U+0080..U+009F) act as escapes on some terminals too.
    found.extend(
        text.chars()
            .filter(|c| ('\u{80}'..='\u{9f}').contains(c))
            .map(|_| 0x9b),
    );
    found.sort_unstable();
    found.dedup();
    found
}

/// A line of output fit for the failure table: its first 200 characters, escaped.
fn quoted(line: &str) -> String {
    escaped(&line.chars().take(200).collect::<String>())
}

fn first_line_with(text: &str, words: &[&str]) -> Option<String> {
    text.lines()
        .find(|line| words.iter().any(|w| line.contains(w)))
        .map(quoted)
}

/// Everything wrong with `outcome` for `entry` read by `run`; empty when it behaved.
fn problems(entry: &Entry, run: Run, outcome: &Outcome, timeout: Duration) -> Vec<String> {
    let stdout = String::from_utf8_lossy(&outcome.stdout);
    let stderr = String::from_utf8_lossy(&outcome.stderr);
    let mut problems = Vec::new();
    if outcome.timed_out {
        problems.push(format!(
            "hang: still running after {} s (killed)",
            timeout.as_secs()
        ));
    }
    if let Some(signal) = outcome.signal.filter(|_| !outcome.timed_out) {
        problems.push(format!("killed by signal {signal} (crash, stack overflow or out of memory under the {} GiB limit)", MEMORY_LIMIT_BYTES >> 30));
    }
    if let Some(line) = first_line_with(&stderr, &["panicked", "RUST_BACKTRACE"]) {
        problems.push(format!("panic: {line}"));
    } else if outcome.code == Some(101) {
        problems.push("exit code 101 (a panic)".into());
    }
    for (name, bytes, size) in [
        ("stdout", &outcome.stdout, outcome.stdout_bytes),
        ("stderr", &outcome.stderr, outcome.stderr_bytes),
    ] {
        let controls = control_characters(bytes);
        if !controls.is_empty() {
            let list: Vec<String> = controls.iter().map(|b| format!("0x{b:02x}")).collect();
            problems.push(format!("control characters on {name}: {}", list.join(" ")));
        }
        if size > MAX_STREAM_BYTES {
            problems.push(format!("{size} bytes on {name}"));
        }
    }
    if outcome.timed_out || outcome.signal.is_some() {
        return problems;
    }
    let code = outcome.code.unwrap_or(-1);
    let (expect, mentions) = expectation(entry, run);
    match (code, expect) {
        (0, Expect::Error) => problems.push("exit 0, expected a clean error".into()),
        (0, _) => problems.extend(success_problems(entry, run, outcome, &stdout, &stderr)),
        (1 | 2, Expect::Ok) => {
            problems.push(format!("a valid file was refused: {}", last_line(&stderr)))
        }
        (1 | 2, _) => problems.extend(error_problems(entry, outcome, &stderr, &mentions)),
        (other, _) => problems.push(format!(
            "exit code {other}, expected 0, 1 or 2: {}",
            last_line(&stderr)
        )),
    }
    problems
}

/// What `run` must do with `entry`, and the words its error must contain (one of them).
/// `convert` refuses every BVH, and points a valid one to `tracksuit trackers` (issue 12).
fn expectation(entry: &Entry, run: Run) -> (Expect, Vec<String>) {
    if entry.format == "bvh" && run.needs_runtime() {
        let mentions = if entry.expect == Expect::Ok {
            vec!["tracksuit trackers".to_string()]
        } else {
            Vec::new()
        };
        return (Expect::Error, mentions);
    }
    if run == Run::Calibrate && entry.expect != Expect::Error {
        // A log the reader takes may still be refused cleanly for a calibration (too short,
        // a tracker missing), for reasons of its own rather than the mutation's.
        return (Expect::OkOrError, Vec::new());
    }
    let expect = if run.lenient() {
        entry.expect_lenient
    } else {
        entry.expect
    };
    (expect, entry.error_mentions.clone())
}

fn last_line(text: &str) -> String {
    quoted(
        text.lines()
            .rev()
            .find(|l| !l.trim().is_empty())
            .unwrap_or("(no message)"),
    )
}

/// A success must write its output, only that, and report any repair it made.
fn success_problems(
    entry: &Entry,
    run: Run,
    outcome: &Outcome,
    stdout: &str,
    stderr: &str,
) -> Vec<String> {
    let mut problems = Vec::new();
    if let Some(name) = run.output_name() {
        if outcome.output_bytes.unwrap_or(0) == 0 {
            problems.push(format!("exit 0 but {name} is missing or empty"));
        }
        let extra: Vec<&String> = outcome
            .left_behind
            .iter()
            .filter(|f| f.as_str() != name)
            .collect();
        if !extra.is_empty() {
            problems.push(format!("files left beside the output: {extra:?}"));
        }
    }
    if entry.repair && entry.expect != Expect::Ok {
        let all = format!("{stdout}\n{stderr}").to_lowercase();
        let reported = all.lines().any(|line| {
            line.chars().any(|c| c.is_ascii_digit())
                && REPAIR_WORDS.iter().any(|w| line.contains(w))
        });
        if !reported {
            problems.push(format!(
                "exit 0 without reporting the repair ({}): {}",
                entry.mutation,
                last_line(stdout)
            ));
        }
    }
    problems
}

/// An error must be short, name the file, say what the manifest asks, and leave nothing behind.
fn error_problems(
    entry: &Entry,
    outcome: &Outcome,
    stderr: &str,
    mentions: &[String],
) -> Vec<String> {
    let mut problems = Vec::new();
    let name = entry
        .path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    match lines.iter().find(|l| l.contains(&name)) {
        None => problems.push(format!(
            "the error does not name the file: {}",
            last_line(stderr)
        )),
        Some(line) => {
            let limit = MAX_ERROR_LINE_BYTES + entry.path.as_os_str().len();
            if line.len() > limit {
                problems.push(format!("an error line of {} bytes", line.len()));
            }
        }
    }
    if lines.len() > MAX_ERROR_LINES {
        problems.push(format!("{} lines on stderr for one error", lines.len()));
    }
    if !mentions.is_empty() {
        // The file's own name (`073_utf16_le.csv`) must not count as saying "utf16".
        let lower = stderr.replace(&name, "").to_lowercase();
        if !mentions.iter().any(|m| lower.contains(m.as_str())) {
            problems.push(format!(
                "the error does not say {:?}: {}",
                mentions[0],
                last_line(stderr)
            ));
        }
    }
    if !outcome.left_behind.is_empty() {
        problems.push(format!(
            "files left behind after the error: {:?}",
            outcome.left_behind
        ));
    }
    problems
}

/// Runs every (file, command) pair on a few threads; returns the failures and the run count.
fn run_corpus(corpus: &Corpus, with_runtime: bool) -> (Vec<Failure>, usize) {
    let filter = std::env::var("TRACKSUIT_CORPUS_FILTER").unwrap_or_default();
    let timeout = Duration::from_secs(env_number("TRACKSUIT_CORPUS_TIMEOUT_S", 15));
    let cores = std::thread::available_parallelism().map_or(2, |n| n.get()) as u64;
    let workers = env_number("TRACKSUIT_CORPUS_WORKERS", cores.clamp(2, 4)).max(1) as usize;
    let jobs: Vec<(&Entry, Run)> = corpus
        .entries
        .iter()
        .filter(|e| e.path.display().to_string().contains(&filter))
        .flat_map(|e| Run::for_format(&e.format).iter().map(move |&r| (e, r)))
        .filter(|(_, r)| with_runtime || !r.needs_runtime())
        .collect();
    let runs_dir = corpus
        .root
        .parent()
        .expect("the corpus has a parent")
        .join("runs");
    let next = AtomicUsize::new(0);
    let failures = Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                while let Some(&(entry, run)) = jobs.get(next.fetch_add(1, Ordering::Relaxed)) {
                    let found = run_one(entry, run, &runs_dir, &corpus.calibration_log, timeout);
                    failures.lock().expect("no worker panicked").extend(found);
                }
            });
        }
    });
    let mut failures = failures.into_inner().expect("no worker panicked");
    failures.sort_by(|a, b| (&a.file, &a.run).cmp(&(&b.file, &b.run)));
    (failures, jobs.len())
}

fn run_one(
    entry: &Entry,
    run: Run,
    runs_dir: &Path,
    calibration_log: &Path,
    timeout: Duration,
) -> Vec<Failure> {
    let file = format!(
        "{}/{}",
        entry.format,
        entry.path.file_name().unwrap_or_default().to_string_lossy()
    );
    let scratch = runs_dir.join(format!("{}-{run:?}", file.replace('/', "-")));
    let out = scratch.join("out");
    std::fs::create_dir_all(&out).expect("an output folder");
    let args = run.args(&entry.path, &out, calibration_log);
    let outcome = run_command(&args, &scratch, &out, run.output_name(), timeout);
    let problems = problems(entry, run, &outcome, timeout);
    let _ = std::fs::remove_dir_all(&scratch);
    problems
        .into_iter()
        .map(|problem| Failure {
            file: file.clone(),
            run: format!("{run:?}"),
            problem,
        })
        .collect()
}

fn print_table(failures: &[Failure], corpus: &Corpus) {
    eprintln!("\nhostile corpus: {} failure(s)", failures.len());
    eprintln!("{:<48} {:<18} problem", "file", "command");
    for f in failures {
        let mutation = corpus
            .entries
            .iter()
            .find(|e| e.path.ends_with(&f.file))
            .map_or("", |e| e.mutation.as_str());
        eprintln!("{:<48} {:<18} {} [{}]", f.file, f.run, f.problem, mutation);
    }
}

#[test]
fn every_hostile_file_gets_a_clean_error_or_a_reported_repair() {
    let corpus = generate_corpus();
    let with_runtime = runtime_available();
    let started = Instant::now();
    let (failures, runs) = run_corpus(&corpus, with_runtime);
    let failed_runs = {
        let mut keys: Vec<(&str, &str)> = failures
            .iter()
            .map(|f| (f.file.as_str(), f.run.as_str()))
            .collect();
        keys.dedup();
        keys.len()
    };
    eprintln!(
        "hostile corpus: {} files ({}), {runs} runs in {:.0} s, {failed_runs} failed{}",
        corpus.entries.len(),
        corpus.counts,
        started.elapsed().as_secs_f64(),
        if with_runtime {
            ""
        } else {
            " (convert runs skipped: no ONNX Runtime)"
        }
    );
    if !failures.is_empty() {
        print_table(&failures, &corpus);
    }
    assert!(
        failures.is_empty(),
        "{failed_runs} of {runs} runs misbehaved; the table above lists them"
    );
}

#[test]
fn the_corpus_is_big_enough_small_enough_and_the_same_every_time() {
    let first = generate_corpus();
    let second = generate_corpus();
    for format in ["bvh", "csv", "calibration"] {
        let malformed = first
            .entries
            .iter()
            .filter(|e| e.format == format && e.expect != Expect::Ok)
            .count();
        assert!(
            malformed >= 50,
            "{format}: only {malformed} malformed files"
        );
    }
    let mut total_bytes = 0;
    for (a, b) in first.entries.iter().zip(&second.entries) {
        let bytes = std::fs::read(&a.path).unwrap_or_else(|e| panic!("{}: {e}", a.path.display()));
        assert_eq!(
            bytes,
            std::fs::read(&b.path).expect("the second run wrote it too"),
            "{} differs run to run",
            a.path.display()
        );
        total_bytes += bytes.len();
    }
    assert_eq!(first.entries.len(), second.entries.len());
    assert!(
        total_bytes < 30_000_000,
        "the corpus is {total_bytes} bytes"
    );
    assert!(
        first.calibration_log.is_file(),
        "the calibration runs need {}",
        first.calibration_log.display()
    );
}

#[test]
fn the_checks_catch_panics_hangs_escapes_and_leftovers() {
    let entry = Entry {
        path: PathBuf::from("/tmp/c/csv/001_x.csv"),
        format: "csv".into(),
        mutation: "m".into(),
        expect: Expect::Error,
        expect_lenient: Expect::OkOrError,
        repair: true,
        error_mentions: vec![],
    };
    let timeout = Duration::from_secs(1);
    let clean = Outcome {
        code: Some(1),
        stderr: b"error: /tmp/c/csv/001_x.csv:5: bad row\n".to_vec(),
        ..Outcome::default()
    };
    assert!(problems(&entry, Run::Info, &clean, timeout).is_empty());
    let cases: [(Outcome, &str); 7] = [
        (
            Outcome {
                code: Some(101),
                stderr: b"thread 'main' panicked at x.rs:1\n".to_vec(),
                ..Outcome::default()
            },
            "panic",
        ),
        (
            Outcome {
                timed_out: true,
                ..Outcome::default()
            },
            "hang",
        ),
        (
            Outcome {
                signal: Some(11),
                ..Outcome::default()
            },
            "signal",
        ),
        (
            Outcome {
                code: Some(1),
                stderr: b"error: 001_x.csv: role '\x1b]0;PWNED\x07'\n".to_vec(),
                ..Outcome::default()
            },
            "control",
        ),
        (
            Outcome {
                code: Some(1),
                stderr: b"error: something\n".to_vec(),
                ..Outcome::default()
            },
            "name the file",
        ),
        (
            Outcome {
                code: Some(1),
                stderr: b"error: 001_x.csv\n".to_vec(),
                left_behind: vec!["x.glb".into()],
                ..Outcome::default()
            },
            "left behind",
        ),
        (
            Outcome {
                code: Some(0),
                ..Outcome::default()
            },
            "expected a clean error",
        ),
    ];
    for (outcome, word) in cases {
        let found = problems(&entry, Run::ConvertGlb, &outcome, timeout);
        assert!(found.iter().any(|p| p.contains(word)), "{word}: {found:?}");
        assert!(
            found
                .iter()
                .all(|p| control_characters(p.as_bytes()).is_empty()),
            "the table quotes escaped: {found:?}"
        );
    }
    let silent_repair = Outcome {
        code: Some(0),
        output_bytes: Some(10),
        left_behind: vec!["x.glb".into()],
        ..Outcome::default()
    };
    let found = problems(&entry, Run::ConvertGlbLenient, &silent_repair, timeout);
    assert!(
        found
            .iter()
            .any(|p| p.contains("without reporting the repair")),
        "{found:?}"
    );
    let reported = Outcome {
        code: Some(0),
        stdout: b"x -> y: 30 frames, 1 rows skipped (malformed, implausible or out of order)\n"
            .to_vec(),
        ..silent_repair
    };
    assert!(problems(&entry, Run::ConvertGlbLenient, &reported, timeout).is_empty());
}
