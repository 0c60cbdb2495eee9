//! `wsmap traj`: inverse dynamics against the static formula, forward dynamics reproducing a
//! smooth trajectory, the eq. (44) velocity jump, waypoint lengths, CSV samples, the CLI.

mod common;

use common::{in_range_position, Rng};
use wsmap::model::{Design, Mechanism};
use wsmap::physics::*;
use wsmap::traj::dynamics::Dynamics;
use wsmap::traj::{forward_check, inverse_sample, jumps, sample_times, FD_TOLERANCE};
use wsmap::workspace::path::{door_points, sample, PaperPath, Path, Waypoints};

fn dy() -> Dynamics {
    Dynamics {
        mech: Mechanism::default(),
        design: Design::default(),
        leg_mass: 0.0,
    }
}

#[test]
fn inverse_dynamics_with_no_leg_mass_is_the_static_formula() {
    let d = dy();
    let winches = winch_points(&d.mech);
    let mut rng = Rng::new(31);
    for _ in 0..500 {
        let q = in_range_position(&mut rng, &d.mech, &d.design);
        let a = rng.unit() * rng.uniform(0.0, 60.0);
        let (t, _) = d.inverse(&q, &a);
        let s = tensions(&d.mech, &d.design, &pose_geometry(&winches, &q), &a);
        for i in 0..3 {
            assert!(
                (t[i] - s[i]).abs() < 1e-9 * (1.0 + s[i].abs()),
                "{t:?} vs {s:?}"
            );
        }
        // And the forward model inverts it.
        assert!((d.acceleration(&q, &t) - a).norm() < 1e-9);
    }
}

#[test]
fn forward_dynamics_reproduces_smooth_trajectories() {
    for leg_mass in [0.0, 0.2] {
        let d = Dynamics { leg_mass, ..dy() };
        let path = Waypoints::with_duration("door", door_points(), 2.5);
        let mut samples: Vec<_> = sample_times(&path, 1e-3)
            .iter()
            .map(|&t| inverse_sample(&d, path.state(t)))
            .collect();
        let stretches = forward_check(&d, &path, &mut samples, 1e-4, &[]);
        assert_eq!(stretches.len(), 1);
        let err = stretches[0].max_error_m;
        assert!(
            err < FD_TOLERANCE,
            "m_r = {leg_mass}: tracking error {err} m"
        );
        // The check can fail: a perturbed start drifts away.
        let mut bad = samples.clone();
        bad[0].s.v.x += 1e-3;
        let s = forward_check(&d, &path, &mut bad, 1e-4, &[]);
        assert!(s[0].max_error_m > 10.0 * FD_TOLERANCE);
    }
}

#[test]
fn the_eq44_velocity_jump_is_found_at_0_6_s() {
    let d = dy();
    let j = jumps(&d, &PaperPath);
    let v: Vec<_> = j.iter().filter(|x| x.velocity_jump.is_some()).collect();
    assert_eq!(v.len(), 2, "{j:?}");
    assert!((v[0].t - 0.6).abs() < 1e-12);
    assert!((v[0].velocity_jump_norm.unwrap() - 0.5 * std::f64::consts::PI).abs() < 1e-12);
    assert!((v[1].t - 1.4).abs() < 1e-12, "the circle ends moving");
    let a: Vec<f64> = j
        .iter()
        .filter(|x| x.velocity_jump.is_none())
        .map(|x| x.t)
        .collect();
    assert_eq!(a, vec![0.0, 0.1, 0.3, 0.4]);
    // Forward dynamics follows each smooth stretch, resynchronised at the jump.
    let path = PaperPath;
    let mut samples: Vec<_> = sample_times(&path, 1e-3)
        .iter()
        .map(|&t| inverse_sample(&d, path.state(t)))
        .collect();
    let st = forward_check(&d, &path, &mut samples, 1e-4, &[0.6, 1.4]);
    assert_eq!(st.len(), 2);
    assert!(st.iter().all(|s| s.within_tolerance), "{st:?}");
    // Without the resynchronisation the jump cannot be followed.
    let st = forward_check(&d, &path, &mut samples, 1e-4, &[]);
    assert!(st[0].max_error_m > 0.1);
}

