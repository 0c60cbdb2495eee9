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
