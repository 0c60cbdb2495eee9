//! A trajectory's inputs checked into a [`TrajPlan`]: the path `--path` names and how it is
//! timed ([`make_path`], [`Timing`]), the sampling steps, the leg's mass, the output folder.

use super::dynamics::Dynamics;
use super::sampled;
use crate::error::{Error, Result};
use crate::model::Config;
use crate::physics::Vec3;
use crate::ui::RunOptions;
use crate::workspace::path::{door_points, PaperPath, Path, Waypoints};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// How a waypoint path is timed: `--duration`, or `--vmax` with `--amax` (none: 2 s).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    pub duration: Option<f64>,
    pub vmax: Option<f64>,
    pub amax: Option<f64>,
}

/// Builds the path named by `--path` (`paper`, `door`, `FILE.csv`, `waypoints:FILE.csv`).
pub fn make_path(p: &str, timing: Timing) -> Result<Box<dyn Path>> {
    let door_timed = |name: &str, pts: Vec<Vec3>| -> Result<Waypoints> {
        match (timing.duration, timing.vmax, timing.amax) {
            (Some(d), None, None) if d > 0.0 && d.is_finite() => {
                Ok(Waypoints::with_duration(name, pts, d))
            }
            (None, Some(v), Some(a)) if v > 0.0 && a > 0.0 && v.is_finite() && a.is_finite() => {
                Ok(Waypoints::with_limits(name, pts, v, a))
            }
            (None, None, None) => Ok(Waypoints::with_duration(name, pts, 2.0)),
            (Some(d), None, None) => Err(Error::input(format!(
                "--duration {d}: must be a finite number of seconds > 0"
            ))),
            (None, Some(_), None) | (None, None, Some(_)) => Err(Error::input(
                "--vmax and --amax time a path together: give both (or --duration S)",
            )),
            (None, Some(v), Some(a)) => Err(Error::input(format!(
                "--vmax {v} --amax {a}: both must be finite and > 0"
            ))),
            _ => Err(Error::input(
                "--duration S, or --vmax V with --amax A: one way of timing a \
                    path, not both",
            )),
        }
    };
    let timed = timing != Timing::default();
    if timed && (p == "paper" || (p.ends_with(".csv") && !p.starts_with("waypoints:"))) {
        return Err(Error::input(format!(
            "--path {p}: carries its own timing; --duration, --vmax and --amax \
                apply to door \
                and waypoints:FILE paths"
        )));
    }
    if p == "waypoints:" {
        return Err(Error::input(
            "--path waypoints:: name the CSV file of x,y,z waypoints \
                (waypoints:FILE.csv)",
        ));
    }
    match p {
        "paper" => Ok(Box::new(PaperPath)),
        "door" => Ok(Box::new(door_timed("door", door_points())?)),
        _ => {
            if let Some(f) = p.strip_prefix("waypoints:") {
                let file = std::path::Path::new(f);
                if sampled::has_column(file, "t")? {
                    // Waypoints with their own arrival times.
                    let (rows, angles) = sampled::read_txyz(file)?;
                    if rows.len() < 2 {
                        return Err(Error::input(format!(
                            "--path {p}: need at least 2 waypoints"
                        )));
                    }
                    let stem = file
                        .file_stem()
                        .map(|s| s.to_string_lossy().into_owned())
                        .unwrap_or_else(|| "waypoints".into());
                    // A rigid platform's orientations turn the short way round.
                    let angles = angles.map(|a| {
                        sampled::unwrap_degrees(&a)
                            .into_iter()
                            .map(Vec3::from)
                            .collect()
                    });
                    return Ok(Box::new(Waypoints {
                        name: stem,
                        points: rows.iter().map(|r| Vec3::new(r[1], r[2], r[3])).collect(),
                        times: rows.iter().map(|r| r[0]).collect(),
                        angles,
                    }));
                }
                if crate::io::points::read_angles(file)?.is_some() {
                    return Err(Error::input(format!(
                        "--path {p}: waypoints with roll,pitch,yaw need a t column (their \
                            arrival times): timing by --duration or --vmax/--amax shares time by \
                            distance, which gives a pure turn no time"
                    )));
                }
                let pts = crate::io::points::read_points(file)?;
                if pts.len() < 2 {
                    return Err(Error::input(format!(
                        "--path {p}: need at least 2 waypoints"
                    )));
                }
                let stem = std::path::Path::new(f)
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "waypoints".into());
                Ok(Box::new(door_timed(&stem, pts)?))
            } else if p.ends_with(".csv") {
                Ok(Box::new(sampled::SampledPath::from_csv(
                    std::path::Path::new(p),
                )?))
            } else {
                Err(Error::input(format!(
                    "--path `{p}`: expected paper, door, FILE.csv (t,x,y,z \
                    samples) or waypoints:FILE.csv"
                )))
            }
        }
    }
}

