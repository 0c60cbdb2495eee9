//! `wsmap paper` at a small grid: the report exists, has a row for every printed number, and
//! its computed values agree with the library (so the report cannot go stale).

mod common;

#[test]
fn paper_report_is_complete_and_computed() {
    let dir = tempfile::tempdir().unwrap();
    let o = common::wsmap(
        &[
            "paper",
            "--grid",
            "8",
            "--sweep-k-num",
            "6",
            "--sweep-ls-num",
            "5",
            "--backend",
            "cpu",
            "--quiet",
            "-o",
            "p",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = std::fs::read_to_string(dir.path().join("p/report.md")).unwrap();
    let rows: Vec<&str> = report
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| #"))
        .collect();
    assert!(rows.len() >= 24, "{} rows", rows.len());
    for r in &rows {
        let cells: Vec<&str> = r.split(" | ").collect();
        assert!(
            cells.len() >= 6 && !cells[3].trim().is_empty() && !cells[5].trim().is_empty(),
            "{r}"
        );
    }
    for printed in [
        "0.95 m",
        "10 N (Fig. 7)",
        "280 N (Fig. 7)",
        "288.6",
        "217.4",
        "50.4",
        "49.7",
        "k = 1300 N/m, L_s = 0.6 m",
        "0.56 m",
    ] {
        assert!(report.contains(printed), "paper value {printed} missing");
    }
    let mech = wsmap::model::Mechanism::default();
    let h11 = wsmap::workspace::task::task_height(&mech, &wsmap::model::Design::default());
    assert!(
        report.contains(&format!("{h11:.4} m")),
        "eq. (11) height {h11:.4} not in the report"
    );
    assert!(report.contains("velocity jump of 1.5708 m/s at t = 0.6 s"));
    // Computed values, recomputed here from the library and the runs' own files: T_min and
    // T_max over the eq. (11) cylinder's task points (grid 8, the paper's design at 5 g) by
    // the f64 evaluation of each point; the map's volumes; the H = 0.25 m sweep's optima; the
    // eq. (44) path's peak acceleration 0.1 (10π)².
    use wsmap::model::{Design, Requirements};
    use wsmap::physics::{evaluate, Directions};
    let (design, req) = (Design::default(), Requirements::default());
    let cyl = wsmap::workspace::task::task_cylinder(&mech, &design);
    let evals: Vec<_> = wsmap::workspace::task::task_points(&cyl, 8)
        .iter()
        .map(|p| evaluate(&mech, &design, &req, &Directions::Exact, p))
        .collect();
    let t_min = evals.iter().map(|e| e.t_min).fold(f64::INFINITY, f64::min);
    let t_max = evals
        .iter()
        .map(|e| e.t_max)
        .fold(f64::NEG_INFINITY, f64::max);
    for (what, v) in [("T_min", t_min), ("T_max", t_max)] {
        let cell = format!("{v:.3} N at");
        assert!(
            report.contains(&cell),
            "{what} over the eq. (11) task: {cell} not in the report"
        );
    }
    let json = |f: &str| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(dir.path().join("p").join(f)).unwrap()).unwrap()
    };
    let map = json("map/summary.json");
    let v = &map["results"]["volumes_m3"];
    let volumes = format!(
        "{:.4} m³ reachable, {:.4} m³ statically feasible, {:.4} m³ feasible",
        v["reachable"].as_f64().unwrap(),
        v["static_feasible"].as_f64().unwrap(),
        v["feasible"].as_f64().unwrap()
    );
    assert!(report.contains(&volumes), "{volumes} not in the report");
    let sweep = json("sweep_h025/summary.json");
    if let Some(o) = sweep["optimum"]["candidate"].as_object() {
        let cell = format!("k = {:.1} N/m", o["k"].as_f64().unwrap());
        assert!(
            report.contains(&cell),
            "the H = 0.25 m optimum {cell} not in the report"
        );
    }
    if let Some(e) = sweep["optimum_exact"].as_object() {
        let cell = format!("k = {:.1} N/m at L_s", e["k"].as_f64().unwrap());
        assert!(
            report.contains(&cell),
            "the exact optimum {cell} not in the report"
        );
    }
    let peak = 0.1 * (10.0 * std::f64::consts::PI).powi(2);
    assert!(
        report.contains(&format!("up to {peak:.2} m/s²")),
        "eq. (44) peak {peak:.2}"
    );
    for f in [
        "map/summary.json",
        "sweep_inscribed/sweep.csv",
        "sweep_h025/sweep.csv",
        "sweep_path/sweep.csv",
        "traj_paper/traj.csv",
        "traj_door/traj.csv",
        "fig9_fmin10.png",
        "fig9_fmax280.png",
    ] {
        assert!(dir.path().join("p").join(f).exists(), "{f}");
    }
    // Every figure the report links exists.
    for link in report
        .split("](")
        .skip(1)
        .filter_map(|s| s.split(')').next())
    {
        assert!(
            dir.path().join("p").join(link).exists(),
            "broken link {link}"
        );
    }
}
