//! Runs a case through the icgen binary with a wall-clock limit per command, classifies
//! the outcome, and drives the emitted C in closed loop.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use icgen::testing::SplitMix64;
use nalgebra::{DMatrix, DVector};

use super::plants::{Case, Commands, PlantData};

/// Where the binary is, how long a command may run, where the case files go.
#[derive(Clone, Debug)]
pub struct Settings {
    pub bin: PathBuf,
    pub limit: Duration,
    pub work: PathBuf,
    /// Keep the files of passing cases too (`ICGEN_HOSTILE_KEEP`).
    pub keep_all: bool,
    /// Closed-loop start states per case (half inside the domain, half on its
    /// boundary) and steps from each (`ICGEN_HOSTILE_STARTS`, `ICGEN_HOSTILE_STEPS`).
    pub starts: usize,
    pub steps: usize,
}

fn env_value<T: std::str::FromStr>(key: &str) -> Option<T> {
    let v = std::env::var(key).ok()?;
    match v.trim().parse() {
        Ok(x) => Some(x),
        Err(_) => panic!("{key}={v:?} is not a valid value"),
    }
}

/// `ICGEN_HOSTILE_*` value `key`, or `default`.
pub fn env_or<T: std::str::FromStr>(key: &str, default: T) -> T {
    env_value(key).unwrap_or(default)
}

impl Settings {
    /// From the environment: `ICGEN_BIN` (default `default_bin`),
    /// `ICGEN_HOSTILE_TIMEOUT` (seconds per command, default 60), `ICGEN_HOSTILE_KEEP`
    /// (a directory: keep every case there), `ICGEN_HOSTILE_STARTS` (closed-loop start
    /// states, default 40), `ICGEN_HOSTILE_STEPS` (steps from each, default 80).
    pub fn from_env(default_bin: &str, tag: &str) -> Settings {
        let bin = std::env::var_os("ICGEN_BIN")
            .map(PathBuf::from)
            .unwrap_or_else(|| PathBuf::from(default_bin));
        let limit = Duration::from_secs_f64(env_or("ICGEN_HOSTILE_TIMEOUT", 60.0));
        let (work, keep_all) = match std::env::var_os("ICGEN_HOSTILE_KEEP") {
            Some(d) => (PathBuf::from(d), true),
            None => (
                std::env::temp_dir().join(format!("icgen-hostile-{tag}-{}", std::process::id())),
                false,
            ),
        };
        std::fs::create_dir_all(&work).expect("work directory");
        Settings {
            bin,
            limit,
            work,
            keep_all,
            starts: env_or("ICGEN_HOSTILE_STARTS", 40),
            steps: env_or("ICGEN_HOSTILE_STEPS", 80),
        }
    }
}

/// One finished (or killed) icgen run.
#[derive(Clone, Debug)]
pub struct Run {
    pub tag: String,
    pub code: Option<i32>,
    pub timed_out: bool,
    pub secs: f64,
    pub stdout: String,
    pub stderr: String,
}

impl Run {
    pub fn ok(&self) -> bool {
        !self.timed_out && self.code == Some(0)
    }

    /// The first stderr line, shortened.
    pub fn message(&self) -> String {
        shorten(
            self.stderr
                .lines()
                .find(|l| !l.trim().is_empty())
                .unwrap_or(""),
            300,
        )
    }

    fn certified(&self) -> bool {
        self.ok() && self.stdout.contains("certificate: holds")
    }

    fn short(&self) -> String {
        if self.timed_out {
            format!("{} timed out after {:.0} s", self.tag, self.secs)
        } else {
            match self.code {
                Some(0) => format!("{} exit 0", self.tag),
                Some(c) => format!("{} exit {c}: {}", self.tag, self.message()),
                None => format!("{} killed by a signal: {}", self.tag, self.message()),
            }
        }
    }
}

fn shorten(s: &str, max: usize) -> String {
    let s = s.trim();
    if s.chars().count() <= max {
        s.to_string()
    } else {
        let head: String = s.chars().take(max).collect();
        format!("{head}… ({} chars)", s.chars().count())
    }
}

/// Large plants must be quick to check (a box needs no vertex enumeration) and their
/// sets quick to compute or refused: their commands get at most this long.
pub const LARGE_LIMIT: Duration = Duration::from_secs(30);

/// Runs `bin args` with stdout and stderr into files of `dir`, killed after `limit`.
fn run_icgen(
    settings: &Settings,
    dir: &Path,
    tag: &str,
    args: &[&std::ffi::OsStr],
    limit: Duration,
) -> Run {
    run_program(&settings.bin, dir, tag, args, limit)
}