/// The most RK4 steps the forward-dynamics check takes (about a minute on one core).
pub const FD_MAX_STEPS: f64 = 2e7;

/// The least number of samples in every segment between breakpoints.
pub const SAMPLES_PER_SEGMENT: f64 = 10.0;

/// A trajectory's inputs, checked: the configuration, the path and how to run and write it.
pub struct TrajPlan {
    pub cfg: crate::model::Config,
    /// `--path` as given, and the path it names.
    pub path_text: String,
    pub timing: Timing,
    pub path: Box<dyn Path>,
    pub dt: f64,
    pub fd_dt: f64,
    pub leg_mass: f64,
    pub target: PathBuf,
    pub run: RunOptions,
}

impl TrajPlan {
    /// Checks every input (before any work or output); `output` `None` is
    /// `outputs/traj_<path name>`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        cfg: crate::model::Config,
        path_text: &str,
        timing: Timing,
        dt: f64,
        fd_dt: f64,
        leg_mass: f64,
        output: Option<PathBuf>,
        run: RunOptions,
    ) -> Result<TrajPlan> {
        if !cfg.cables.has_leg() && leg_mass != 0.0 {
            return Err(Error::input(format!(
                "--leg-mass {leg_mass}: this robot has no leg (mechanism.leg = false)"
            )));
        }
        let positive = |v: f64| v > 0.0 && v.is_finite();
        if !positive(dt) || !positive(fd_dt) {
            return Err(Error::input("--dt and --fd-dt must be > 0"));
        }
        if !(leg_mass >= 0.0 && leg_mass.is_finite()) {
            return Err(Error::input(format!(
                "--leg-mass {leg_mass}: must be a finite number ≥ 0 (kg)"
            )));
        }
        if leg_mass > crate::model::config::MAGNITUDE_LIMIT {
            return Err(Error::input(format!(
                "--leg-mass {leg_mass}: beyond 1e9 in SI units; results would overflow"
            )));
        }
        let path = make_path(path_text, timing)?;
        if path.oriented() {
            (cfg.cables)
                .require_spatial(&format!("--path {path_text}: its roll,pitch,yaw columns"))?;
        }
        check_sampling(path.as_ref(), dt, fd_dt)?;
        let target = output.unwrap_or_else(|| default_dir(&cfg, path.as_ref()));
        Ok(TrajPlan {
            cfg,
            path_text: path_text.to_string(),
            timing,
            target,
            path,
            dt,
            fd_dt,
            leg_mass,
            run,
        })
    }
}

/// `outputs/traj_<path name>`, and for a general cable robot `outputs/traj_<path name>_<n>cables`.
pub fn default_dir(cfg: &Config, path: &dyn Path) -> PathBuf {
    if cfg.cables.is_square() {
        format!("outputs/traj_{}", path.name()).into()
    } else {
        format!(
            "outputs/traj_{}_{}cables",
            path.name(),
            cfg.cables.cables.len()
        )
        .into()
    }
}

/// Refuses steps that would sample too much, integrate for minutes, or miss a segment.
fn check_sampling(path: &dyn Path, dt: f64, fd_dt: f64) -> Result<()> {
    let (t0, t1) = path.span();
    if ((t1 - t0) / dt) > 5e6 {
        return Err(Error::input(format!(
            "--dt {}: {:.0} samples is too many",
            crate::io::num(dt),
            (t1 - t0) / dt
        )));
    }
    // RK4 steps of the forward check: refuse what would run for minutes with no word.
    if ((t1 - t0) / fd_dt) > FD_MAX_STEPS {
        return Err(Error::input(format!(
            "--fd-dt {}: {:.0} RK4 steps over {} s is too many (at most \
                {FD_MAX_STEPS:e}; the \
                check needs no step below 1e-6 s)",
            crate::io::num(fd_dt),
            (t1 - t0) / fd_dt,
            crate::io::num(t1 - t0)
        )));
    }
    // Every segment must be sampled inside, or a violation between its ends goes unseen.
    let breaks = path.breakpoints();
    if let Some(shortest) = breaks
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 0.0)
        .min_by(f64::total_cmp)
    {
        if dt > shortest / SAMPLES_PER_SEGMENT {
            return Err(Error::input(format!(
                "--dt {}: the shortest segment of the {} path lasts {} s; use --dt \
                    ≤ {} s \
                    ({SAMPLES_PER_SEGMENT} samples per segment) so the limits are \
                    checked inside every segment",
                crate::io::num(dt),
                path.name(),
                crate::io::num(shortest),
                crate::io::num(shortest / SAMPLES_PER_SEGMENT)
            )));
        }
    }
    Ok(())
}

impl TrajPlan {
    pub fn dynamics(&self) -> Dynamics {
        Dynamics {
            mech: self.cfg.mechanism,
            design: self.cfg.design,
            leg_mass: self.leg_mass,
        }
    }
}
