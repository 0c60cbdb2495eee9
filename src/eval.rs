//! `wsmap eval`: tensions, acceleration capability and flags at positions from a CSV file.

use crate::backend;
use crate::cli::EvalArgs;
use crate::error::{Error, Result};
use crate::io::{num, points::read_points, AtomicFile};
use crate::physics::{PoseEval, Vec3};
use serde_json::json;
use std::io::Write;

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
pub fn write_csv(w: &mut impl Write, points: &[Vec3], evals: &[PoseEval]) -> std::io::Result<()> {
    writeln!(w, "{EVAL_HEADER}")?;
    for (p, e) in points.iter().zip(evals) {
        writeln!(w, "{}", format_row(p, e))?;
    }
    Ok(())
}

/// Runs `wsmap eval`.
pub fn run(args: &EvalArgs) -> Result<()> {
    let cfg = args.model.to_config()?;
    let dirs = args.dirs.to_directions()?;
    // `-o -` is standard output, as `--points -` is standard input.
    let output = args.output.as_ref().filter(|p| p.as_os_str() != "-");
    if args.run.json && output.is_none() {
        return Err(Error::input(
            "--json prints a summary on stdout, so it needs -o FILE for the CSV",
        ));
    }
    let mut out = match output {
        Some(p) => Some(AtomicFile::create(p, args.run.force)?),
        None => None,
    };
    let points = read_points(&args.points)?;
    let mut be = backend::select(args.run.backend, args.run.quiet)?;
    let evals = be.evaluate_points(
        &cfg.mechanism,
        &cfg.requirements,
        &dirs,
        cfg.design,
        &points,
    )?;
    let write_err = |e: std::io::Error| match output {
        Some(p) => Error::io(p, e),
        None => crate::log::stdout_error(e),
    };
    match out.as_mut() {
        Some(f) => write_csv(f, &points, &evals).map_err(write_err)?,
        None => {
            let mut w = std::io::BufWriter::new(std::io::stdout().lock());
            write_csv(&mut w, &points, &evals)
                .and_then(|_| w.flush())
                .map_err(write_err)?
        }
    }
    if let Some(f) = out {
        f.commit()?;
    }
    let singular = evals.iter().filter(|e| e.singular.is_some()).count();
    if singular > 0 {
        crate::log::Log::new(args.run.quiet).warn(format!(
            "{singular} of {} positions are singular (|p| = 0, on a winch point, or |det U| < {:e}: cables coplanar, e.g. on the base plane z = 0); their tension fields are NaN",
            points.len(),
            crate::physics::DET_EPS
        ));
    }
    if args.run.json {
        let count = |f: fn(&PoseEval) -> bool| evals.iter().filter(|e| f(e)).count();
        let summary = json!({
            "command": "eval",
            "version": env!("CARGO_PKG_VERSION"),
            "config": cfg,
            "directions": match &dirs { crate::physics::Directions::Exact => json!("exact"), crate::physics::Directions::Sampled(d) => json!(d.len()) },
            "backend": be.info(),
            "output": args.output,
            "rows": points.len(),
            "singular": singular,
            "reachable": count(|e| e.reachable),
            "feasible": count(|e| e.feasible),
        });
        crate::log::stdout(
            serde_json::to_string_pretty(&summary).map_err(|e| Error::json("summary", e))?,
        )?;
    }
    Ok(())
}