fn run_program(
    program: &Path,
    dir: &Path,
    tag: &str,
    args: &[&std::ffi::OsStr],
    limit: Duration,
) -> Run {
    let file = |ext: &str| dir.join(format!("{}.{ext}", tag.replace([' ', '/'], "_")));
    let out = std::fs::File::create(file("out")).expect("stdout file");
    let err = std::fs::File::create(file("err")).expect("stderr file");
    let start = Instant::now();
    let mut child = Command::new(program)
        .args(args)
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(err)
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", program.display()));
    let mut timed_out = false;
    let status = loop {
        match child.try_wait().expect("try_wait") {
            Some(status) => break Some(status),
            None if start.elapsed() >= limit => {
                timed_out = true;
                let _ = child.kill();
                let _ = child.wait();
                break None;
            }
            None => std::thread::sleep(Duration::from_millis(10)),
        }
    };
    let secs = start.elapsed().as_secs_f64();
    let read = |p: PathBuf| {
        let bytes = std::fs::read(p).unwrap_or_default();
        String::from_utf8_lossy(&bytes).into_owned()
    };
    Run {
        tag: tag.to_string(),
        code: status.and_then(|s| s.code()),
        timed_out,
        secs,
        stdout: read(file("out")),
        stderr: read(file("err")),
    }
}

/// What is wrong with a case.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Class {
    /// Exit 101 or "panicked" on stderr.
    Panic,
    /// Past the wall-clock limit.
    Hang,
    /// Killed by a signal (abort, out of memory).
    Crash,
    /// A failure whose stderr is not one `error:` line (or an exit code other than 1, 2).
    Message,
    /// A clean-looking failure that calls itself a bug in icgen.
    Bug,
    /// `icgen law` exits 0 with a certificate that FAILS.
    Uncertified,
    /// Commands disagree: e.g. law/verify succeed and `--target` fails.
    Inconsistent,
    /// The badly scaled plant and its unscaled twin do not both succeed or both fail.
    Units,
    /// A domain state lies in no region of `icgen law --json`.
    Coverage,
    /// The emitted C does not compile, or the driver does not run.
    Driver,
    /// The closed loop through the emitted C leaves X (relative excess > 1e-6).
    XViolation,
    /// The emitted C returns u outside U (relative excess > 1e-6) with status 0.
    UViolation,
    /// The closed loop reaches a state the emitted code calls outside the domain.
    LeftDomain,
    /// The emitted code rejects (status != 0) a state of the JSON domain.
    DomainMismatch,
    /// The emitted code returns a non-finite u.
    NonFinite,
    /// An input that is invalid by the README (a gain of 1e155 cannot stabilise the
    /// plant) is not rejected with exit 2.
    Accepted,
    /// A reproducer marked `# expect-not: TEXT` fails with a message containing TEXT
    /// (a wrong verdict, e.g. a bounded set called unbounded).
    WrongVerdict,
    /// A reproducer marked `# expect: certified` (a problem known to have a certified
    /// law, e.g. in other units) gets no certified law.
    Refused,
}

impl Class {
    pub fn as_str(self) -> &'static str {
        match self {
            Class::Panic => "PANIC",
            Class::Hang => "HANG",
            Class::Crash => "CRASH",
            Class::Message => "MESSAGE",
            Class::Bug => "BUG-MESSAGE",
            Class::Uncertified => "UNCERTIFIED",
            Class::Inconsistent => "INCONSISTENT",
            Class::Units => "UNITS",
            Class::Coverage => "COVERAGE",
            Class::Driver => "DRIVER",
            Class::XViolation => "X-VIOLATION",
            Class::UViolation => "U-VIOLATION",
            Class::LeftDomain => "LEFT-DOMAIN",
            Class::DomainMismatch => "DOMAIN-MISMATCH",
            Class::NonFinite => "NON-FINITE",
            Class::Refused => "REFUSED",
            Class::Accepted => "ACCEPTED",
            Class::WrongVerdict => "WRONG-VERDICT",
        }
    }
}

#[derive(Clone, Debug)]
pub struct Finding {
    pub class: Class,
    pub command: String,
    pub detail: String,
}

/// The closed loop's figures (relative excess: `(f·x - g) / |g|`, worst over rows).
#[derive(Clone, Debug, Default)]
pub struct LoopStats {
    pub worst_x: f64,
    pub worst_u: f64,
    pub left: u64,
    pub start_rejected: u64,
    pub nonfinite: u64,
    pub steps: u64,
    pub starts: usize,
    pub uncovered: usize,
    pub coverage_samples: usize,
}

#[derive(Clone, Debug)]
pub struct Report {
    pub label: String,
    pub description: String,
    pub dir: PathBuf,
    pub runs: Vec<Run>,
    pub findings: Vec<Finding>,
    pub closed_loop: Option<LoopStats>,
    pub secs: f64,
}

