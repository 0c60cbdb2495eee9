//! Answers at the edges that must not read as normal ones: a box coarser than the robot,
//! sweeps whose every task point is singular, unbounded capability without f_max.

mod common;
use common::{ok, text, wsmap};
use std::path::Path;

fn examples(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
        .to_str()
        .unwrap()
        .to_string()
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn the_summary_records_the_box_that_was_mapped() {
    let d = tempfile::tempdir().unwrap();
    // Seed robot: the user's box, not the reachable box, and a warning for a coarse grid.
    let o = wsmap(
        &[
            "--k",
            "1300",
            "--ls",
            "0.6",
            "--box=-100,100,-100,100,-10,10",
            "--grid",
            "3",
        ]
        .map(String::from)
        .into_iter()
        .chain(["-o".into(), "a".into()])
        .collect::<Vec<_>>(),
        d.path(),
    );
    ok(&o);
    assert!(
        text(&o.stderr).contains("grid points 100 m apart along x"),
        "{}",
        text(&o.stderr)
    );
    let g = &json(&d.path().join("a/summary.json"))["inputs"]["grid"];
    assert_eq!(g["box"]["lo"], serde_json::json!([-100.0, -100.0, -10.0]));
    assert_eq!(g["box"]["hi"], serde_json::json!([100.0, 100.0, 10.0]));
    assert!(g["note"]
        .as_str()
        .unwrap()
        .starts_with("the box given by --box"));
    // Without --box: the reachable box, named so.
    let o = wsmap(
        &["--k", "1300", "--ls", "0.6", "--grid", "3", "-o", "b"],
        d.path(),
    );
    ok(&o);
    assert!(!text(&o.stderr).contains("apart along"));
    let g = &json(&d.path().join("b/summary.json"))["inputs"]["grid"];
    assert!(g["note"]
        .as_str()
        .unwrap()
        .starts_with("bounding box of the spring range"));
    assert_eq!(g["box"]["lo"], g["origin"]);
    // General robot: the anchors' box by default, the user's under --box.
    let cube = examples("box8.toml");
    let o = wsmap(&["--config", &cube, "--grid", "3", "-o", "c"], d.path());
    ok(&o);
    let g = &json(&d.path().join("c/summary.json"))["inputs"]["grid"];
    assert!(g["note"]
        .as_str()
        .unwrap()
        .starts_with("the anchors' bounding box"));
    let o = wsmap(
        &[
            "--config",
            &cube,
            "--grid",
            "3",
            "--box=-0.5,0.5,-0.5,0.5,0.5,1.5",
            "-o",
            "e",
        ],
        d.path(),
    );
    ok(&o);
    let g = &json(&d.path().join("e/summary.json"))["inputs"]["grid"];
    assert_eq!(g["box"]["hi"], serde_json::json!([0.5, 0.5, 1.5]));
}

#[test]
fn sweep_rows_without_a_usable_task_point_are_empty_with_the_reason() {
    let d = tempfile::tempdir().unwrap();
    // Both points are singular: |p| = 0, and on the base plane z = 0.
    std::fs::write(d.path().join("p.csv"), "x,y,z\n0,0,0\n0.2,0,0\n").unwrap();
    let seed = [
        "sweep",
        "--k",
        "200,1300",
        "--ls",
        "0.3,0.6",
        "--task",
        "points:p.csv",
    ];
    let o = wsmap(&[&seed[..], &["-o", "s"]].concat(), d.path());
    ok(&o);
    assert!(text(&o.stderr).contains("no task point has defined tensions in 4 of 4 rows"));
    let csv = std::fs::read_to_string(d.path().join("s/sweep.csv")).unwrap();
    assert!(!csv.contains("inf") && !csv.contains("NaN"), "{csv}");
    assert!(csv.contains("\n200,0.3,0,,,,0,0,2,0,0,,,,,,,,,\n"), "{csv}");
    let notes = json(&d.path().join("s/summary.json"))["notes"].to_string();
    assert!(notes.contains("every task point is singular"), "{notes}");
    // Such rows survive a shard round trip: two shards merge into the same bytes.
    for i in ["0", "1"] {
        let o = wsmap(
            &[
                &seed[..],
                &["--shard-index", i, "--shard-count", "2", "-o", "sh"],
            ]
            .concat(),
            d.path(),
        );
        ok(&o);
    }
    let o = wsmap(
        &[&seed[..], &["--merge", "m", "-o", "sh"]].concat(),
        d.path(),
    );
    ok(&o);
    let merged = std::fs::read_to_string(d.path().join("m/sweep.csv")).unwrap();
    assert_eq!(merged, csv);
    // The general robot writes its accel_min empty likewise.
    let leg4 = examples("leg4.toml");
    let o = wsmap(
        &[
            "sweep", "--config", &leg4, "--k", "200,1300", "--ls", "0.3,0.6",
        ]
        .into_iter()
        .chain(["--task", "points:p.csv", "-o", "g"])
        .collect::<Vec<_>>(),
        d.path(),
    );
    ok(&o);
    assert!(text(&o.stderr).contains("no task point has defined tensions"));
    let csv = std::fs::read_to_string(d.path().join("g/sweep.csv")).unwrap();
    assert!(csv.contains("\n200,0.3,0,,140,2,0,0,0,,,\n"), "{csv}");
}

#[test]
fn unbounded_capability_is_said_in_eval_and_map() {
    let d = tempfile::tempdir().unwrap();
    let cube = std::fs::read_to_string(examples("box8.toml")).unwrap();
    let no_fmax: String = cube
        .lines()
        .filter(|l| !l.starts_with("fmax"))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(d.path().join("cube.toml"), no_fmax).unwrap();
    std::fs::write(d.path().join("c.csv"), "x,y,z\n0,0,1\n").unwrap();
    let o = wsmap(
        &[
            "eval",
            "--config",
            "cube.toml",
            "--points",
            "c.csv",
            "-o",
            "-",
        ],
        d.path(),
    );
    ok(&o);
    assert!(text(&o.stdout).contains("0,0,1,inf,1,1,,"));
    assert!(
        text(&o.stderr).contains("1 of 1 positions have accel_max = inf: with no f_max"),
        "{}",
        text(&o.stderr)
    );
    let o = wsmap(
        &["--config", "cube.toml", "--grid", "6", "-o", "m"],
        d.path(),
    );
    ok(&o);
    assert!(text(&o.stderr).contains("positions have accel_max = inf"));
    let s = json(&d.path().join("m/summary.json"));
    assert!(s["results"]["notes"][0]
        .as_str()
        .unwrap()
        .contains("accel_max = inf"));
    // With f_max the same cube has a finite capability and no note.
    let o = wsmap(
        &["--config", &examples("box8.toml"), "--grid", "6", "-o", "f"],
        d.path(),
    );
    ok(&o);
    assert!(!text(&o.stderr).contains("accel_max = inf"));
    assert!(json(&d.path().join("f/summary.json"))["results"]
        .get("notes")
        .is_none());
}

#[test]
fn a_general_robot_s_sweep_has_its_own_default_folder() {
    // Beside its map and trajectory (`…_4cables`), never the built-in robot's outputs/sweep.
    let d = tempfile::tempdir().unwrap();
    let leg4 = examples("leg4.toml");
    let args = [
        "sweep", "--config", &leg4, "--k", "200,1300", "--ls", "0.6", "--grid", "4",
    ];
    ok(&wsmap(&args, d.path()));
    assert!(d.path().join("outputs/sweep_4cables/sweep.csv").is_file());
    assert!(!d.path().join("outputs/sweep").exists());
}
