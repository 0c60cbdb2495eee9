//! `wsmap traj`: trajectories, inverse dynamics along them, a forward-dynamics cross-check,
//! discontinuities, workspace and tension limits, and plots (docs/MODEL.md §8–9, paper eq. 28–44).

pub mod dynamics;
pub mod general;
mod jumps;
mod plan;
pub mod sampled;
mod summary;
mod write;

pub use jumps::*;
pub use plan::*;
pub use summary::*;

use crate::backend::Backend;
use crate::error::Result;
use crate::io::outdir::OutputDir;
use crate::model::Config;
use crate::physics::{cable_rates, in_spring_range, Directions, Vec3};
use crate::render::lines::{render_lines, LinePlot, Series};
use crate::render::save_png;
use crate::workspace::path::{Path, State};
use dynamics::{coords_of, rk4_step, Coords, Dynamics};
use serde::{Deserialize, Serialize};

/// The exact leading columns of `traj.csv`.
pub const TRAJ_HEADER: &str = "t,x,y,z,vx,vy,vz,ax,ay,az,rho1,rho2,rho3,rho1_rate,rho2_rate,rho3_rate,tension1,tension2,tension3,leg_length,spring_force,cable_tension1,cable_tension2,cable_tension3,margin_fmin,margin_fmax,in_workspace,fd_x,fd_y,fd_z,fd_error";

/// Tracking tolerance of the forward-dynamics check on smooth stretches, m.
pub const FD_TOLERANCE: f64 = 1e-6;

/// The same for a rigid platform's orientation, degrees (1.7 µm at 1 m from its centre).
pub const FD_ANGLE_TOLERANCE_DEG: f64 = 1e-4;

/// Sample times: a uniform grid of step `dt` plus every breakpoint (so no integration step
/// straddles a segment boundary).
pub fn sample_times(path: &dyn Path, dt: f64) -> Vec<f64> {
    let (t0, t1) = path.span();
    let n = ((t1 - t0) / dt).round().max(1.0) as usize;
    let mut ts: Vec<f64> = (0..=n)
        .map(|i| t0 + (t1 - t0) * i as f64 / n as f64)
        .collect();
    ts.extend(path.breakpoints());
    ts.sort_by(f64::total_cmp);
    ts.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    ts
}

/// The state on [.., t_end] as the stretch ending at `t_end` sees it.
fn state_in(path: &dyn Path, t: f64, t_end: f64) -> State {
    if t >= t_end {
        path.state_before(t_end)
    } else {
        path.state(t)
    }
}

/// One sample of the inverse dynamics.
#[derive(Clone, Debug)]
pub struct Sample {
    pub s: State,
    pub len: [f64; 3],
    pub rates: [f64; 3],
    pub tension: [f64; 3],
    pub leg: f64,
    pub spring_force: f64,
    pub in_workspace: bool,
    pub fd: Vec3,
}