impl Report {
    /// "OK", "clean failure (...)" or the findings.
    pub fn outcome(&self) -> String {
        if !self.findings.is_empty() {
            let parts: Vec<String> = self
                .findings
                .iter()
                .map(|f| format!("{} [{}] {}", f.class.as_str(), f.command, f.detail))
                .collect();
            return format!("FAIL: {}", parts.join(" | "));
        }
        match self.runs.iter().find(|r| !r.ok()) {
            None => match &self.closed_loop {
                Some(s) => format!(
                    "OK (closed loop: {} steps from {} starts, worst X {:.1e}, worst U {:.1e}; {} domain states covered)",
                    s.steps, s.starts, s.worst_x, s.worst_u, s.coverage_samples
                ),
                None => "OK".into(),
            },
            Some(r) => format!("clean failure ({})", r.short()),
        }
    }

    /// Each command's exit status and time: `check 0 (0.1 s), law 1 (2.3 s), …`.
    pub fn timings(&self) -> String {
        let parts: Vec<String> = self
            .runs
            .iter()
            .map(|r| {
                let code = match (r.timed_out, r.code) {
                    (true, _) => "timeout".to_string(),
                    (false, Some(c)) => c.to_string(),
                    (false, None) => "signal".to_string(),
                };
                format!("{} {code} ({:.1} s)", r.tag, r.secs)
            })
            .collect();
        parts.join(", ")
    }

    /// The clean error message of the first failed command, numbers replaced by `#`
    /// (for the histogram of clean failures).
    pub fn clean_message(&self) -> Option<String> {
        if !self.findings.is_empty() {
            return None;
        }
        let r = self.runs.iter().find(|r| !r.ok())?;
        let msg = r.message();
        let msg = msg.strip_prefix("error: ").unwrap_or(&msg);
        // Drop the path of the law.toml (or twin.toml) file.
        let msg = match msg.split_once(".toml: ") {
            Some((_, m)) => m,
            None => msg,
        };
        let mut s = String::new();
        let mut last_hash = false;
        for c in msg.chars() {
            if c.is_ascii_digit() || (last_hash && matches!(c, '.' | 'e' | '-' | '+')) {
                if !last_hash {
                    s.push('#');
                }
                last_hash = true;
            } else {
                s.push(c);
                last_hash = false;
            }
        }
        Some(format!("{}: {}", r.tag, shorten(&s, 160)))
    }
}

/// For reproducers of false verdicts: every command must succeed and the law must be
/// certified; otherwise a [`Class::Refused`] finding.
pub fn expect_certified(report: &mut Report) {
    let certified = report
        .runs
        .iter()
        .find(|r| r.tag == "law")
        .is_some_and(Run::certified);
    if let Some(r) = report.runs.iter().find(|r| !r.ok()) {
        report.findings.push(Finding {
            class: Class::Refused,
            command: r.tag.clone(),
            detail: format!("expected a certified law, got {}", r.short()),
        });
    } else if !certified {
        report.findings.push(Finding {
            class: Class::Refused,
            command: "law".into(),
            detail: "expected a certified law, got no certificate line that holds".into(),
        });
    }
}

/// For reproducers of wrong verdicts: no command may fail with a message containing
/// `text`; otherwise a [`Class::WrongVerdict`] finding.
pub fn expect_not(report: &mut Report, text: &str) {
    // The message after the file name: the case's directory is named after the
    // reproducer, whose name may well contain the text.
    let says = |stderr: &str| {
        stderr
            .lines()
            .any(|l| l.split_once(".toml: ").map_or(l, |(_, m)| m).contains(text))
    };
    if let Some(r) = report.runs.iter().find(|r| says(&r.stderr)) {
        report.findings.push(Finding {
            class: Class::WrongVerdict,
            command: r.tag.clone(),
            detail: format!("the message must not say {text:?}: {}", r.short()),
        });
    }
}

/// Classifies one command's exit.
fn judge(run: &Run) -> Option<Finding> {
    let finding = |class, detail: String| {
        Some(Finding {
            class,
            command: run.tag.clone(),
            detail,
        })
    };
    if run.timed_out {
        return finding(Class::Hang, format!("no exit after {:.0} s", run.secs));
    }
    if run.code == Some(101) || run.stderr.contains("panicked") {
        let line = run
            .stderr
            .lines()
            .find(|l| l.contains("panicked"))
            .map(|l| {
                // The panic message is on the next line in recent Rust versions.
                let mut it = run.stderr.lines().skip_while(|x| *x != l);
                let first = it.next().unwrap_or("");
                let second = it.next().unwrap_or("");
                format!("{first} {second}")
            })
            .unwrap_or_else(|| run.message());
        return finding(
            Class::Panic,
            format!("exit {:?}: {}", run.code, shorten(&line, 300)),
        );
    }
    let Some(code) = run.code else {
        return finding(
            Class::Crash,
            format!("killed by a signal: {}", run.message()),
        );
    };
    if code == 0 {
        return None;
    }
    let lines: Vec<&str> = run
        .stderr
        .lines()
        .filter(|l| !l.trim().is_empty())
        .collect();
    if code != 1 && code != 2 {
        return finding(
            Class::Message,
            format!("exit {code} (expected 1 or 2): {}", run.message()),
        );
    }
    if lines.len() != 1 || !lines[0].starts_with("error:") {
        return finding(
            Class::Message,
            format!(
                "exit {code} with {} stderr lines (expected one `error:` line): {}",
                lines.len(),
                run.message()
            ),
        );
    }
    if lines[0].contains("bug in icgen") {
        return finding(Class::Bug, format!("exit {code}: {}", run.message()));
    }
    let longest_digits = lines[0]
        .split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0);
    if longest_digits >= 20 {
        return finding(
            Class::Message,
            format!(
                "exit {code} with a {longest_digits}-digit number: {}",
                run.message()
            ),
        );
    }
    if lines[0].chars().count() > 2000 {
        return finding(
            Class::Message,
            format!(
                "exit {code} with a message of {} characters: {}",
                lines[0].chars().count(),
                run.message()
            ),
        );
    }
    None
}

