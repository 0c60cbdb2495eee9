//! The map (`wsmap --k … --ls …`): grid coverage, volume convergence against a closed form,
//! images, `.npy` / `.vti` read back by small independent parsers, CPU vs GPU flags, and the
//! command's refusals.

mod common;

use common::Rng;
use wsmap::backend::cpu::CpuBackend;
use wsmap::map::evaluate_fields;
use wsmap::model::{Accel, Config, Design};
use wsmap::physics::{evaluate, Directions, Vec3};
use wsmap::workspace::grid::reachable_box;
use wsmap::workspace::grid::Grid;

fn fields(cfg: &Config, n: usize, be: &mut dyn wsmap::backend::Backend) -> wsmap::map::Fields {
    let (lo, hi) = reachable_box(&cfg.mechanism, &cfg.design);
    let grid = Grid::spanning(lo, hi, [n, n, n]);
    evaluate_fields(
        be,
        cfg,
        &Directions::Exact,
        &grid,
        &indicatif::ProgressBar::hidden(),
    )
    .unwrap()
}

#[test]
fn the_box_covers_every_reachable_position() {
    let cfg = Config::default();
    let (lo, hi) = reachable_box(&cfg.mechanism, &cfg.design);
    let mut rng = Rng::new(21);
    let mut reachable = 0;
    for _ in 0..200_000 {
        let p = Vec3::new(
            rng.uniform(-1.5, 1.5),
            rng.uniform(-1.5, 1.5),
            rng.uniform(-0.5, 1.5),
        );
        if evaluate(
            &cfg.mechanism,
            &cfg.design,
            &cfg.requirements,
            &Directions::Exact,
            &p,
        )
        .reachable
        {
            reachable += 1;
            for a in 0..3 {
                assert!(
                    p[a] >= lo[a] && p[a] <= hi[a],
                    "reachable {p} outside the box"
                );
            }
        }
    }
    assert!(reachable > 1000);
}

#[test]
fn reachable_volume_converges_to_the_spherical_shell_sector() {
    // Without gravity every cable is taut at rest wherever the spring pushes (T⁰ = F_k ρ/(3p)),
    // so the reachable set is the spring range within the swing cone:
    // V = (2π/3)(1 − cos θ)(p_max³ − p_min³).
    let mut cfg = Config::default();
    cfg.mechanism.gravity = 0.0;
    cfg.requirements.accel = Accel::from_mps2(0.0);
    let (m, d) = (cfg.mechanism, cfg.design);
    let th = m.swing_limit_deg.to_radians();
    let exact = 2.0 * std::f64::consts::PI / 3.0
        * (1.0 - th.cos())
        * (d.leg_max(&m).powi(3) - d.leg_min(&m).powi(3));
    let mut cpu = CpuBackend::new();
    // Point counting is exact to O(1/n) (the boundary layer of cells); lattice effects make
    // the error non-monotone, so each refinement is held to a bound that halves.
    for n in [24, 48, 96] {
        let f = fields(&cfg, n, &mut cpu);
        let err = (f.volume(&f.reachable) - exact).abs() / exact;
        assert!(err < 0.5 / n as f64, "n = {n}: relative error {err}");
    }
}

#[test]
fn feasible_volumes_converge_with_gravity() {
    let cfg = Config::default();
    let mut cpu = CpuBackend::new();
    let v: Vec<[f64; 3]> = [20, 40, 80]
        .iter()
        .map(|&n| {
            let f = fields(&cfg, n, &mut cpu);
            [
                f.volume(&f.reachable),
                f.volume(&f.static_feasible),
                f.volume(&f.feasible),
            ]
        })
        .collect();
    for k in 0..3 {
        assert!(
            (v[2][k] - v[1][k]).abs() < (v[1][k] - v[0][k]).abs() + 1e-3 * v[2][k],
            "{v:?}"
        );
        assert!(v[2][k] > 0.0);
    }
    assert!(
        v[2][0] >= v[2][1] && v[2][1] >= v[2][2],
        "reachable ⊇ statically feasible ⊇ feasible: {v:?}"
    );
}

