//! The real `wsmap` binary in a temporary directory: header exactness, `5g` parsing, stdin,
//! and bad input (one clear stderr line, exit status 2, no output file left behind).

mod common;

use common::text;
use std::io::Write;
use std::path::Path;
use std::process::{Output, Stdio};

const HEADER: &str = "x,y,z,leg_length,spring_force,rho1,rho2,rho3,t1_min,t2_min,t3_min,t1_max,t2_max,t3_max,t_min,t_max,accel_max,reachable,feasible";

/// The shared runner with this file's argument order (stdin, when given, before the folder).
fn wsmap(args: &[&str], stdin: Option<&str>, dir: &Path) -> Output {
    common::wsmap_stdin(args, stdin.unwrap_or(""), dir)
}

const POINTS: &str = "x,y,z\n0,0,0.95\n0.1,0.05,0.8\n0,0,0\n";

#[test]
fn header_is_exact_and_rows_parse_at_full_precision() {
    let dir = tempfile::tempdir().unwrap();
    let out = wsmap(
        &["eval", "--points", "-", "--backend", "cpu"],
        Some(POINTS),
        dir.path(),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let s = text(&out.stdout);
    let mut lines = s.lines();
    assert_eq!(lines.next().unwrap(), HEADER);
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    assert_eq!(rows.len(), 3);
    for r in &rows {
        assert_eq!(r.len(), 19);
        for f in r {
            f.parse::<f64>().unwrap();
        }
    }
    // h = 0.95 on the axis for the paper's design: T_min = −41.18 N at 5 g (hand-derived).
    let t_min: f64 = rows[0][14].parse().unwrap();
    assert!((t_min + 41.1826).abs() < 1e-3);
    assert_eq!(&rows[0][17..], ["1", "0"]);
    // The singular origin: NaN tensions, flags 0, one warning line.
    assert_eq!(rows[2][8], "NaN");
    assert_eq!(&rows[2][17..], ["0", "0"]);
    let err = text(&out.stderr);
    assert_eq!(
        err.lines().filter(|l| l.contains("singular")).count(),
        1,
        "{err}"
    );
}

#[test]
fn accel_in_g_equals_accel_in_mps2_and_dirs_change_bounds() {
    let dir = tempfile::tempdir().unwrap();
    let run = |extra: &[&str]| {
        let mut a = vec!["eval", "--points", "-", "--backend", "cpu", "--quiet"];
        a.extend_from_slice(extra);
        let o = wsmap(&a, Some(POINTS), dir.path());
        assert!(o.status.success(), "{}", text(&o.stderr));
        text(&o.stdout)
    };
    assert_eq!(run(&["--accel", "2g"]), run(&["--accel", "19.62"]));
    assert_ne!(run(&["--accel", "2g"]), run(&["--accel", "3g"]));
    assert_ne!(run(&[]), run(&["--dirs", "64"]));
    assert_eq!(run(&[]), run(&["--dirs", "exact"]));
}

#[test]
fn config_file_and_flags_combine_and_config_prints_a_parsable_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = wsmap(&["config"], None, dir.path());
    assert!(out.status.success());
    std::fs::write(
        dir.path().join("c.toml"),
        text(&out.stdout).replace("k = 1300.0", "k = 900.0"),
    )
    .unwrap();
    let a = wsmap(
        &[
            "eval",
            "--points",
            "-",
            "--config",
            "c.toml",
            "--backend",
            "cpu",
        ],
        Some(POINTS),
        dir.path(),
    );
    let b = wsmap(
        &["eval", "--points", "-", "--k", "900", "--backend", "cpu"],
        Some(POINTS),
        dir.path(),
    );
    let c = wsmap(
        &[
            "eval",
            "--points",
            "-",
            "--config",
            "c.toml",
            "--k",
            "1300",
            "--backend",
            "cpu",
        ],
        Some(POINTS),
        dir.path(),
    );
    let d = wsmap(
        &["eval", "--points", "-", "--backend", "cpu"],
        Some(POINTS),
        dir.path(),
    );
    assert!(a.status.success(), "{}", text(&a.stderr));
    assert_eq!(a.stdout, b.stdout);
    assert_eq!(c.stdout, d.stdout);
}