/// Runs `case` and judges it.
pub fn run_case(settings: &Settings, case: &Case, slot: &str) -> Report {
    let start = Instant::now();
    let dir = settings.work.join(slot);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("case directory");
    let law = dir.join("law.toml");
    std::fs::write(&law, &case.toml).expect("write law.toml");
    let json = dir.join("law.json");
    let out = dir.join("out");
    let os = |s: &'static str| std::ffi::OsStr::new(s);
    let limit = match case.commands {
        Commands::CheckAndSets => settings.limit.min(LARGE_LIMIT),
        Commands::Full => settings.limit,
    };
    let run_icgen = |dir: &Path, tag: &str, args: &[&std::ffi::OsStr]| {
        run_icgen(settings, dir, tag, args, limit)
    };
    let mut runs = vec![run_icgen(&dir, "check", &[os("check"), law.as_os_str()])];
    match case.commands {
        Commands::CheckAndSets => {
            runs.push(run_icgen(&dir, "sets", &[os("sets"), law.as_os_str()]));
        }
        Commands::Full => {
            runs.push(run_icgen(
                &dir,
                "law",
                &[os("law"), law.as_os_str(), os("--json"), json.as_os_str()],
            ));
            // `--json FILE` replaces nothing: the listing (with the certificate line)
            // still goes to stdout.
            runs.push(run_icgen(&dir, "verify", &[os("verify"), law.as_os_str()]));
            runs.push(run_icgen(
                &dir,
                "--target c",
                &[
                    os("--target"),
                    os("c"),
                    law.as_os_str(),
                    os("-o"),
                    out.as_os_str(),
                ],
            ));
        }
    }
    let mut findings: Vec<Finding> = runs.iter().filter_map(judge).collect();
    let by_tag = |t: &str| runs.iter().find(|r| r.tag == t);
    let mut closed_loop = None;
    let mut extra = Vec::new();
    if case.commands == Commands::Full {
        let (check, law_run, verify, target) = (
            by_tag("check").unwrap(),
            by_tag("law").unwrap(),
            by_tag("verify").unwrap(),
            by_tag("--target c").unwrap(),
        );
        if law_run.ok() && !law_run.certified() {
            let n_viol = law_run
                .stdout
                .lines()
                .filter(|l| l.trim_start().starts_with("region "))
                .count();
            let line = law_run
                .stdout
                .lines()
                .find(|l| l.starts_with("certificate:"))
                .unwrap_or("no certificate line")
                .to_string();
            findings.push(Finding {
                class: Class::Uncertified,
                command: "law".into(),
                detail: format!(
                    "law exit 0 but {} ({} violations listed; verify: {})",
                    shorten(&line, 200),
                    n_viol,
                    verify.short()
                ),
            });
        }
        let mut inconsistent = |command: &str, detail: String| {
            findings.push(Finding {
                class: Class::Inconsistent,
                command: command.into(),
                detail,
            })
        };
        if !check.ok() && law_run.ok() {
            inconsistent("check/law", format!("{} but law exit 0", check.short()));
        }
        if law_run.certified() != verify.ok() && !law_run.timed_out && !verify.timed_out {
            inconsistent(
                "law/verify",
                format!(
                    "law {} but {}",
                    if law_run.certified() {
                        "certified"
                    } else {
                        "not certified"
                    },
                    verify.short()
                ),
            );
        }
        if (verify.ok() || law_run.certified()) && !target.ok() && !target.timed_out {
            inconsistent(
                "verify/--target",
                format!(
                    "verify {} but {}",
                    if verify.ok() { "exit 0" } else { "failed" },
                    target.short()
                ),
            );
        }
        if target.ok() && !verify.ok() && !verify.timed_out {
            inconsistent(
                "--target/verify",
                format!("--target exit 0 but {}", verify.short()),
            );
        }
        if let Some(why) = &case.expect_invalid {
            if law_run.code != Some(2) && !law_run.timed_out {
                findings.push(Finding {
                    class: Class::Accepted,
                    command: "law".into(),
                    detail: format!("{why}, but {}", law_run.short()),
                });
            }
        }
        if let Some(twin) = &case.twin {
            let twin_path = dir.join("twin.toml");
            std::fs::write(&twin_path, twin).expect("write twin.toml");
            let t = run_icgen(
                &dir,
                "law (unscaled twin)",
                &[os("law"), twin_path.as_os_str()],
            );
            if let Some(f) = judge(&t) {
                findings.push(f);
            }
            // Same verdict in both units: both certified, or both failing with the same
            // exit status.
            let verdict = |r: &Run| (r.code, r.certified());
            if verdict(&t) != verdict(law_run) && !t.timed_out && !law_run.timed_out {
                findings.push(Finding {
                    class: Class::Units,
                    command: "law".into(),
                    detail: format!(
                        "unscaled twin {}, scaled plant {}",
                        if t.certified() {
                            "certified".to_string()
                        } else {
                            t.short()
                        },
                        if law_run.certified() {
                            "certified".to_string()
                        } else {
                            law_run.short()
                        }
                    ),
                });
            }
            extra.push(t);
        }
        if target.ok() {
            if let Some(plant) = &case.plant {
                match closed_loop_check(plant, &json, &out, &dir, settings) {
                    Ok((stats, mut more)) => {
                        findings.append(&mut more);
                        closed_loop = Some(stats);
                    }
                    Err(e) => findings.push(Finding {
                        class: Class::Driver,
                        command: "closed loop".into(),
                        detail: e,
                    }),
                }
            }
        }
    }
    runs.append(&mut extra);
    let report = Report {
        label: case.label.clone(),
        description: case.description.clone(),
        dir: dir.clone(),
        runs,
        findings,
        closed_loop,
        secs: start.elapsed().as_secs_f64(),
    };
    if report.findings.is_empty() && !settings.keep_all {
        let _ = std::fs::remove_dir_all(&dir);
    }
    report
}