#[test]
fn cpu_and_gpu_fields_agree_on_flags() {
    let Some(mut gpu) = common::gpu_or_skip("map fields, GPU against CPU") else {
        return;
    };
    let cfg = Config {
        design: Design { k: 1700.0, ls: 0.7 },
        ..Config::default()
    };
    let c = fields(&cfg, 40, &mut CpuBackend::new());
    let g = fields(&cfg, 40, &mut gpu);
    for (name, a, b) in [
        ("reachable", &c.reachable, &g.reachable),
        ("static", &c.static_feasible, &g.static_feasible),
        ("feasible", &c.feasible, &g.feasible),
    ] {
        let diff = a.iter().zip(b.iter()).filter(|(x, y)| x != y).count();
        // Differences only where a value sits on a threshold (see tests/gpu.rs for the margins).
        assert!(
            diff <= a.len() / 2000,
            "{name}: {diff} of {} differ",
            a.len()
        );
    }
}

fn vti_array(file: &[u8], name: &str) -> Vec<u8> {
    // header_type="UInt64", appended raw: an 8-byte byte count before each array (no
    // truncation above 4 GiB, no base64).
    let text = String::from_utf8_lossy(&file[..file.len().min(4096)]);
    assert!(text.contains(r#"header_type="UInt64""#));
    assert!(text.contains(r#"<AppendedData encoding="raw">"#));
    wsmap::io::vti::read_appended(file, name).expect("array in the .vti")
}

#[test]
fn main_command_writes_images_fields_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("map");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "--k",
            "1300",
            "--ls",
            "0.6",
            "--grid",
            "20",
            "--slice-res",
            "40",
            "--backend",
            "cpu",
            "-o",
        ];
        args.push(out.to_str().unwrap());
        args.extend_from_slice(extra);
        common::wsmap(&args, std::path::Path::new("."))
    };
    let o = run(&["--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let on_disk: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["results"], on_disk["results"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("p_max") && err.contains("group"),
        "the why is on stderr: {err}"
    );
    assert_eq!(summary["results"]["task_cylinder"]["feasible"], false);
    assert!(
        (summary["results"]["task_cylinder"]["height_eq11"]
            .as_f64()
            .unwrap()
            - 0.20871)
            .abs()
            < 1e-4
    );

    // Images: every slice has four of the stated size, none blank.
    let slices = summary["slices"].as_array().unwrap();
    assert!(slices.len() >= 8);
    for s in slices {
        for f in s["images"].as_array().unwrap() {
            let img = image::open(out.join(f.as_str().unwrap()))
                .unwrap()
                .to_rgb8();
            assert_eq!(img.dimensions(), wsmap::render::SLICE_SIZE);
            let colours: std::collections::HashSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
            assert!(colours.len() > 20, "{f}: only {} colours", colours.len());
        }
    }
    assert!(out.join("index.png").exists() && out.join("slices.csv").exists());

    // .npy read back: counts match the volumes in the summary.
    let (descr, shape, data) = common::read_npy::<u8>(&out.join("reachable.npy"));
    assert_eq!(
        (descr.as_str(), shape.as_slice()),
        ("|u1", &[20usize, 20, 20][..])
    );
    let step: Vec<f64> = summary["inputs"]["grid"]["step"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let vol = data.iter().filter(|&&b| b == 1).count() as f64 * step.iter().product::<f64>();
    assert!(
        (vol - summary["results"]["volumes_m3"]["reachable"]
            .as_f64()
            .unwrap())
        .abs()
            < 1e-12
    );
    let (descr, _, tmin) = common::read_npy::<f64>(&out.join("t_min.npy"));
    assert_eq!(descr, "<f8");
    assert_eq!(tmin.len(), 8000);
    let tmin: Vec<u8> = tmin.iter().flat_map(|v| v.to_le_bytes()).collect();

    // .vti holds the same arrays.
    let vti = std::fs::read(out.join("workspace.vti")).unwrap();
    assert!(String::from_utf8_lossy(&vti[..1000]).contains(r#"WholeExtent="0 19 0 19 0 19""#));
    assert_eq!(vti_array(&vti, "reachable"), data);
    assert_eq!(vti_array(&vti, "t_min"), tmin);

    // An existing, non-empty folder is refused without --force, accepted with it.
    let o = run(&[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    assert!(run(&["--force", "--quiet"]).status.success());
}

/// `wsmap` arguments of the paper's design mapped at 105³ (small slices) on `backend` into
/// `out`.
fn map_105(backend: &str, out: &str) -> Vec<String> {
    let args = "--k 1300 --ls 0.6 --grid 105 --slice-res 16 --quiet --backend";
    let mut v: Vec<String> = args.split(' ').map(String::from).collect();
    v.extend([backend.into(), "-o".into(), out.into()]);
    v
}

/// At 105³ the value `.npy` files and the `.vti` pass the direct-write threshold (8 MiB) and
/// the planes (11 025 points) do not fall on the 1 MiB blocks: the files the command wrote
/// while computing hold exactly the fields computed here, on both backends.
#[test]
fn large_maps_write_exactly_their_fields_on_both_backends() {
    let n = 105;
    let dir = tempfile::tempdir().unwrap();
    let cfg = Config::default();
    for (name, mut be) in common::backends("the map's files on both backends") {
        let out = dir.path().join(name);
        let o = common::wsmap(
            &map_105(name, out.to_str().unwrap()),
            std::path::Path::new("."),
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let f = fields(&cfg, n, be.as_mut());
        let vti = std::fs::read(out.join("workspace.vti")).unwrap();
        for (field, want) in [
            ("reachable", &f.reachable),
            ("static_feasible", &f.static_feasible),
            ("feasible", &f.feasible),
        ] {
            let (_, shape, got) = common::read_npy::<u8>(&out.join(format!("{field}.npy")));
            assert_eq!(shape, [n, n, n]);
            assert!(got == *want, "{name}: {field}.npy");
            assert!(
                vti_array(&vti, field) == *want,
                "{name}: {field} in the .vti"
            );
        }
        for (field, want) in [
            ("t_min", &f.t_min),
            ("t_max", &f.t_max),
            ("accel_max", &f.accel_max),
        ] {
            let path = out.join(format!("{field}.npy"));
            assert!(std::fs::metadata(&path).unwrap().len() > 8 << 20);
            let (_, _, got) = common::read_npy::<f64>(&path);
            let same = |a: &[f64], b: &[f64]| {
                a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
            };
            assert!(same(&got, want), "{name}: {field}.npy");
            let bytes: Vec<u8> = want.iter().flat_map(|v| v.to_le_bytes()).collect();
            assert!(
                vti_array(&vti, field) == bytes,
                "{name}: {field} in the .vti"
            );
        }
        assert!(vti.ends_with(b"</VTKFile>\n"));
    }
}

/// A write that fails while the grid is still being computed (here the `.vti` passing a
/// 20 MB file-size limit, EFBIG): one line naming the file, exit status 2, and nothing left,
/// neither an output folder nor its staging.
#[test]
fn a_write_failing_mid_grid_leaves_nothing() {
    use std::os::unix::process::CommandExt;
    let dir = tempfile::tempdir().unwrap();
    let mut c = common::command(&map_105("cpu", "out"), dir.path());
    // SAFETY: only async-signal-safe calls between fork and exec.
    unsafe {
        c.pre_exec(|| {
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            let lim = libc::rlimit {
                rlim_cur: 20 << 20,
                rlim_max: 20 << 20,
            };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let o = c.output().unwrap();
    let err = common::refused(&o, "out/workspace.vti");
    assert!(err.contains("too large"), "{err}");
    assert!(
        common::entries(dir.path()).is_empty(),
        "{:?}",
        common::entries(dir.path())
    );
}

#[test]
fn refuses_huge_grids_and_unwritable_folders_before_work() {
    let dir = tempfile::tempdir().unwrap();
    let run = |args: &[&str]| common::wsmap(args, dir.path());
    // 1620³ points: 230 GB of files (the map keeps none of its fields in memory).
    let o = run(&["--grid", "1620", "--backend", "cpu"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--grid 1620") && err.contains("GiB") && err.contains("free"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1);
    let o = run(&["--grid", "2000", "--backend", "cpu"]);
    assert_eq!(o.status.code(), Some(2));
    std::fs::write(dir.path().join("file"), "x").unwrap();
    let o = run(&["--grid", "8", "--backend", "cpu", "-o", "file/sub"]);
    assert_eq!(o.status.code(), Some(2));
    let o = run(&["--k", "-1", "--grid", "8"]);
    assert_eq!(o.status.code(), Some(2));
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left.len(), 1, "{left:?}");
}

/// With no acceleration beyond g asked, the "why" names the rest tension near p_max, not a
/// "downward acceleration larger than g".
#[test]
fn why_at_one_g_or_less_speaks_of_the_rest_tension() {
    let dir = tempfile::tempdir().unwrap();
    let o = common::wsmap(
        &[
            "--accel",
            "0",
            "--grid",
            "12",
            "--slice-res",
            "16",
            "--backend",
            "cpu",
            "-o",
            "m",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(dir.path().join("m/summary.json")).unwrap();
    assert!(
        !text.contains("downward acceleration larger than g"),
        "{text}"
    );
    assert!(
        text.contains("only hold up the platform's weight"),
        "{text}"
    );
}

/// The same robot written two ways — the built-in three groups, and `examples/seed.toml` (three
/// anchors at the winch points and the leg: a square robot, the same closed form) — gives the
/// same files byte for byte: the map's data files, slices and meshes, `eval`'s CSV and the
/// sweep's files, with the defaults and with `--fmax`, `--accel 0` and `--box` (where
/// MODEL.md's two definitions of reachable once disagreed), on the CPU and on the GPU; the
/// summaries differ only where they record the input (the cable entries) and the timings.
#[test]
fn the_built_in_robot_and_seed_toml_map_alike() {
    let seed = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/seed.toml");
    let tmp = tempfile::tempdir().unwrap();
    let gpu = common::gpu_or_skip("both forms of the robot on the GPU").is_some();
    let backends: &[&str] = if gpu { &["cpu", "gpu"] } else { &["cpu"] };
    let cases: [&[&str]; 2] = [
        &[],
        &[
            "--fmax",
            "30",
            "--accel",
            "0",
            "--box=-0.3,0.3,-0.3,0.3,0.5,1.0",
        ],
    ];
    let points = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/cable_camera_points.csv"
    );
    let sweep: &[&str] = &[
        "sweep",
        "--k",
        "500..=3000",
        "--k-num",
        "6",
        "--ls",
        "0.4..=1.2",
        "--ls-num",
        "7",
        "--grid",
        "10",
    ];
    let mut n = 0;
    for b in backends {
        for extra in cases {
            let mut run = |command: &[&str], config: Option<&str>| {
                n += 1;
                let dir = tmp.path().join(format!("m{n}"));
                let mut a = command.to_vec();
                a.extend_from_slice(&["--backend", b, "--quiet"]);
                if command.is_empty() {
                    a.extend_from_slice(&["--grid", "20", "--slice-res", "16", "--mesh", "ply"]);
                    a.extend_from_slice(extra);
                } else {
                    a.extend(extra.iter().filter(|e| !e.starts_with("--box")));
                }
                if let Some(c) = config {
                    a.extend_from_slice(&["--config", c]);
                }
                let d = dir.to_str().unwrap().to_string();
                a.extend_from_slice(&["-o", &d]);
                common::ok(&common::wsmap(&a, tmp.path()));
                dir
            };
            for command in [&[][..], sweep] {
                let (built_in, written) = (run(command, None), run(command, Some(seed)));
                same_files(&built_in, &written, &format!("{b} {command:?} {extra:?}"));
            }
            let eval = |config: &[&str]| {
                let mut a = vec!["eval", "--points", points, "--backend", b];
                a.extend(extra.iter().filter(|e| !e.starts_with("--box")));
                a.extend_from_slice(config);
                let o = common::wsmap(&a, tmp.path());
                common::ok(&o);
                o.stdout
            };
            assert_eq!(eval(&[]), eval(&["--config", seed]), "{b} {extra:?} eval");
        }
    }
}

/// Every file of two output folders equal byte for byte, but summary.json, where only the
/// recorded input (`inputs`, the sweep's `fingerprint` of it) and the timings may differ.
fn same_files(a: &std::path::Path, b: &std::path::Path, what: &str) {
    let names = |d: &std::path::Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names(a), names(b), "{what}: the same files");
    for f in names(a) {
        let (x, y) = (
            std::fs::read(a.join(&f)).unwrap(),
            std::fs::read(b.join(&f)).unwrap(),
        );
        if f != "summary.json" {
            assert!(x == y, "{what}: {f} differs");
            continue;
        }
        let json = |v: &[u8]| {
            let mut j: serde_json::Value = serde_json::from_slice(v).unwrap();
            let o = j.as_object_mut().unwrap();
            for k in ["inputs", "fingerprint", "timings_s"] {
                o.remove(k);
            }
            j
        };
        assert_eq!(json(&x), json(&y), "{what}: summary.json");
    }
}

/// A square robot given by a file (examples/tripod.toml: three anchors off centre and the
/// leg) sweeps as the built-in robot does — its tension columns, sampled `--dirs` and
/// `--refine` (refused for robots with more cables) — and its shards merge into the unsharded
/// files byte for byte (the shard files carry the anchors; merge reads them as a square robot).
#[test]
fn a_square_file_robot_sweeps_and_merges_like_the_built_in_robot() {
    let tripod = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/tripod.toml");
    let tmp = tempfile::tempdir().unwrap();
    let base = [
        "sweep",
        "--config",
        tripod,
        "--k",
        "500..=3000",
        "--k-num",
        "6",
        "--ls",
        "0.4..=1.2",
        "--ls-num",
        "7",
        "--grid",
        "10",
        "--dirs",
        "32",
        "--backend",
        "cpu",
        "--quiet",
    ];
    let run = |extra: &[&str]| {
        let mut a = base.to_vec();
        a.extend_from_slice(extra);
        common::ok(&common::wsmap(&a, tmp.path()));
    };
    run(&["-o", "whole"]);
    let header = std::fs::read_to_string(tmp.path().join("whole/sweep.csv")).unwrap();
    assert_eq!(
        header.lines().next(),
        Some(wsmap::sweep::rows::SWEEP_HEADER)
    );
    for i in ["0", "1"] {
        run(&["-o", "shards", "--shard-index", i, "--shard-count", "2"]);
    }
    common::ok(&common::wsmap(
        &["merge", "shards", "-o", "merged", "--quiet"],
        tmp.path(),
    ));
    for f in ["sweep.csv", "design_curve.csv", "t_max.png"] {
        let a = std::fs::read(tmp.path().join("whole").join(f));
        let b = std::fs::read(tmp.path().join("merged").join(f));
        assert!(
            a.is_ok() && a.ok() == b.ok(),
            "{f}: merged differs from whole"
        );
    }
    run(&["-o", "refined", "--refine"]);
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(tmp.path().join("refined/summary.json")).unwrap())
            .unwrap();
    assert!(s["refined"].is_object(), "{}", s["refined"]);
}

/// Every key path of a JSON value (`a.b`, arrays as `a[]` through their first element).
fn key_paths(v: &serde_json::Value, at: &str, out: &mut std::collections::BTreeSet<String>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                let p = if at.is_empty() {
                    k.clone()
                } else {
                    format!("{at}.{k}")
                };
                out.insert(p.clone());
                key_paths(x, &p, out);
            }
        }
        serde_json::Value::Array(a) => {
            if let Some(x) = a.first() {
                key_paths(x, &format!("{at}[]"), out);
            }
        }
        _ => {}
    }
}

/// One `summary.json` shape per command for every robot (schemas `wsmap.map/2`,
/// `wsmap.sweep/2` and `wsmap.traj/2`): the built-in robot's summary and a cable robot's
/// (translational, and a rigid platform's; for the sweep three anchors off centre — the square
/// case — and four cables with the leg — the redundant one) carry the same schema and the same
/// keys, but for each robot's own parts (the three-group model's task cylinder and statically
/// feasible volume, the square case's tensions and Pareto front; a cable robot's notes,
/// orientations, acceleration margins, distribution counts and the config's cable list, a
/// redundant robot's peak spring force and best capability).
#[test]
fn one_summary_shape_per_command_for_every_robot() {
    let d = tempfile::tempdir().unwrap();
    let ex = |f: &str| format!("{}/examples/{f}", env!("CARGO_MANIFEST_DIR"));
    let run = |args: &[&str]| {
        let o = common::wsmap(args, d.path());
        common::ok(&o);
    };
    let keys = |dir: &str| {
        let text = std::fs::read_to_string(d.path().join(dir).join("summary.json")).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let mut k = std::collections::BTreeSet::new();
        key_paths(&v, "", &mut k);
        (v["schema"].as_str().unwrap().to_string(), k)
    };
    let cpu = [
        "--backend",
        "cpu",
        "--quiet",
        "--grid",
        "8",
        "--slice-res",
        "16",
        "--mesh",
        "none",
        "--views",
        "0",
    ];
    run(&[&["--k", "1300", "--ls", "0.6", "-o", "m0"], &cpu[..]].concat());
    run(&[&["--config", &ex("box8.toml"), "-o", "m1"], &cpu[..]].concat());
    run(&[
        &[
            "--config",
            &ex("hexa6.toml"),
            "--tilt",
            "4",
            "--box=-0.4,0.4,-0.4,0.4,0.5,1.4",
            "-o",
            "m2",
        ],
        &cpu[..],
    ]
    .concat());
    let sweep = [
        "sweep",
        "--backend",
        "cpu",
        "--quiet",
        "--grid",
        "8",
        "--k-num",
        "8",
        "--ls-num",
        "6",
        "--task",
        "inscribed:h=0.08",
        "--ls",
        "0.4..=1.2",
        "--min-height",
        "0",
    ];
    run(&[&sweep[..], &["-o", "s0"]].concat());
    run(&[&sweep[..], &["--config", &ex("tripod.toml"), "-o", "s1"]].concat());
    let leg4 = [
        "--config",
        &ex("leg4.toml"),
        "--fmax",
        "200",
        "--accel",
        "9.81",
    ];
    run(&[&sweep[..], &leg4[..], &["-o", "s2"]].concat());
    let traj = ["traj", "--backend", "cpu", "--quiet", "--dt", "0.01"];
    run(&[&traj[..], &["--path", "door", "-o", "t0"]].concat());
    run(&[
        &traj[..],
        &[
            "--config",
            &ex("cable_camera.toml"),
            "--path",
            &format!("waypoints:{}", ex("cable_camera_path.csv")),
            "--duration",
            "12",
            "-o",
            "t1",
        ],
    ]
    .concat());
    run(&[
        &traj[..],
        &["--config", &ex("hexa6.toml"), "--path", "door", "-o", "t2"],
    ]
    .concat());
    let own = |k: &str| {
        // A margin is null where the robot has no such limit: its value's keys are content.
        let margin_value = k.starts_with("limits.worst_margin_") && k.matches('.').count() > 1;
        margin_value
            || k.starts_with("inputs.config.")
            || [
                "results.task_cylinder",
                "results.why[]",
                "results.meshes.reachable.note",
                "results.meshes.feasible.note",
                "slices[].t_min_range",
                "slices[].t_max_range",
                "results.volumes_m3.static_feasible",
                "results.notes",
                "results.orientations",
                "limits.worst_accel_margin",
                "limits.samples_outside_bounds",
                "tensions_found",
                "jumps[].group_impulses",
                "jumps[].velocity_jump",
                "jumps[].velocity_jump_norm",
                "jumps[].impulse",
                "forward_dynamics.tolerance_deg",
                "forward_dynamics.stretches[].max_angle_error_deg",
                "waypoint_lengths[]",
                "inputs.cables",
                "optimum.candidate.t_m",
                "optimum.candidate.spring_force_max",
                "optimum.margins.",
                "optimum_exact.t_m",
                "optimum_exact.spring_force_max",
                "optimum_exact.best_capability",
                "optimum_exact.k_attained",
                "optimum_exact.binding",
                "pareto_front",
            ]
            .iter()
            .any(|o| k.starts_with(o))
    };
    for (group, schema) in [
        (["m0", "m1", "m2"], "wsmap.map/2"),
        (["s0", "s1", "s2"], "wsmap.sweep/2"),
        (["t0", "t1", "t2"], "wsmap.traj/2"),
    ] {
        let (s0, k0) = keys(group[0]);
        assert_eq!(s0, schema);
        for other in &group[1..] {
            let (s, k) = keys(other);
            assert_eq!(s, schema, "{other}");
            let only: Vec<&String> = k.symmetric_difference(&k0).filter(|p| !own(p)).collect();
            assert!(
                only.is_empty(),
                "{} vs {other}: keys in one only: {only:?}",
                group[0]
            );
        }
    }
}