#[test]
fn output_file_is_written_and_not_overwritten_without_force() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "eval",
        "--points",
        "-",
        "-o",
        "out.csv",
        "--backend",
        "cpu",
        "--json",
    ];
    let o = wsmap(&args, Some(POINTS), dir.path());
    assert!(o.status.success(), "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["rows"], 3);
    assert_eq!(v["singular"], 1);
    assert_eq!(v["backend"]["kind"], "cpu");
    let first = std::fs::read_to_string(dir.path().join("out.csv")).unwrap();
    assert!(first.starts_with(HEADER));
    let o = wsmap(&args, Some("x,y,z\n0,0,0.9\n"), dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("out.csv")).unwrap(),
        first
    );
    let mut forced = args.to_vec();
    forced.push("--force");
    assert!(wsmap(&forced, Some("x,y,z\n0,0,0.9\n"), dir.path())
        .status
        .success());
    assert_eq!(
        std::fs::read_to_string(dir.path().join("out.csv"))
            .unwrap()
            .lines()
            .count(),
        2
    );
}

#[test]
fn bad_input_gives_one_line_exit_2_and_no_output_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("nocol.csv"), "x,y\n1,2\n").unwrap();
    std::fs::write(dir.path().join("text.csv"), "x,y,z\n0,0,0.9\n0,zero,0.9\n").unwrap();
    std::fs::write(dir.path().join("ok.csv"), POINTS).unwrap();
    std::fs::write(dir.path().join("bad.toml"), "[design]\nk = \"stiff\"\n").unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["--points", "nocol.csv"], "missing column `z`"),
        (
            &["--points", "text.csv"],
            "text.csv:3: column `y`: `zero` is not a number",
        ),
        (&["--points", "ok.csv", "--k", "-5"], "invalid k"),
        (&["--points", "ok.csv", "--ls", "-0.6"], "invalid ls"),
        (&["--points", "ok.csv", "--k", "NaN"], "invalid k"),
        (&["--points", "ok.csv", "--accel", "fast"], "fast"),
        (&["--points", "ok.csv", "--dirs", "0"], "--dirs"),
        (&["--points", "ok.csv", "--fmax", "5"], "fmax"),
        (&["--points", "ok.csv", "--bogus"], "--bogus"),
        (&["--points", "missing.csv"], "missing.csv"),
        (&["--points", "ok.csv", "--config", "bad.toml"], "bad.toml"),
        (
            &["--points", "ok.csv", "-o", "no/such/dir/out.csv"],
            "out.csv",
        ),
    ];
    for (extra, needle) in cases {
        let mut args = vec!["eval", "--backend", "cpu"];
        args.extend_from_slice(extra);
        if !extra.contains(&"-o") {
            args.extend_from_slice(&["-o", "out.csv"]);
        }
        let o = wsmap(&args, None, dir.path());
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(
            err.lines().count(),
            1,
            "{args:?}: more than one line: {err}"
        );
        assert!(err.contains(needle), "{args:?}: `{needle}` not in `{err}`");
        assert!(o.stdout.is_empty());
        let left: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains("out"))
            .collect();
        assert!(left.is_empty(), "{args:?} left {left:?}");
    }
}

#[test]
fn readme_eval_example_is_current() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let cmd = "$ wsmap eval --points examples/door.csv --backend cpu | cut -d, -f1-3,15-19\n";
    let start = readme.find(cmd).expect("README example") + cmd.len();
    let block = &readme[start..start + readme[start..].find("```").unwrap()];
    let o = common::wsmap(
        &["eval", "--points", "examples/door.csv", "--backend", "cpu"],
        Path::new(env!("CARGO_MANIFEST_DIR")),
    );
    assert!(o.status.success());
    let cut: String = text(&o.stdout)
        .lines()
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            [&f[0..3], &f[14..19]].concat().join(",") + "\n"
        })
        .collect();
    assert_eq!(block, cut, "README's eval example is stale");
}

/// Standard output closed by its reader before wsmap writes (`wsmap devices | grep -q …` under
/// `pipefail`, `wsmap eval … | head -1`): every command that prints to stdout exits 0 without a
/// word, never the panic of `println!` on a broken pipe. The reading end is closed before the
/// process starts, so the first write fails every time (no race).
#[test]
fn closed_stdout_is_a_quiet_success() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[&[&str]] = &[
        &["devices"],
        &["devices", "--json"],
        &["config"],
        &["eval", "--points", "-", "--backend", "cpu"],
        &["eval", "--points", "-", "--backend", "cpu", "-o", "-"],
        &[
            "eval",
            "--points",
            "-",
            "--backend",
            "cpu",
            "-o",
            "e.csv",
            "--json",
            "--force",
        ],
    ];
    for args in cases {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let mut child = common::command(args, dir.path())
            .stdin(Stdio::piped())
            .stdout(writer)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut input = child.stdin.take().unwrap();
        let _ = input.write_all(POINTS.as_bytes());
        drop(input);
        let out = child.wait_with_output().unwrap();
        let err = text(&out.stderr);
        assert!(
            out.status.success() && !err.contains("panicked"),
            "{args:?}: {:?} {err}",
            out.status
        );
    }
}