// ---------------------------------------------------------------------------------
// Domain sampling (hit-and-run from the origin) and the closed loop in C.

fn json_matrix(v: &serde_json::Value) -> Option<DMatrix<f64>> {
    let rows = v.as_array()?;
    let n = rows.first()?.as_array()?.len();
    let mut m = DMatrix::zeros(rows.len(), n);
    for (i, r) in rows.iter().enumerate() {
        let r = r.as_array()?;
        if r.len() != n {
            return None;
        }
        for (j, x) in r.iter().enumerate() {
            m[(i, j)] = x.as_f64()?;
        }
    }
    Some(m)
}

fn json_vector(v: &serde_json::Value) -> Option<DVector<f64>> {
    let xs = v.as_array()?;
    let mut out = DVector::zeros(xs.len());
    for (i, x) in xs.iter().enumerate() {
        out[i] = x.as_f64()?;
    }
    Some(out)
}

/// The chord `{x + t d : A(x + t d) <= b}` as `[t_lo, t_hi]`.
fn chord(a: &DMatrix<f64>, b: &DVector<f64>, x: &DVector<f64>, d: &DVector<f64>) -> (f64, f64) {
    let ad = a * d;
    let slack = b - a * x;
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for i in 0..b.len() {
        if ad[i] > 0.0 {
            hi = hi.min(slack[i] / ad[i]);
        } else if ad[i] < 0.0 {
            lo = lo.max(slack[i] / ad[i]);
        }
    }
    (lo.min(0.0), hi.max(0.0))
}

/// Random states of the domain `{A x <= b}`: `interior` by hit-and-run from the origin
/// and `boundary` on rays from the origin; directions scaled by the domain's extent
/// along each axis (badly scaled domains).
fn domain_samples(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    interior: usize,
    boundary: usize,
    rng: &mut SplitMix64,
) -> Vec<DVector<f64>> {
    let n = a.ncols();
    let origin = DVector::zeros(n);
    let extent = DVector::from_fn(n, |i, _| {
        let e = DVector::from_fn(n, |j, _| if i == j { 1.0 } else { 0.0 });
        let (lo, hi) = chord(a, b, &origin, &e);
        let w = hi - lo;
        if w.is_finite() && w > 0.0 {
            w
        } else {
            1.0
        }
    });
    let direction = |rng: &mut SplitMix64| rng.unit_vector(n).component_mul(&extent);
    let mut out = Vec::new();
    let mut x = origin.clone();
    for _ in 0..interior {
        for _ in 0..5 {
            let d = direction(rng);
            let (lo, hi) = chord(a, b, &x, &d);
            if lo.is_finite() && hi.is_finite() {
                x += &d * rng.range(lo, hi);
            }
        }
        out.push(x.clone());
    }
    for _ in 0..boundary {
        let d = direction(rng);
        let (_, hi) = chord(a, b, &origin, &d);
        if hi.is_finite() {
            out.push(&d * (hi * (1.0 - 1e-12)));
        }
    }
    out
}

