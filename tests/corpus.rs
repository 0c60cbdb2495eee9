//! The bad-input corpus (tests/corpus/cases.txt): malformed files, every flag's bad values, and
//! the degenerate inputs that once hung or aborted, each under a time limit. Then the output
//! edge cases: non-regular `-o` targets (made in a temporary folder, never under /dev), an
//! interrupted run (SIGINT: no staging left; SIGKILL: the next run removes it), and `--force`
//! killed at random moments (the target always holds one complete result).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Output};
use std::time::{Duration, Instant};

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus")
}

use common::{command, entries};

/// Runs with a wall-clock limit; a process still running then is killed and the test fails.
fn run_limited(args: &[String], dir: &Path, limit: Duration) -> Output {
    common::wsmap_limited(args, dir, limit)
}

#[test]
fn every_case_of_the_corpus() {
    let text = std::fs::read_to_string(corpus().join("cases.txt")).unwrap();
    let mut n = 0;
    let mut failures = Vec::new();
    for line in text.lines().map(str::trim) {
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let f: Vec<&str> = line.splitn(3, '|').map(str::trim).collect();
        assert_eq!(f.len(), 3, "bad corpus line: {line}");
        n += 1;
        let r = std::panic::catch_unwind(|| one_case(line, &f));
        if let Err(e) = r {
            failures.push(
                e.downcast_ref::<String>()
                    .cloned()
                    .unwrap_or_else(|| line.to_string()),
            );
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {n} cases failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
    assert!(n >= 50, "the corpus has {n} cases");
}

fn one_case(line: &str, f: &[&str]) {
    {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let args: Vec<String> = f[2]
            .split_whitespace()
            .map(|a| {
                a.replace("{c}", corpus().to_str().unwrap())
                    .replace("{o}", out.to_str().unwrap())
            })
            .collect();
        match f[0] {
            "refuse" => {
                let o = run_limited(&args, dir.path(), Duration::from_secs(60));
                let err = String::from_utf8_lossy(&o.stderr);
                assert_eq!(
                    o.status.code(),
                    Some(2),
                    "{line}: exit status; stderr: {err}"
                );
                let lines: Vec<&str> = err
                    .lines()
                    .filter(|l| !l.contains("XDG_RUNTIME_DIR"))
                    .collect();
                assert_eq!(lines.len(), 1, "{line}: one error line, got: {err}");
                assert!(
                    lines[0].contains(f[1]),
                    "{line}: `{}` not in `{}`",
                    f[1],
                    lines[0]
                );
                assert!(!lines[0].contains("panicked"), "{line}: {err}");
                assert!(!out.exists(), "{line}: output left at {}", out.display());
                assert!(
                    entries(dir.path()).is_empty(),
                    "{line}: left {:?}",
                    entries(dir.path())
                );
            }
            "ok" => {
                let secs: u64 = f[1].parse().unwrap();
                let o = run_limited(&args, dir.path(), Duration::from_secs(secs));
                assert!(
                    o.status.success(),
                    "{line}: {}",
                    String::from_utf8_lossy(&o.stderr)
                );
                assert!(out.exists(), "{line}: no output");
            }
            other => panic!("bad corpus kind {other}"),
        }
    }
}

fn mkfifo(p: &Path) {
    let c = std::ffi::CString::new(p.to_str().unwrap()).unwrap();
    // SAFETY: c is a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0);
}

fn s(a: &[&str]) -> Vec<String> {
    a.iter().map(|x| x.to_string()).collect()
}

#[test]
fn non_regular_output_targets_are_refused_never_replaced() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    let points = corpus().join("one_direction.csv");
    let fifo = dir.path().join("fifo");
    mkfifo(&fifo);
    let limit = Duration::from_secs(60);
    let o = run_limited(
        &s(&[
            "eval",
            "--points",
            points.to_str().unwrap(),
            "-o",
            "fifo",
            "--force",
        ]),
        dir.path(),
        limit,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("FIFO"));
    assert!(std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo());
    // An output folder given as a FIFO.
    let o = run_limited(
        &s(&["--grid", "8", "-o", "fifo", "--force", "--backend", "cpu"]),
        dir.path(),
        limit,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo());
    // A symlink to a regular file is written through; the link stays a link.
    std::fs::write(dir.path().join("real.csv"), "old").unwrap();
    std::os::unix::fs::symlink("real.csv", dir.path().join("link.csv")).unwrap();
    let o = run_limited(
        &s(&[
            "eval",
            "--points",
            points.to_str().unwrap(),
            "-o",
            "link.csv",
            "--force",
            "--backend",
            "cpu",
        ]),
        dir.path(),
        limit,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::symlink_metadata(dir.path().join("link.csv"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(std::fs::read_to_string(dir.path().join("real.csv"))
        .unwrap()
        .starts_with("x,y,z"));
    // `-o -` is standard output.
    let o = run_limited(
        &s(&[
            "eval",
            "--points",
            points.to_str().unwrap(),
            "-o",
            "-",
            "--backend",
            "cpu",
        ]),
        dir.path(),
        limit,
    );
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("x,y,z,leg_length"));
    assert!(!dir.path().join("-").exists());
    // A read-only folder is named as not writable (root ignores permissions: skip there).
    // SAFETY: geteuid has no preconditions.
    if unsafe { libc::geteuid() } != 0 {
        use std::os::unix::fs::PermissionsExt;
        let ro = dir.path().join("ro");
        std::fs::create_dir(&ro).unwrap();
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
        let o = run_limited(
            &s(&["--grid", "8", "-o", "ro/out", "--backend", "cpu"]),
            dir.path(),
            limit,
        );
        assert_eq!(o.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&o.stderr).contains("not writable"));
    }
}

fn staging_in(d: &Path) -> Vec<String> {
    entries(d)
        .into_iter()
        .filter(|n| n.contains(".wsmap-"))
        .collect()
}

/// Starts a map that takes a few seconds and waits until its staging folder exists.
fn start_slow_map(dir: &Path, out: &str, extra: &[&str]) -> Child {
    let args = s(&[
        &[
            "--grid",
            "256",
            "--slice-res",
            "200",
            "--backend",
            "cpu",
            "--quiet",
            "-o",
            out,
        ][..],
        extra,
    ]
    .concat());
    let child = command(&args, dir).spawn().unwrap();
    let start = Instant::now();
    while staging_in(dir).is_empty() {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "no staging folder appeared"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    child
}

#[test]
fn interrupted_runs_leave_no_staging() {
    let dir = tempfile::tempdir().unwrap();
    // SIGINT: the handler removes the staging folder and exits 130.
    let child = start_slow_map(dir.path(), "out", &[]);
    std::thread::sleep(Duration::from_millis(300));
    // SAFETY: sending a signal to our own child.
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let o = child.wait_with_output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        entries(dir.path()).is_empty(),
        "left {:?}",
        entries(dir.path())
    );
    // SIGTERM (what scancel sends first): the same.
    let child = start_slow_map(dir.path(), "out", &[]);
    // SAFETY: as above.
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    let _ = child.wait_with_output().unwrap();
    assert!(
        entries(dir.path()).is_empty(),
        "left {:?}",
        entries(dir.path())
    );
    // SIGKILL cannot be caught: the staging stays, and the next run into the same parent
    // removes it.
    let mut child = start_slow_map(dir.path(), "out", &[]);
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(staging_in(dir.path()).len(), 1);
    let o = run_limited(
        &s(&[
            "--grid",
            "8",
            "--slice-res",
            "16",
            "--backend",
            "cpu",
            "--quiet",
            "-o",
            "other",
        ]),
        dir.path(),
        Duration::from_secs(60),
    );
    assert!(o.status.success());
    assert_eq!(entries(dir.path()), ["other"]);
}

#[test]
fn force_killed_at_any_moment_leaves_one_complete_result() {
    let dir = tempfile::tempdir().unwrap();
    let map = |k: &str, out: &str, force: bool| {
        let mut a = s(&[
            "--k",
            k,
            "--grid",
            "40",
            "--slice-res",
            "40",
            "--backend",
            "cpu",
            "--quiet",
            "-o",
            out,
        ]);
        if force {
            a.push("--force".into());
        }
        a
    };
    let limit = Duration::from_secs(60);
    for (k, out) in [("1300", "ref1300"), ("1400", "ref1400"), ("1300", "out")] {
        assert!(run_limited(&map(k, out, false), dir.path(), limit)
            .status
            .success());
    }
    let files = entries(&dir.path().join("ref1300"));
    assert_eq!(files, entries(&dir.path().join("ref1400")));
    let read = |d: &str, f: &str| std::fs::read(dir.path().join(d).join(f)).unwrap();
    // Kill the --force rerun at spread-out moments; afterwards `out` is all 1300 or all 1400.
    let mut seen = [0usize; 2];
    for i in 0..12u64 {
        let mut child = command(
            &map(if i % 2 == 0 { "1400" } else { "1300" }, "out", true),
            dir.path(),
        )
        .spawn()
        .unwrap();
        std::thread::sleep(Duration::from_millis(40 + 90 * i));
        let _ = child.kill();
        let _ = child.wait();
        assert_eq!(entries(&dir.path().join("out")), files, "kill {i}: files");
        let npy = read("out", "t_min.npy");
        let which = if npy == read("ref1300", "t_min.npy") {
            0
        } else {
            1
        };
        let r = ["ref1300", "ref1400"][which];
        assert_eq!(
            npy,
            read(r, "t_min.npy"),
            "kill {i}: t_min.npy is neither result"
        );
        for f in [
            "accel_max.npy",
            "feasible.npy",
            "slices.csv",
            "workspace.vti",
        ] {
            assert_eq!(read("out", f), read(r, f), "kill {i}: {f} mixes two runs");
        }
        seen[which] += 1;
    }
    eprintln!(
        "after 12 kills: {} times the k = 1300 result, {} times k = 1400",
        seen[0], seen[1]
    );
}
