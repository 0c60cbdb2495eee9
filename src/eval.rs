//! `wsmap eval`: tensions, acceleration capability and flags at positions from a CSV file;
//! for a general cable robot (`[[mechanism.cable]]`), the exact capability by hyperplane
//! shifting and the limiting facet (docs/MODEL.md §10).

use crate::backend;
use crate::error::{Error, Result};
use crate::io::{num, points::read_poses, points::Poses, AtomicFile};
use crate::model::Config;
use crate::physics::spatial::Orientation;
use crate::physics::{Directions, PoseEval, Vec3};
use crate::ui::RunOptions;
use serde::Serialize;
use serde_json::json;
use std::io::Write;
use std::path::PathBuf;

/// The exact header of `eval`'s output (users' scripts depend on it).
pub const EVAL_HEADER: &str = "x,y,z,leg_length,spring_force,rho1,rho2,rho3,t1_min,t2_min,t3_min,t1_max,t2_max,t3_max,t_min,t_max,accel_max,reachable,feasible";

/// One output row (no newline), numbers in shortest round-trip form.
pub fn format_row(p: &Vec3, e: &PoseEval) -> String {
    let mut f: Vec<String> = vec![
        num(p.x),
        num(p.y),
        num(p.z),
        num(e.leg),
        num(e.spring_force),
    ];
    f.extend(e.len.iter().map(|&v| num(v)));
    f.extend(e.t_lo.iter().map(|&v| num(v)));
    f.extend(e.t_hi.iter().map(|&v| num(v)));
    f.extend([num(e.t_min), num(e.t_max), num(e.accel_max)]);
    f.push(u8::from(e.reachable).to_string());
    f.push(u8::from(e.feasible).to_string());
    f.join(",")
}

/// Writes the header and one row per position.
pub fn write_csv(
    w: &mut (impl Write + ?Sized),
    points: &[Vec3],
    evals: &[PoseEval],
) -> std::io::Result<()> {
    writeln!(w, "{EVAL_HEADER}")?;
    for (p, e) in points.iter().zip(evals) {
        writeln!(w, "{}", format_row(p, e))?;
    }
    Ok(())
}

/// What `wsmap eval` is asked to do, checked.
#[derive(Clone, Debug)]
pub struct EvalPlan {
    pub config: Config,
    pub dirs: Directions,
    /// The positions' CSV file; `-` is standard input.
    pub points: PathBuf,
    /// The output CSV; `None` is standard output.
    pub output: Option<PathBuf>,
    /// `--orientation R,P,Y` (a rigid platform's orientation at every position that the file
    /// does not give one).
    pub orientation: Option<Orientation>,
    pub run: RunOptions,
}

impl EvalPlan {
    /// `output` `-` is standard output, as `points` `-` is standard input.
    pub fn new(
        config: Config,
        dirs: Directions,
        points: PathBuf,
        output: Option<PathBuf>,
        orientation: Option<Orientation>,
        run: RunOptions,
    ) -> Result<EvalPlan> {
        if orientation.is_some() {
            config.cables.require_spatial("--orientation")?;
        }
        let output = output.filter(|p| p.as_os_str() != "-");
        if run.json && output.is_none() {
            return Err(Error::input(
                "--json prints a summary on stdout, so it needs -o FILE for the CSV",
            ));
        }
        Ok(EvalPlan {
            config,
            dirs,
            points,
            output,
            orientation,
            run,
        })
    }
}

/// The exact header of `eval`'s output for a rigid platform (docs/MODEL.md §11): the pose,
/// the exact capability, the flags, the five 1-based cables of the limiting facet and the
/// least distance between two cable segments; a six-cable robot (unique tensions) adds its
/// tensions at rest, [`SQUARE_TENSIONS`].
pub const SPATIAL_EVAL_HEADER: &str = "x,y,z,roll,pitch,yaw,accel_max,reachable,feasible,facet_1,facet_2,facet_3,facet_4,facet_5,clearance";

/// The columns a six-cable rigid platform adds: its unique tensions at rest, N.
pub const SQUARE_TENSIONS: &str = "t1,t2,t3,t4,t5,t6";

/// One row of a rigid platform's output (no newline).
pub fn format_spatial_row(
    p: &Vec3,
    o: &Orientation,
    e: &crate::physics::cables::GeneralEval,
    tensions: Option<&Option<[f64; 6]>>,
) -> String {
    let mut f: Vec<String> = [p.x, p.y, p.z]
        .into_iter()
        .chain(o.rpy_deg)
        .map(num)
        .collect();
    f.push(num(e.accel_max));
    f.push(u8::from(e.reachable).to_string());
    f.push(u8::from(e.feasible).to_string());
    let mut facet = e.facet.iter().flat_map(|f| f.cables());
    f.extend((0..5).map(|_| facet.next().map_or(String::new(), |i| (i + 1).to_string())));
    f.push(
        e.clearance
            .filter(|c| c.is_finite())
            .map_or(String::new(), num),
    );
    if let Some(t) = tensions {
        f.extend((0..6).map(|i| t.map_or(String::new(), |t| num(t[i]))));
    }
    f.join(",")
}