fn c_vec(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
    format!("{{{}}}", parts.join(", "))
}

fn c_mat(m: &DMatrix<f64>) -> String {
    let rows: Vec<String> = (0..m.nrows())
        .map(|i| c_vec(&m.row(i).iter().copied().collect::<Vec<_>>()))
        .collect();
    format!("{{{}}}", rows.join(", "))
}

/// The closed-loop driver: from every start, `steps` steps of
/// `x+ = Σ λ_j (A_j x + B_j u) + D w` with `u` from the emitted code, λ random on the
/// simplex (a single vertex one step in four), w a random vertex of W or a random
/// convex combination; it prints the worst relative excess over X and U and counts.
fn driver_source(plant: &PlantData, starts: &[DVector<f64>], steps: usize, seed: u64) -> String {
    let p = &plant.prefix;
    let q = plant.a.len();
    let nw = plant.d.ncols();
    let wv: Vec<DVector<f64>> = if plant.w_vertices.is_empty() {
        vec![DVector::zeros(nw)]
    } else {
        plant.w_vertices.clone()
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "#include <math.h>\n#include <stdint.h>\n#include <stdio.h>\n#include \"{p}.h\"\n"
    );
    let _ = writeln!(
        s,
        "#define NX {}\n#define NU {}\n#define NQ {q}\n#define NXR {}\n#define NUR {}\n#define NW {nw}\n#define NWV {}\n#define HAS_W {}\n#define NS {}\n#define STEPS {steps}\n",
        plant.nx,
        plant.nu,
        plant.xg.len(),
        plant.ug.len(),
        wv.len(),
        i32::from(!plant.w_vertices.is_empty()),
        starts.len()
    );
    let mats = |ms: &[DMatrix<f64>]| {
        let parts: Vec<String> = ms.iter().map(c_mat).collect();
        format!("{{{}}}", parts.join(",\n  "))
    };
    let _ = writeln!(s, "static const double A[NQ][NX][NX] = {};", mats(&plant.a));
    let _ = writeln!(s, "static const double B[NQ][NX][NU] = {};", mats(&plant.b));
    let _ = writeln!(s, "static const double XF[NXR][NX] = {};", c_mat(&plant.xf));
    let _ = writeln!(
        s,
        "static const double XG[NXR] = {};",
        c_vec(plant.xg.as_slice())
    );
    let _ = writeln!(s, "static const double UF[NUR][NU] = {};", c_mat(&plant.uf));
    let _ = writeln!(
        s,
        "static const double UG[NUR] = {};",
        c_vec(plant.ug.as_slice())
    );
    let _ = writeln!(s, "static const double D[NX][NW] = {};", c_mat(&plant.d));
    let wm = DMatrix::from_fn(wv.len(), nw, |i, j| wv[i][j]);
    let _ = writeln!(s, "static const double WV[NWV][NW] = {};", c_mat(&wm));
    let xm = DMatrix::from_fn(starts.len(), plant.nx, |i, j| starts[i][j]);
    let _ = writeln!(s, "static const double X0[NS][NX] = {};", c_mat(&xm));
    let _ = writeln!(s, "static uint64_t rng_state = {seed}u;");
    s += r#"
static double uniform01(void) {
    uint64_t z;
    rng_state += 0x9E3779B97F4A7C15u;
    z = rng_state;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    z ^= z >> 31;
    return (double)(z >> 11) * (1.0 / 9007199254740992.0);
}

static void simplex(double *lam, int n) {
    double sum = 0.0;
    int j;
    if (uniform01() < 0.25) {
        int pick = (int)(uniform01() * n);
        for (j = 0; j < n; j++) lam[j] = j == pick ? 1.0 : 0.0;
        return;
    }
    for (j = 0; j < n; j++) { lam[j] = -log(1.0 - uniform01()); sum += lam[j]; }
    for (j = 0; j < n; j++) lam[j] /= sum;
}

static double excess(const double *f, double g, const double *v, int n) {
    double s = 0.0;
    int i;
    for (i = 0; i < n; i++) s += f[i] * v[i];
    return (s - g) / fabs(g);
}

int main(void) {
    double worst_x = 0.0, worst_u = 0.0;
    int worst_start = -1, worst_step = -1;
    long left = 0, start_rejected = 0, nonfinite = 0, steps = 0;
    int s, k, i, j, r;
    for (s = 0; s < NS; s++) {
        double x[NX];
        for (i = 0; i < NX; i++) x[i] = X0[s][i];
        for (k = 0; k < STEPS; k++) {
            PREFIX_real xr[NX], ur[NU];
            double u[NU], xn[NX], lam[NQ], w[NW], mu[NWV];
            int st;
            for (i = 0; i < NX; i++) xr[i] = (PREFIX_real)x[i];
            st = PREFIX_eval(xr, ur);
            if (st != 0) { if (k == 0) start_rejected++; else left++; }
            for (j = 0; j < NU; j++) { u[j] = (double)ur[j]; if (!isfinite(u[j])) nonfinite++; }
            if (st == 0) {
                for (r = 0; r < NUR; r++) {
                    double e = excess(UF[r], UG[r], u, NU);
                    if (e > worst_u) worst_u = e;
                }
            }
            simplex(lam, NQ);
            for (i = 0; i < NX; i++) {
                xn[i] = 0.0;
                for (j = 0; j < NQ; j++) {
                    double v = 0.0;
                    int c;
                    for (c = 0; c < NX; c++) v += A[j][i][c] * x[c];
                    for (c = 0; c < NU; c++) v += B[j][i][c] * u[c];
                    xn[i] += lam[j] * v;
                }
            }
            if (HAS_W) {
                if (uniform01() < 0.5) {
                    int pick = (int)(uniform01() * NWV);
                    for (j = 0; j < NWV; j++) mu[j] = j == pick ? 1.0 : 0.0;
                } else {
                    simplex(mu, NWV);
                }
                for (i = 0; i < NW; i++) { w[i] = 0.0; for (j = 0; j < NWV; j++) w[i] += mu[j] * WV[j][i]; }
                for (i = 0; i < NX; i++) for (j = 0; j < NW; j++) xn[i] += D[i][j] * w[j];
            }
            for (r = 0; r < NXR; r++) {
                double e = excess(XF[r], XG[r], xn, NX);
                if (e > worst_x) { worst_x = e; worst_start = s; worst_step = k + 1; }
            }
            for (i = 0; i < NX; i++) x[i] = isfinite(xn[i]) ? xn[i] : 0.0;
            steps++;
        }
    }
    printf("worst_x %.17g\nworst_start %d\nworst_step %d\nworst_u %.17g\nleft %ld\nstart_rejected %ld\nnonfinite %ld\nsteps %ld\n",
           worst_x, worst_start, worst_step, worst_u, left, start_rejected, nonfinite, steps);
    return 0;
}
"#;
    s.replace("PREFIX_real", &format!("{p}_real"))
        .replace("PREFIX_eval", &format!("{p}_eval"))
}