impl Sample {
    /// The least and the largest of the three group tensions, N.
    pub fn least_tension(&self) -> f64 {
        self.tension.iter().copied().fold(f64::INFINITY, f64::min)
    }
    pub fn largest_tension(&self) -> f64 {
        self.tension
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Inverse dynamics at one state.
pub fn inverse_sample(dy: &Dynamics, s: State) -> Sample {
    let (tension, geom) = dy.inverse(&s.p, &s.a);
    let swing_ok = crate::physics::statics::within_swing(&dy.mech, &s.p, geom.leg);
    Sample {
        s,
        len: geom.len,
        rates: cable_rates(&geom.u, &s.v),
        tension,
        leg: geom.leg,
        spring_force: crate::physics::spring_force(&dy.mech, &dy.design, geom.leg),
        in_workspace: geom.singular.is_none()
            && in_spring_range(&dy.mech, &dy.design, geom.leg)
            && swing_ok
            && tension.iter().all(|&t| t > 0.0),
        fd: Vec3::repeat(f64::NAN),
    }
}

/// What a trajectory needs of a robot's dynamics — the three-group model's [`Dynamics`] and a
/// cable robot's [`general::CableDynamics`] — so that one simulation ([`simulate_model`]) and
/// one forward check serve both.
pub trait TrajModel {
    type Sample;
    type Jump;
    /// Inverse dynamics and kinematics at one state.
    fn inverse_sample(&self, s: State) -> Self::Sample;
    /// The path's discontinuities and what they do to the tensions.
    fn jumps(&self, path: &dyn Path) -> Vec<Self::Jump>;
    /// The time of a jump where the velocity jumps (`None`: only the acceleration does).
    fn velocity_jump_at(j: &Self::Jump) -> Option<f64>;
    /// The platform's acceleration at configuration `q` moving at `v` under the tensions
    /// inverse dynamics gives for the reference state `s`.
    fn acceleration(&self, s: &State, q: &Coords, v: &Coords) -> Coords;
    /// Whether the platform turns (a rigid one), so that the check follows its orientation.
    fn rotates(&self) -> bool {
        false
    }
    fn state(x: &Self::Sample) -> State;
    /// Records the forward-dynamics configuration of a sample.
    fn set_forward(x: &mut Self::Sample, q: Coords);
}

impl TrajModel for Dynamics {
    type Sample = Sample;
    type Jump = Jump;
    fn inverse_sample(&self, s: State) -> Sample {
        inverse_sample(self, s)
    }
    fn jumps(&self, path: &dyn Path) -> Vec<Jump> {
        jumps(self, path)
    }
    fn velocity_jump_at(j: &Jump) -> Option<f64> {
        j.velocity_jump.map(|_| j.t)
    }
    fn acceleration(&self, s: &State, q: &Coords, _: &Coords) -> Coords {
        let a = Dynamics::acceleration(
            self,
            &q.fixed_rows::<3>(0).into(),
            &self.inverse(&s.p, &s.a).0,
        );
        Coords::new(a.x, a.y, a.z, 0.0, 0.0, 0.0)
    }
    fn state(x: &Sample) -> State {
        x.s
    }
    fn set_forward(x: &mut Sample, q: Coords) {
        x.fd = q.fixed_rows::<3>(0).into();
    }
}

/// Forward dynamics driven by the inverse-dynamics tensions, sample to sample with RK4
/// substeps of at most `h`; resynchronised to the trajectory at velocity jumps (finite
/// tensions cannot follow them). Fills the samples' forward positions; returns per-stretch
/// errors.
pub fn forward_check<M: TrajModel>(
    model: &M,
    path: &dyn Path,
    samples: &mut [M::Sample],
    h: f64,
    velocity_jumps: &[f64],
) -> Vec<Stretch> {
    let states: Vec<State> = samples.iter().map(M::state).collect();
    let accel = |s: &State, q: &Coords, v: &Coords| model.acceleration(s, q, v);
    let rotates = model.rotates();
    let (fd, stretches) = forward_track(path, &states, h, velocity_jumps, rotates, &accel);
    for (x, q) in samples.iter_mut().zip(fd) {
        M::set_forward(x, q);
    }
    stretches
}

/// The angle between the rotations of two roll, pitch, yaw triples, degrees: 2 asin(‖R − R'‖_F
/// / 2√2), accurate for small angles (where acos of the trace is not).
pub fn rotation_error_deg(a: &Vec3, b: &Vec3) -> f64 {
    let r = |x: &Vec3| {
        crate::physics::spatial::Orientation {
            rpy_deg: (*x).into(),
        }
        .matrix()
    };
    let d = (r(a) - r(b)).norm() / (2.0 * std::f64::consts::SQRT_2);
    (2.0 * d.min(1.0).asin()).to_degrees()
}

/// The forward-dynamics integration behind [`forward_check`], for any robot: `accel(s, q, v)`
/// is the platform's acceleration ([`Coords`]) at configuration `q` moving at `v` under the
/// tensions that inverse dynamics gives for the reference state `s`. Returns the integrated
/// configuration at every sample state and the per-stretch errors (a stretch where the
/// integration went NaN is not within tolerance); `rotates`: the platform turns, and its
/// orientation error counts too.
pub fn forward_track(
    path: &dyn Path,
    states: &[State],
    h: f64,
    velocity_jumps: &[f64],
    rotates: bool,
    accel: &dyn Fn(&State, &Coords, &Coords) -> Coords,
) -> (Vec<Coords>, Vec<Stretch>) {
    let (mut q, mut v) = coords_of(&states[0]);
    let mut fd = vec![q];
    let mut stretches = Vec::new();
    let mut start = states[0].t;
    let (mut worst, mut worst_angle) = (0.0f64, 0.0f64);
    let mut lost = false;
    for i in 1..states.len() {
        let (ta, tb) = (states[i - 1].t, states[i].t);
        let n = ((tb - ta) / h).ceil().max(1.0) as usize;
        let step = (tb - ta) / n as f64;
        let f = |t: f64, q: &Coords, v: &Coords| accel(&state_in(path, t, tb), q, v);
        for k in 0..n {
            (q, v) = rk4_step(&f, ta + k as f64 * step, q, v, step);
        }
        fd.push(q);
        let e = (q.fixed_rows::<3>(0) - states[i].p).norm();
        lost |= e.is_nan();
        worst = worst.max(e);
        if rotates {
            let angle = rotation_error_deg(&q.fixed_rows::<3>(3).into(), &states[i].o.rpy);
            lost |= angle.is_nan();
            worst_angle = worst_angle.max(angle);
        }
        let at_jump =
            velocity_jumps.iter().any(|&j| (j - tb).abs() < 1e-12) && i + 1 < states.len();
        if at_jump || i + 1 == states.len() {
            stretches.push(Stretch {
                t0: start,
                t1: tb,
                max_error_m: if lost { f64::NAN } else { worst },
                max_angle_error_deg: rotates.then_some(if lost { f64::NAN } else { worst_angle }),
                within_tolerance: !lost
                    && worst <= FD_TOLERANCE
                    && worst_angle <= FD_ANGLE_TOLERANCE_DEG,
            });
            if at_jump {
                // Resynchronise after the velocity jump.
                (q, v) = coords_of(&path.state(tb));
                start = tb;
                (worst, worst_angle) = (0.0, 0.0);
                lost = false;
            }
        }
    }
    (fd, stretches)
}

/// Columns of `traj.csv` (`TRAJ_HEADER`).
pub const TRAJ_COLUMNS: usize = 31;

/// One sample's `traj.csv` values, in `TRAJ_HEADER` order (`in_workspace` as 0 or 1).
pub fn row_values(x: &Sample, fmin: f64, fmax: Option<f64>) -> [f64; TRAJ_COLUMNS] {
    let s = &x.s;
    let tmin = x.tension.iter().copied().fold(f64::INFINITY, f64::min);
    let tmax = x.tension.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut f = Vec::with_capacity(TRAJ_COLUMNS);
    f.push(s.t);
    for v in [s.p, s.v, s.a] {
        f.extend([v.x, v.y, v.z]);
    }
    f.extend(x.len);
    f.extend(x.rates);
    f.extend(x.tension);
    f.extend([x.leg, x.spring_force]);
    f.extend(x.tension.map(|v| v / 2.0));
    f.extend([
        tmin - fmin,
        fmax.map_or(f64::NAN, |m| m - tmax),
        f64::from(u8::from(x.in_workspace)),
    ]);
    f.extend([x.fd.x, x.fd.y, x.fd.z, (x.fd - s.p).norm()]);
    f.try_into().expect("TRAJ_COLUMNS values")
}

/// The path drawn over the feasibility categories of a slice (x–z at y = y0 or x–y at z = z0)
/// across the reachable box (z from at most 0.5 m), the slice evaluated on the chosen backend.
fn path_projection(
    be: &mut dyn crate::backend::Backend,
    cfg: &Config,
    samples: &[Sample],
    xz: bool,
    at: f64,
    out: &std::path::Path,
) -> Result<()> {
    let (mech, design, req) = (&cfg.mechanism, &cfg.design, &cfg.requirements);
    let (mut lo, hi) = crate::workspace::grid::reachable_box(mech, design);
    if xz {
        lo[2] = lo[2].min(0.5);
    }
    let slice = write::PathSlice { lo, hi, xz, at };
    let values: Vec<f64> = be
        .evaluate_points(mech, req, &Directions::Exact, *design, &slice.points())?
        .iter()
        .map(|e| crate::physics::Category::of(e).raster_value())
        .collect();
    let view = write::PathView {
        title: format!(
            "path over the {} (k = {} N/m, L_s = {} m, a = {})",
            if xz {
                format!("x–z slice at y = {at} m")
            } else {
                format!("x–y slice at z = {at} m")
            },
            design.k,
            design.ls,
            req.accel
        ),
        slice,
        values,
        track: samples.iter().map(|s| s.s.p).collect(),
        // Each sample by its own limits (those the summary's first violation is found by).
        ok: samples
            .iter()
            .map(|x| violation(req, x).is_none())
            .collect(),
        markers: Vec::new(),
        markers_label: String::new(),
        background: format!(
            "categories at rest and a = {} in every direction",
            req.accel
        ),
    };
    write::save_path_view(view, out)
}

/// What `traj` computes before it writes anything: the samples (inverse dynamics, limits, the
/// forward-dynamics check filled in), the discontinuities and the forward-check stretches; for
/// a general cable robot `TrajData<general::CableSample>`.
pub struct TrajData<S = Sample, J = Jump> {
    pub samples: Vec<S>,
    pub jumps: Vec<J>,
    pub velocity_jumps: Vec<f64>,
    pub stretches: Vec<Stretch>,
}

/// Samples, inverse dynamics, discontinuities and the forward-dynamics check.
pub fn simulate(plan: &TrajPlan) -> TrajData {
    simulate_model(&plan.dynamics(), plan)
}

/// [`simulate`] for any robot's dynamics `model`: the samples every `plan.dt` (inverse
/// dynamics, the forward check filled in), the jumps and the forward-check stretches.
pub fn simulate_model<M: TrajModel>(model: &M, plan: &TrajPlan) -> TrajData<M::Sample, M::Jump> {
    let path = plan.path.as_ref();
    let mut samples: Vec<M::Sample> = sample_times(path, plan.dt)
        .iter()
        .map(|&t| model.inverse_sample(path.state(t)))
        .collect();
    let jumps = model.jumps(path);
    let velocity_jumps: Vec<f64> = jumps.iter().filter_map(M::velocity_jump_at).collect();
    let stretches = forward_check(model, path, &mut samples, plan.fd_dt, &velocity_jumps);
    TrajData {
        samples,
        jumps,
        velocity_jumps,
        stretches,
    }
}

/// Runs `wsmap traj`.
pub fn run(plan: &TrajPlan) -> Result<()> {
    let out = OutputDir::create(&plan.target, plan.run.force)?;
    let mut be = crate::backend::select_for(plan.run.backend, plan.run.quiet, &plan.cfg)?;
    if !plan.cfg.cables.is_square() {
        return general::run_on(plan, be.as_mut(), out).map(|_| ());
    }
    run_on(plan, be.as_mut(), out).map(|_| ())
}

/// The trajectory computed (on the f64 reference) and written into `out` (staged: all or
/// nothing), its workspace slices drawn on `be`; returns the summary.
pub fn run_on(plan: &TrajPlan, be: &mut dyn Backend, out: OutputDir) -> Result<TrajSummary> {
    plan.cfg.require_square("traj::run_on")?;
    let TrajData {
        samples,
        jumps,
        velocity_jumps: vjumps,
        stretches,
    } = simulate(plan);
    let cfg = &plan.cfg;
    let (tmin, tmax) = (Sample::least_tension, Sample::largest_tension);

    write_series(plan, &samples, &jumps, be, &out)?;
    let waypoint_lengths = waypoint_lengths(plan, &out)?;
    let at_time = |(value, t): (f64, f64)| AtTime { value, t };
    let summary = TrajSummary {
        command: "traj".into(),
        schema: crate::schema::TRAJ.into(),
        wsmap_version: env!("CARGO_PKG_VERSION").into(),
        threads: rayon::current_num_threads(),
        model: "three cable groups (or three anchors) and the spring leg: the \
            square case, \
            eq. (42)'s inverse dynamics (docs/MODEL.md §8)"
            .into(),
        tension_method: "unique: T = U⁻¹ [(m + m_r/l) q̈ + k (1 − l/|q|) q − (m + m_r/2) g \
            e_z] \
            (eq. 42), each group's two parallel cables at T/2"
            .into(),
        tensions_found: None,
        inputs: TrajInputs::of(plan),
        samples: samples.len(),
        backend: TrajBackends {
            dynamics: "f64 CPU reference (per sample)".into(),
            workspace_slices: be.info(),
        },
        limits: limits(cfg, &samples),
        peak_tension: samples
            .iter()
            .map(|x| (tmax(x), x.s.t))
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map(at_time),
        least_tension: samples
            .iter()
            .map(|x| (tmin(x), x.s.t))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(at_time),
        forward_dynamics: ForwardCheck::new(
            "classical RK4, fixed step ≤ fd_dt, steps aligned with samples and \
                breakpoints",
            stretches,
            vjumps,
        ),
        jumps,
        waypoint_lengths,
        files: write::FILES.map(String::from).to_vec(),
    };
    write::finish(plan, out, &summary, "")?;
    Ok(summary)
}

/// The limit sample `x` breaks, in words (None: within every limit): the workspace, f_min,
/// f_max.
fn violation(req: &crate::model::Requirements, x: &Sample) -> Option<String> {
    let (tmin, tmax) = (x.least_tension(), x.largest_tension());
    if !x.in_workspace {
        return Some(format!(
            "outside the workspace (leg {:.4} m, tensions {:.3}, {:.3}, {:.3} N)",
            x.leg, x.tension[0], x.tension[1], x.tension[2]
        ));
    }
    if tmin < req.fmin {
        return Some(format!("T_min = {tmin:.3} N < f_min = {} N", req.fmin));
    }
    req.fmax
        .filter(|&f| tmax > f)
        .map(|f| format!("T_max = {tmax:.3} N > f_max = {f} N"))
}

/// The limits along the path: the first sample that breaks one, the least margin to each.
fn limits(cfg: &Config, samples: &[Sample]) -> Limits {
    let req = cfg.requirements;
    let (tmin, tmax) = (Sample::least_tension, Sample::largest_tension);
    let worst = |f: &dyn Fn(&Sample) -> f64| least_margin(samples.iter().map(|x| (f(x), x.s.t)));
    let first = samples.iter().find_map(|x| {
        violation(&req, x).map(|what| Violation {
            t: x.s.t,
            at: [x.s.p.x, x.s.p.y, x.s.p.z],
            what,
        })
    });
    let (pmin, pmax) = (
        cfg.design.leg_min(&cfg.mechanism),
        cfg.design.leg_max(&cfg.mechanism),
    );

    Limits {
        first_violation: first,
        worst_accel_margin: None,
        worst_margin_fmin: worst(&|x| tmin(x) - req.fmin),
        worst_margin_fmax: req.fmax.and_then(|f| worst(&|x| f - tmax(x))),
        worst_margin_leg_min: worst(&|x| x.leg - pmin),
        worst_margin_leg_max: worst(&|x| pmax - x.leg),
        worst_margin_swing_deg: worst(&|x| swing_margin_deg(&cfg.mechanism, &x.s.p, x.leg)),
        samples_outside_workspace: samples.iter().filter(|x| !x.in_workspace).count(),
        samples_outside_bounds: None,
    }
}

/// `traj.csv` and the plots: tensions, lengths, the path over the workspace slices (on `be`).
fn write_series(
    plan: &TrajPlan,
    samples: &[Sample],
    jumps: &[Jump],
    be: &mut dyn Backend,
    out: &OutputDir,
) -> Result<()> {
    let (cfg, path) = (&plan.cfg, &plan.path);
    let req = cfg.requirements;
    let rows = samples
        .iter()
        .map(|x| row_values(x, req.fmin, req.fmax).to_vec());
    write::write_table(out, TRAJ_HEADER, rows)?;
    let time = |x: &Sample| x.s.t;
    write::write_plots(
        plan,
        out,
        jumps.iter().map(|j| (j.t, j.velocity_jump.is_some())),
        write::Curves {
            title: format!(
                "group tensions along the {} path (inverse dynamics, k = {} N/m, \
                    L_s = {} m)",
                path.name(),
                cfg.design.k,
                cfg.design.ls
            ),
            y_label: "group tension T_i (N)".into(),
            series: write::curves(
                samples,
                time,
                3,
                |i| format!("T{}", i + 1),
                |x, i| x.tension[i],
            ),
            bounds: true,
        },
        write::Curves {
            title: format!("cable group lengths along the {} path", path.name()),
            y_label: "group length ρ_i (m)".into(),
            series: write::curves(samples, time, 3, |i| format!("ρ{}", i + 1), |x, i| x.len[i]),
            bounds: false,
        },
    )?;
    let mid_z = samples[samples.len() / 2].s.p.z;
    path_projection(be, cfg, samples, true, 0.0, &out.file("path_xz.png"))?;
    path_projection(be, cfg, samples, false, mid_z, &out.file("path_xy.png"))
}

/// The group lengths at the waypoints of a waypoint path (Table 2 / Fig. 13 for the door
/// path), and their plot; `None` for other paths.
fn waypoint_lengths(plan: &TrajPlan, out: &OutputDir) -> Result<Option<Vec<WaypointLength>>> {
    let (cfg, path) = (&plan.cfg, &plan.path);
    let size = (1000, 620);
    let winches = crate::physics::winch_points(&cfg.mechanism);
    let mut waypoint_lengths = None;
    if plan.path_text == "door" || plan.path_text.starts_with("waypoints:") {
        let pts: Vec<Vec3> = path
            .breakpoints()
            .iter()
            .map(|&t| path.state(t).p)
            .collect();
        let rows: Vec<WaypointLength> = pts
            .iter()
            .enumerate()
            .map(|(i, p)| WaypointLength {
                point: format!("N{i}"),
                at: [p.x, p.y, p.z],
                rho: crate::physics::group_lengths(&crate::physics::group_vectors(&winches, p)),
            })
            .collect();
        let plot = LinePlot {
            title: format!(
                "group lengths at the waypoints of the {} path (inverse \
                    kinematics, eq. 5)",
                path.name()
            ),
            x_label: "waypoint N_h".into(),
            x_categories: Some((0..pts.len()).map(|i| format!("N{i}")).collect()),
            y_label: "group length ρ_i (m)".into(),
            series: (0..3)
                .map(|g| Series {
                    name: format!("ρ{}", g + 1),
                    data: pts
                        .iter()
                        .enumerate()
                        .map(|(i, p)| {
                            (
                                i as f64,
                                crate::physics::group_lengths(&crate::physics::group_vectors(
                                    &winches, p,
                                ))[g],
                            )
                        })
                        .collect(),
                    points_only: false,
                })
                .collect(),
            ..Default::default()
        };
        save_png(
            &out.file("waypoint_lengths.png"),
            &render_lines(&plot, size)?,
            size,
        )?;
        waypoint_lengths = Some(rows);
    }

    Ok(waypoint_lengths)
}

/// The least of (value, t) pairs, as a [`Margin`].
pub(crate) fn least_margin(values: impl Iterator<Item = (f64, f64)>) -> Option<Margin> {
    values
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(margin, t)| Margin { margin, t })
}

/// Degrees left to the swing limit at `p` with leg length `leg` (negative: beyond it).
pub(crate) fn swing_margin_deg(mech: &crate::model::Mechanism, p: &Vec3, leg: f64) -> f64 {
    mech.swing_limit_deg
        - crate::physics::swing_cos(p, leg)
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees()
}

/// The plots' vertical lines: one per breakpoint jump at `t`, labelled by its kind.
pub(crate) fn jump_lines(jumps: impl Iterator<Item = (f64, bool)>) -> Vec<(f64, String)> {
    jumps
        .map(|(t, velocity)| (t, format!(" {} jump", if velocity { "v" } else { "a" })))
        .collect()
}

/// The tension plots' horizontal lines: f_min, and f_max if set.
pub(crate) fn bound_lines(req: &crate::model::Requirements) -> Vec<(f64, String)> {
    let mut hl = vec![(req.fmin, format!("f_min = {} N", req.fmin))];
    if let Some(f) = req.fmax {
        hl.push((f, format!("f_max = {f} N")));
    }
    hl
}