/// `-o .`, `-o out/.`, `-o q/r/..` name no folder of their own: refused before any work, one
/// line, exit 2, nothing created.
#[test]
fn dot_output_folders_are_refused_up_front() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("out")).unwrap();
    std::fs::create_dir_all(dir.path().join("q/r")).unwrap();
    for o in [".", "out/.", "q/r/.."] {
        let out = common::wsmap(
            &[
                "--grid",
                "8",
                "--slice-res",
                "16",
                "--backend",
                "cpu",
                "--force",
                "-o",
                o,
            ],
            dir.path(),
        );
        let err = common::refused(&out, "name the output folder itself");
        assert_eq!(err.lines().count(), 1, "{o}: {err}");
    }
    assert!(common::entries(&dir.path().join("out")).is_empty());
}

/// SIGINT while a run's stdout is blocked (a reader that stopped reading), before and after
/// its commit: the last line says what the output holds. `eval -o -` has streamed rows: they
/// are incomplete, not "nothing was written". A sweep blocked printing `--json` after its
/// commit: the folder holds the whole result (and it does).
#[test]
fn sigint_says_what_the_output_holds() {
    use std::io::Read;
    let dir = tempfile::tempdir().unwrap();
    let mut csv = String::from("x,y,z\n");
    for i in 0..200_000 {
        csv.push_str(&format!("0.{:05},0,0.8\n", i % 1000));
    }
    std::fs::write(dir.path().join("p.csv"), csv).unwrap();
    // `ready`: the moment to interrupt (streaming has begun; the commit is done).
    let interrupt = |args: &[&str], ready: &dyn Fn(&mut std::process::Child) -> bool| {
        let mut child = common::command(args, dir.path()).spawn().unwrap();
        let t = std::time::Instant::now();
        while !ready(&mut child) {
            assert!(t.elapsed().as_secs() < 120, "{args:?} never got there");
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        // Then nobody reads stdout: the process blocks on its full pipe.
        std::thread::sleep(std::time::Duration::from_millis(300));
        // SAFETY: signals the child process we spawned (still alive: blocked on stdout).
        unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
        let status = child.wait().unwrap();
        let mut err = String::new();
        child
            .stderr
            .take()
            .unwrap()
            .read_to_string(&mut err)
            .unwrap();
        (status.code(), err)
    };
    // Streaming has begun once the first bytes arrive.
    let streamed = |c: &mut std::process::Child| {
        let mut first = [0u8; 64];
        c.stdout.as_mut().unwrap().read_exact(&mut first).is_ok()
    };
    let eval = ["eval", "--points", "p.csv", "--backend", "cpu", "-o", "-"];
    let (code, err) = interrupt(&eval, &streamed);
    assert_eq!(code, Some(130), "{err}");
    assert!(
        err.contains("what was written to standard output is incomplete"),
        "{err}"
    );
    assert!(!err.contains("nothing was written"), "{err}");
    // Committed once the folder is in place (its summary.json inside).
    let committed = |_: &mut std::process::Child| dir.path().join("s/summary.json").exists();
    let sweep = [
        "sweep",
        "--k",
        "1000",
        "--ls",
        "0.3..=1.5",
        "--ls-num",
        "3000",
        "--grid",
        "4",
        "--backend",
        "cpu",
        "--json",
        "-o",
        "s",
    ];
    let (code, err) = interrupt(&sweep, &committed);
    assert_eq!(code, Some(130), "{err}");
    assert!(err.contains("s holds this run's whole result"), "{err}");
    let summary = std::fs::read_to_string(dir.path().join("s/summary.json")).unwrap();
    assert!(
        summary.contains("\"candidates\": 3000"),
        "the committed summary is whole"
    );
}

/// Unbounded input is bounded: `/dev/zero` as positions, directions or a configuration is one
/// line and exit 2, not an allocation failure; a header of 100k columns is refused at once.
/// A thread count above the CPUs is capped (and said), so a tiny sweep does not hang.
#[test]
fn unbounded_input_and_thread_counts_are_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let eval = |args: &[&str]| {
        common::wsmap(
            &[&["eval", "--backend", "cpu"][..], args].concat(),
            dir.path(),
        )
    };
    common::refused(&eval(&["--points", "/dev/zero"]), "longer than 1 MiB");
    common::refused(
        &eval(&["--points", "/dev/zero", "--config", "/dev/zero"]),
        "more than 16 MiB",
    );
    std::fs::write(dir.path().join("p.csv"), "x,y,z\n0,0,0.8\n").unwrap();
    common::refused(
        &eval(&["--points", "p.csv", "--dirs-file", "/dev/zero"]),
        "longer than 1 MiB",
    );
    let wide: Vec<String> = (0..100_000).map(|i| format!("c{i}")).collect();
    std::fs::write(dir.path().join("wide.csv"), wide.join(",") + "\n").unwrap();
    let t = std::time::Instant::now();
    common::refused(&eval(&["--points", "wide.csv"]), "more than 10000");
    assert!(t.elapsed().as_secs() < 20);
    let o = common::wsmap_env(
        &[
            "sweep",
            "--k",
            "1000",
            "--ls",
            "0.6",
            "--grid",
            "4",
            "--backend",
            "cpu",
            "-o",
            "s",
        ],
        dir.path(),
        &[("SLURM_CPUS_PER_TASK", "100000".to_string())],
    );
    common::ok(&o);
    let err = common::text(&o.stderr);
    assert!(
        err.contains("SLURM_CPUS_PER_TASK=100000 is more than the"),
        "{err}"
    );
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("s/summary.json")).unwrap()).unwrap();
    assert!(
        v["threads"].as_u64().unwrap()
            <= std::thread::available_parallelism().unwrap().get() as u64
    );
}