/// Relative excess over X (or U) the closed loop may show.
pub const VIOLATION_LIMIT: f64 = 1e-6;
const COVERAGE_SAMPLES: usize = 300;

fn closed_loop_check(
    plant: &PlantData,
    json: &Path,
    out: &Path,
    dir: &Path,
    settings: &Settings,
) -> Result<(LoopStats, Vec<Finding>), String> {
    let text = std::fs::read_to_string(json).map_err(|e| format!("law.json: {e}"))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("law.json does not parse: {e}"))?;
    let da = json_matrix(&v["domain"]["A"]).ok_or("law.json: no domain.A")?;
    let db = json_vector(&v["domain"]["b"]).ok_or("law.json: no domain.b")?;
    let regions: Vec<(DMatrix<f64>, DVector<f64>)> = v["regions"]
        .as_array()
        .ok_or("law.json: no regions")?
        .iter()
        .filter_map(|r| Some((json_matrix(&r["A"])?, json_vector(&r["b"])?)))
        .collect();
    let mut findings = Vec::new();
    let mut rng = SplitMix64::new(0x1c9e_u64 ^ text.len() as u64);
    if db.iter().any(|&b| b <= 0.0) {
        findings.push(Finding {
            class: Class::Coverage,
            command: "law --json".into(),
            detail: "the origin is not inside the domain".into(),
        });
    }
    // Coverage: every sampled domain state lies in some region.
    let samples = domain_samples(&da, &db, COVERAGE_SAMPLES, 40, &mut rng);
    let mut uncovered = Vec::new();
    for x in &samples {
        let inside = regions.iter().any(|(a, b)| {
            let ax = a * x;
            (0..b.len()).all(|i| {
                let scale = 1.0f64.max(b[i].abs()).max(a.row(i).norm() * x.norm());
                ax[i] <= b[i] + 1e-7 * scale
            })
        });
        if !inside {
            uncovered.push(x.clone());
        }
    }
    if let Some(x) = uncovered.first() {
        findings.push(Finding {
            class: Class::Coverage,
            command: "law --json".into(),
            detail: format!(
                "{} of {} domain states in no region, e.g. x = {:?}",
                uncovered.len(),
                samples.len(),
                x.as_slice()
            ),
        });
    }
    // The closed loop through the emitted C.
    let interior = settings.starts / 2;
    let starts = domain_samples(&da, &db, interior, settings.starts - interior, &mut rng);
    let src = driver_source(plant, &starts, settings.steps, rng.next_u64() >> 1);
    let driver_c = dir.join("driver.c");
    std::fs::write(&driver_c, src).map_err(|e| format!("driver.c: {e}"))?;
    let exe = dir.join("driver");
    let law_c = out.join(format!("{}.c", plant.prefix));
    let cc = Command::new("gcc")
        .args(["-std=c99", "-O2", "-w", "-I"])
        .arg(out)
        .arg(&driver_c)
        .arg(&law_c)
        .args(["-lm", "-o"])
        .arg(&exe)
        .output()
        .map_err(|e| format!("cannot run gcc: {e}"))?;
    if !cc.status.success() {
        return Err(format!(
            "gcc failed on the emitted C: {}",
            shorten(&String::from_utf8_lossy(&cc.stderr), 400)
        ));
    }
    let run = run_program(&exe, dir, "driver", &[], settings.limit);
    if !run.ok() {
        return Err(format!("the driver {}", run.short()));
    }
    let mut figures = BTreeMap::new();
    for line in run.stdout.lines() {
        if let Some((k, v)) = line.split_once(' ') {
            figures.insert(k.to_string(), v.trim().parse::<f64>().unwrap_or(f64::NAN));
        }
    }
    let get = |k: &str| figures.get(k).copied().unwrap_or(f64::NAN);
    let stats = LoopStats {
        worst_x: get("worst_x"),
        worst_u: get("worst_u"),
        left: get("left") as u64,
        start_rejected: get("start_rejected") as u64,
        nonfinite: get("nonfinite") as u64,
        steps: get("steps") as u64,
        starts: starts.len(),
        uncovered: uncovered.len(),
        coverage_samples: samples.len(),
    };
    let real = if plant.float { "float" } else { "double" };
    let mut push = |class, detail: String| {
        findings.push(Finding {
            class,
            command: format!("emitted C ({real})"),
            detail,
        })
    };
    if stats.worst_x.is_nan() || stats.worst_x > VIOLATION_LIMIT {
        let (s, k) = (get("worst_start"), get("worst_step"));
        push(
            Class::XViolation,
            format!(
                "closed loop leaves X by {:.3e} relative (start {s}, step {k}; {} steps)",
                stats.worst_x, stats.steps
            ),
        );
    }
    if stats.worst_u.is_nan() || stats.worst_u > VIOLATION_LIMIT {
        push(
            Class::UViolation,
            format!(
                "u outside U by {:.3e} relative with status 0",
                stats.worst_u
            ),
        );
    }
    if stats.left > 0 {
        push(
            Class::LeftDomain,
            format!(
                "{} of {} closed-loop states outside the emitted domain",
                stats.left, stats.steps
            ),
        );
    }
    if stats.start_rejected > 0 {
        push(
            Class::DomainMismatch,
            format!(
                "{} of {} start states of the JSON domain get status != 0",
                stats.start_rejected,
                starts.len()
            ),
        );
    }
    if stats.nonfinite > 0 {
        push(
            Class::NonFinite,
            format!("{} non-finite inputs", stats.nonfinite),
        );
    }
    Ok((stats, findings))
}