/// The exact header of `eval`'s output for a general cable robot (`[[mechanism.cable]]`):
/// no per-group tension columns (for more than three cables the tensions are not unique),
/// the exact capability and the 1-based cable pair of the facet that limits it.
pub const GENERAL_EVAL_HEADER: &str = "x,y,z,accel_max,reachable,feasible,facet_i,facet_j";

/// The evaluation of every position, in input order.
pub struct EvalResult {
    pub points: Vec<Vec3>,
    pub evals: Vec<PoseEval>,
    /// For a general cable robot, the exact test at every position (`evals` is then empty).
    pub general: Option<Vec<crate::physics::cables::GeneralEval>>,
    /// A rigid platform's orientation at every position (empty for other robots).
    pub orientations: Vec<Orientation>,
    /// A six-cable rigid platform's unique tensions at rest at every position (empty for
    /// other robots; `None` where the cables do not span the wrench space).
    pub tensions: Vec<Option<[f64; 6]>>,
    pub backend: crate::backend::BackendInfo,
}

/// One row of the general robot's output (no newline).
pub fn format_general_row(p: &Vec3, e: &crate::physics::cables::GeneralEval) -> String {
    let mut c = e
        .facet
        .iter()
        .flat_map(|f| f.cables())
        .map(|i| (i + 1).to_string());
    let (i, j) = (c.next().unwrap_or_default(), c.next().unwrap_or_default());
    format!(
        "{},{},{},{},{},{},{i},{j}",
        num(p.x),
        num(p.y),
        num(p.z),
        num(e.accel_max),
        u8::from(e.reachable),
        u8::from(e.feasible)
    )
}

/// `summary` of `wsmap eval --json` (printed on stdout).
#[derive(Serialize)]
pub struct EvalSummary<'a> {
    pub command: &'static str,
    /// [`crate::schema::EVAL`].
    pub schema: &'static str,
    pub version: &'static str,
    pub config: &'a Config,
    pub directions: serde_json::Value,
    pub backend: &'a crate::backend::BackendInfo,
    pub output: &'a Option<PathBuf>,
    pub rows: usize,
    pub singular: usize,
    pub reachable: usize,
    pub feasible: usize,
}

/// Refuses what the plan's robot does not do: sampled directions for a general robot.
fn check(plan: &EvalPlan) -> Result<()> {
    match plan.config.cables.is_square() {
        true => Ok(()),
        false => plan.dirs.exact_for_general_robot("--dirs", "evaluated"),
    }
}

/// Evaluates `points` (read from the plan's file) on `be` (a general cable robot: the
/// hyperplane-shifting test, `Backend::evaluate_cables`).
/// The positions with their orientations: a rigid platform's from the file's roll,pitch,yaw
/// columns or `--orientation` (not both), the identity where neither is given; none for a
/// platform that only translates (whose file must not orient it).
pub fn resolve_poses(
    plan: &EvalPlan,
    (points, rpy): Poses,
) -> Result<(Vec<Vec3>, Vec<Orientation>)> {
    if !plan.config.cables.is_spatial() {
        if rpy.is_some() {
            let what = format!("the roll,pitch,yaw columns of {}", plan.points.display());
            plan.config.cables.require_spatial(&what)?;
        }
        return Ok((points, Vec::new()));
    }
    let orientations = match (rpy, plan.orientation) {
        (Some(_), Some(_)) => {
            return Err(Error::input(format!(
                "--orientation and the roll,pitch,yaw columns of {}: give one (the \
                    columns \
                    orient each position, the flag every one)",
                plan.points.display()
            )))
        }
        (Some(r), None) => r
            .into_iter()
            .map(|rpy_deg| Orientation { rpy_deg })
            .collect(),
        (None, o) => vec![o.unwrap_or(Orientation::IDENTITY); points.len()],
    };
    Ok((points, orientations))
}

/// Evaluates the positions (and a rigid platform's orientations, [`resolve_poses`]) on `be`.
pub fn compute(
    plan: &EvalPlan,
    (points, orientations): (Vec<Vec3>, Vec<Orientation>),
    be: &mut dyn backend::Backend,
) -> Result<EvalResult> {
    let cfg = &plan.config;
    check(plan)?;
    if let Some(rigid) = cfg.cables.rigid() {
        if orientations.len() != points.len() {
            return Err(Error::input(
                "internal: one orientation per position expected",
            ));
        }
        let anchors = cfg.anchors();
        let job = backend::CableJob::of(cfg, &anchors, &points)
            .rigid(&rigid, backend::Orientations::Each(&orientations));
        let general = be.evaluate_cables(&job)?;
        let tensions = if anchors.len() == 6 {
            points
                .iter()
                .zip(&orientations)
                .map(|(p, o)| {
                    crate::physics::spatial::rest_tensions(&cfg.mechanism, &anchors, &rigid, p, o)
                })
                .collect()
        } else {
            Vec::new()
        };
        return Ok(EvalResult {
            points,
            evals: Vec::new(),
            general: Some(general),
            orientations,
            tensions,
            backend: be.info(),
        });
    }
    if !cfg.cables.is_square() {
        let anchors = cfg.anchors();
        let general = be.evaluate_cables(&backend::CableJob::of(cfg, &anchors, &points))?;
        return Ok(EvalResult {
            points,
            evals: Vec::new(),
            general: Some(general),
            orientations: Vec::new(),
            tensions: Vec::new(),
            backend: be.info(),
        });
    }
    let evals = be.evaluate_points(
        &cfg.mechanism,
        &cfg.requirements,
        &plan.dirs,
        cfg.design,
        &points,
    )?;
    Ok(EvalResult {
        points,
        evals,
        general: None,
        orientations: Vec::new(),
        tensions: Vec::new(),
        backend: be.info(),
    })
}