/// A newline in a path the error names is shown escaped: the error stays one line.
#[test]
fn a_newline_in_a_path_keeps_the_error_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let o = common::wsmap(
        &["eval", "--points", "no\nsuch.csv", "--backend", "cpu"],
        dir.path(),
    );
    let err = common::refused(&o, "no\\nsuch.csv");
    assert!(!err.trim_end().contains('\n'), "{err}");
}

/// `--backend auto` never picks the GPU for a robot its kernel cannot hold (17 cables): it
/// runs on the CPU and says why.
#[test]
fn auto_takes_the_cpu_for_more_cables_than_the_gpu_kernel_holds() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("p.csv"), "x,y,z\n0,0,0.8\n").unwrap();
    let cfg = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/corpus/cables17.toml");
    let o = common::wsmap(&["eval", "--config", cfg, "--points", "p.csv"], dir.path());
    common::ok(&o);
    let err = common::text(&o.stderr);
    assert!(
        err.contains("holds at most 16 cables and this robot has 17"),
        "{err}"
    );
    assert!(common::text(&o.stdout).lines().count() == 2);
}

/// `wsmap bench` of a robot the GPU kernel cannot hold says the GPU row is skipped (on
/// lavapipe in CI) instead of failing or printing nothing.
#[test]
fn bench_skips_the_gpu_row_for_too_many_cables() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/corpus/cables17.toml"
    ))
    .unwrap()
    .replace("leg = true", "leg = false");
    std::fs::write(dir.path().join("c.toml"), cfg).unwrap();
    let o = common::wsmap(
        &[
            "bench", "--config", "c.toml", "--grid", "6", "--repeat", "1",
        ],
        dir.path(),
    );
    common::ok(&o);
    let out = common::text(&o.stdout);
    assert!(
        out.contains("exact test (hyperplane shifting), CPU"),
        "{out}"
    );
    if std::env::var_os("WSMAP_REQUIRE_GPU").is_some() {
        assert!(
            out.contains("skipped, its kernel holds at most 16 cables"),
            "{out}"
        );
    }
}

/// Flags that do not apply to the robot are said, not silently taken: the spring design for a
/// robot without a leg, the three-group radii for a robot given by its anchors.
#[test]
fn flags_that_change_nothing_are_said() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("p.csv"), "x,y,z\n0,0,1\n").unwrap();
    let cfg = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/box8.toml");
    let o = common::wsmap(
        &[
            "eval",
            "--config",
            cfg,
            "--points",
            "p.csv",
            "--backend",
            "cpu",
            "--k",
            "500",
            "--platform-radius",
            "0.2",
        ],
        dir.path(),
    );
    common::ok(&o);
    let err = common::text(&o.stderr);
    assert!(err.contains("--k/--ls: this robot has no leg"), "{err}");
    assert!(err.contains("--platform-radius changes nothing"), "{err}");
}