/// A table of the findings by class (count, first case, detail) and the most common
/// clean failures, for the end of a campaign.
pub fn summary(reports: &[Report]) -> String {
    let mut s = String::new();
    let total: f64 = reports.iter().map(|r| r.secs).sum();
    let ok = reports
        .iter()
        .filter(|r| r.findings.is_empty() && r.runs.iter().all(Run::ok))
        .count();
    let clean = reports
        .iter()
        .filter(|r| r.findings.is_empty() && !r.runs.iter().all(Run::ok))
        .count();
    let failed = reports.len() - ok - clean;
    let _ = writeln!(
        s,
        "{} cases in {total:.1} s: {ok} OK, {clean} clean failures, {failed} with findings",
        reports.len()
    );
    let mut classes: BTreeMap<Class, Vec<(&Report, &Finding)>> = BTreeMap::new();
    for r in reports {
        for f in &r.findings {
            classes.entry(f.class).or_default().push((r, f));
        }
    }
    for (class, list) in &classes {
        let mut cases: Vec<&str> = list.iter().map(|(r, _)| r.label.as_str()).collect();
        cases.dedup();
        let _ = writeln!(
            s,
            "  {:<16} {:>3} in {} cases, e.g. {}:",
            class.as_str(),
            list.len(),
            cases.len(),
            list[0].0.label
        );
        let _ = writeln!(
            s,
            "      [{}] {}",
            list[0].1.command,
            shorten(&list[0].1.detail, 400)
        );
    }
    let mut hist: BTreeMap<String, usize> = BTreeMap::new();
    for r in reports {
        if let Some(m) = r.clean_message() {
            *hist.entry(m).or_default() += 1;
        }
    }
    let mut hist: Vec<_> = hist.into_iter().collect();
    hist.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    if !hist.is_empty() {
        let _ = writeln!(s, "clean failures by message:");
        for (m, c) in hist.iter().take(40) {
            let _ = writeln!(s, "  {c:>4}  {m}");
        }
    }
    s
}