/// Runs `wsmap eval`: the output file is opened first (an unwritable one is refused before
/// any work), then the rows are computed and written, then the summary.
pub fn run(plan: &EvalPlan) -> Result<()> {
    let mut out = match &plan.output {
        Some(p) => Some(AtomicFile::create(p, plan.run.force)?),
        None => None,
    };
    // The plan and the positions first: a refusal comes before the backend is chosen (and
    // before its one-line choice is printed).
    check(plan)?;
    let poses = resolve_poses(plan, read_poses(&plan.points)?)?;
    let mut be = backend::select_for(plan.run.backend, plan.run.quiet, &plan.config)?;
    let r = compute(plan, poses, be.as_mut())?;
    let write = |w: &mut dyn Write| match &r.general {
        Some(g) if !r.orientations.is_empty() => {
            let square = !r.tensions.is_empty();
            match square {
                true => writeln!(w, "{SPATIAL_EVAL_HEADER},{SQUARE_TENSIONS}")?,
                false => writeln!(w, "{SPATIAL_EVAL_HEADER}")?,
            }
            for (j, (p, e)) in r.points.iter().zip(g).enumerate() {
                let row = format_spatial_row(p, &r.orientations[j], e, r.tensions.get(j));
                writeln!(w, "{row}")?;
            }
            Ok(())
        }
        Some(g) => {
            writeln!(w, "{GENERAL_EVAL_HEADER}")?;
            for (p, e) in r.points.iter().zip(g) {
                writeln!(w, "{}", format_general_row(p, e))?;
            }
            Ok(())
        }
        None => write_csv(w, &r.points, &r.evals),
    };
    match out.as_mut() {
        Some(f) => write(f.writer()).map_err(|e| Error::io(f.target(), e))?,
        None => {
            crate::io::staging::streaming();
            let mut w = std::io::BufWriter::new(std::io::stdout().lock());
            write(&mut w)
                .and_then(|_| w.flush())
                .map_err(crate::ui::stdout_error)?
        }
    }
    if let Some(f) = out {
        f.commit()?;
    }
    let singular = match &r.general {
        Some(g) => g.iter().filter(|e| e.singular).count(),
        None => r.evals.iter().filter(|e| e.singular.is_some()).count(),
    };
    if singular > 0 {
        let why = match r.general {
            Some(_) if !r.orientations.is_empty() => "an attach point on its anchor, or \
                cable wrenches that do not span the six-dimensional wrench space; \
                their \
                accel_max is NaN"
                .to_string(),
            Some(_) => "on an anchor, or every cable in one plane; their accel_max is \
                NaN"
            .to_string(),
            None => format!(
                "|p| = 0, on a winch point, or |det U| < {:e}: cables coplanar, \
                    e.g. on the \
                    base plane z = 0; their tension fields are NaN",
                crate::physics::DET_EPS
            ),
        };
        crate::ui::Log::new(plan.run.quiet).warn(format!(
            "{singular} of {} positions are singular ({why})",
            r.points.len()
        ));
    }
    let unbounded = r
        .general
        .iter()
        .flatten()
        .filter(|e| e.accel_max == f64::INFINITY);
    if let Some(note) = crate::physics::cables::unbounded_note(unbounded.count(), r.points.len()) {
        crate::ui::Log::new(plan.run.quiet).warn(note);
    }
    if plan.run.json {
        let count = |f: fn(&PoseEval) -> bool| r.evals.iter().filter(|e| f(e)).count();
        let general = |f: fn(&crate::physics::cables::GeneralEval) -> bool| {
            r.general.iter().flatten().filter(|e| f(e)).count()
        };
        let summary = EvalSummary {
            command: "eval",
            schema: crate::schema::EVAL,
            version: env!("CARGO_PKG_VERSION"),
            config: &plan.config,
            directions: match &plan.dirs {
                Directions::Exact => json!("exact"),
                Directions::Sampled(d) => json!(d.len()),
            },
            backend: &r.backend,
            output: &plan.output,
            rows: r.points.len(),
            singular,
            reachable: count(|e| e.reachable) + general(|e| e.reachable),
            feasible: count(|e| e.feasible) + general(|e| e.feasible),
        };
        let value = serde_json::to_value(&summary).map_err(|e| Error::json("summary", e))?;
        crate::ui::stdout(
            serde_json::to_string_pretty(&value).map_err(|e| Error::json("summary", e))?,
        )?;
    }
    Ok(())
}