#[test]
fn door_path_waypoints_and_lengths_match_inverse_kinematics() {
    let dir = tempfile::tempdir().unwrap();
    let o = common::wsmap(
        &[
            "traj", "--path", "door", "--vmax", "0.5", "--amax", "5", "-o", "d", "--json",
            "--quiet",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let m = Mechanism::default();
    let w = winch_points(&m);
    let pts = door_points();
    let rows = s["waypoint_lengths"].as_array().unwrap();
    assert_eq!(rows.len(), 7);
    for (r, p) in rows.iter().zip(&pts) {
        let l = group_lengths(&group_vectors(&w, p));
        for i in 0..3 {
            assert!((r["rho"][i].as_f64().unwrap() - l[i]).abs() < 1e-12);
        }
    }
    assert_eq!(
        s["jumps"].as_array().unwrap().len(),
        0,
        "quintic segments are smooth"
    );
    assert_eq!(
        s["forward_dynamics"]["smooth_stretches_within_tolerance"],
        true
    );
    let csv = std::fs::read_to_string(dir.path().join("d/traj.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("t,x,y,z,vx,vy,vz,ax,ay,az,rho1,rho2,rho3,rho1_rate,rho2_rate,rho3_rate,tension1,tension2,tension3,leg_length,spring_force"));
    for f in [
        "tensions.png",
        "lengths.png",
        "path_xz.png",
        "path_xy.png",
        "waypoint_lengths.png",
    ] {
        assert!(dir.path().join("d").join(f).exists(), "{f}");
    }
}

#[test]
fn sampled_csv_paths_give_the_analytic_tensions() {
    let dir = tempfile::tempdir().unwrap();
    let path = Waypoints::with_duration("door", door_points(), 3.0);
    let mut text = String::from("t,x,y,z\n");
    for s in sample(&path, 2e-3) {
        text.push_str(&format!("{},{},{},{}\n", s.t, s.p.x, s.p.y, s.p.z));
    }
    std::fs::write(dir.path().join("door_samples.csv"), text).unwrap();
    let o = common::wsmap(
        &["traj", "--path", "door_samples.csv", "-o", "s", "--quiet"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.path().join("s/traj.csv")).unwrap();
    let d = dy();
    let mut worst = 0.0f64;
    for l in csv.lines().skip(10).take(1400) {
        let f: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        let (t, _) = d.inverse(&path.state(f[0]).p, &path.state(f[0]).a);
        for i in 0..3 {
            worst = worst.max((f[16 + i] - t[i]).abs());
        }
    }
    assert!(worst < 0.5, "Savitzky–Golay tensions off by {worst} N");
}

#[test]
fn waypoints_with_times_keep_their_times() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("wp.csv"),
        "t,x,y,z\n0,0,0,0.9\n0.5,0.1,0,0.85\n1.25,0.1,0.1,0.8\n",
    )
    .unwrap();
    let o = common::wsmap(
        &[
            "traj",
            "--path",
            "waypoints:wp.csv",
            "-o",
            "w",
            "--json",
            "--quiet",
            "--backend",
            "cpu",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(s["inputs"]["span_s"], serde_json::json!([0.0, 1.25]));
    assert_eq!(s["waypoint_lengths"].as_array().unwrap().len(), 3);
    assert_eq!(s["backend"]["workspace_slices"]["kind"], "cpu");
}

#[test]
fn bad_traj_input_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    for args in [
        &["traj", "--path", "zigzag"][..],
        &["traj", "--leg-mass", "-1"],
        &["traj", "--path", "door", "--duration", "0"],
        &["traj", "--dt", "0"],
        &["traj", "--path", "missing.csv"],
    ] {
        let o = common::wsmap(args, dir.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert_eq!(
            String::from_utf8_lossy(&o.stderr).lines().count(),
            1,
            "{args:?}"
        );
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
