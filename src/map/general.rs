//! The map of a general translational cable robot (`[[mechanism.cable]]`, docs/MODEL.md §10):
//! the exact capability, reachable and feasible on a dense grid over the box (`--box`, or the
//! anchors' bounding box, or the leg's range with a leg), three slices through the box
//! centre, `.npy` / `.vti` fields and `summary.json`. The seed robot's task cylinder and tension
//! fields have no counterpart here (for n > 3 the tensions are not unique).

use super::slices::SliceRecord;
use super::{MapInputs, MapPlan, MapResults, MapSummary, MapTimings, Volumes};
use crate::backend::{Backend, CableJob, GeneralEval};
use crate::error::{Error, Result};
use crate::io::outdir::OutputDir;
use crate::physics::Vec3;
use crate::render::colormap::ColorScale;
use crate::render::contour::boundary_segments;
use crate::render::{render_slice, save_png, Legend, Overlays, Raster, SliceView};
use crate::workspace::grid::Grid;
use std::time::Instant;

/// The default box of a general robot: the anchors' bounding box (the leg's reachable box
/// when there is a leg); an axis along which the anchors do not spread is refused, naming
/// `--box` (a cable camera's anchors all lie at z = 0).
pub fn default_box(cfg: &crate::model::Config) -> Result<([f64; 3], [f64; 3])> {
    if cfg.cables.has_leg() {
        return Ok(crate::workspace::grid::reachable_box(
            &cfg.mechanism,
            &cfg.design,
        ));
    }
    let (lo, hi) = cfg.anchor_bounds();
    for (k, name) in ["x", "y", "z"].iter().enumerate() {
        if hi[k] - lo[k] <= 1e-9 {
            return Err(Error::input(format!(
                "mechanism.cable: every anchor has the same {name} = {}, so their bounding box \
                    is flat; give the box to map with --box X0,X1,Y0,Y1,Z0,Z1 (m)",
                crate::io::num(lo[k])
            )));
        }
    }
    Ok((lo, hi))
}

/// The fields of a general robot on a grid (x fastest, then y, then z).
pub struct GeneralFields {
    pub grid: Grid,
    pub evals: Vec<GeneralEval>,
}

impl GeneralFields {
    /// Volume of the cells where `f` holds, m³.
    pub fn volume(&self, f: impl Fn(&GeneralEval) -> bool) -> f64 {
        let cell: f64 = self.grid.step.iter().product();
        self.evals.iter().filter(|e| f(e)).count() as f64 * cell
    }
}

/// The cables of the plan's robot at `points`: a rigid platform at the plan's orientations.
pub fn evaluate_at(
    be: &mut dyn Backend,
    plan: &MapPlan,
    anchors: &[Vec3],
    points: &[Vec3],
) -> Result<Vec<GeneralEval>> {
    let job = CableJob::of(&plan.config, anchors, points);
    match plan.config.cables.rigid() {
        Some(rigid) => {
            let o = plan.orientations.list();
            be.evaluate_cables(&job.rigid(&rigid, crate::backend::Orientations::Every(&o)))
        }
        None => be.evaluate_cables(&job),
    }
}

/// Evaluates the robot at every point of `grid` on `be`, a slab of about a million points at a
/// time.
pub fn evaluate(be: &mut dyn Backend, plan: &MapPlan, grid: &Grid) -> Result<GeneralFields> {
    let cfg = &plan.config;
    let anchors = cfg.anchors();
    let mut evals = Vec::with_capacity(grid.len());
    let n = grid.len();
    let slab = 1 << 20;
    for start in (0..n).step_by(slab) {
        let points: Vec<Vec3> = (start..(start + slab).min(n))
            .map(|i| grid.point(i))
            .collect();
        evals.extend(evaluate_at(be, plan, &anchors, &points)?);
    }
    Ok(GeneralFields { grid: *grid, evals })
}

/// The plan's robot evaluated on `be` at `res` × `res` points of a plane through the box
/// (`lo`, `hi`): axis `ua` fastest, then `va`, axis `fa` fixed at `at`.
pub fn plane_evals(
    be: &mut dyn Backend,
    plan: &MapPlan,
    (lo, hi): ([f64; 3], [f64; 3]),
    (ua, va, fa): (usize, usize, usize),
    at: f64,
    res: usize,
) -> Result<Vec<GeneralEval>> {
    let points = crate::workspace::grid::plane_points((lo, hi), (ua, va, fa), at, res);
    evaluate_at(be, plan, &plan.config.anchors(), &points)
}

/// A rigid platform's part of a figure title: 6-DOF, the angular acceleration and the
/// orientation (or how many orientations the total-orientation map takes).
fn rigid_label(plan: &MapPlan) -> String {
    if !plan.config.cables.is_spatial() {
        return String::new();
    }
    let r = &plan.config.requirements;
    let ang = match r.angular_accel {
        a if a > 0.0 => format!(", α = {} rad/s²", crate::io::num(a)),
        _ => String::new(),
    };
    let o = match plan.orientations.rpy_deg.as_slice() {
        [o] => format!("rpy {}°", o.map(crate::io::num).join("/")),
        all => format!("all {} orientations", all.len()),
    };
    format!(" (6-DOF{ang}), {o}")
}

/// Three slices through the box centre: x–z (y = centre), y–z (x = centre), x–y (z = centre),
/// each drawn as accel_max and as category, with the anchors marked.
fn slices(be: &mut dyn Backend, plan: &MapPlan, out: &OutputDir) -> Result<Vec<SliceRecord>> {
    let cfg = &plan.config;
    let (lo, hi) = plan.bounds;
    // The box centre (exactly 0 where the box is symmetric: no "-0.000" in the titles).
    let mid: [f64; 3] = std::array::from_fn(|a| {
        let m = 0.5 * (lo[a] + hi[a]);
        if m.abs() < 1e-12 * (hi[a] - lo[a]) {
            0.0
        } else {
            m
        }
    });
    let res = plan.slice_res;
    let anchors = cfg.anchors();
    // (name, plane text, u axis, v axis, fixed axis)
    let planes = [
        ("xz_mid", format!("x–z plane, y = {:.3} m", mid[1]), 0, 2, 1),
        ("yz_mid", format!("y–z plane, x = {:.3} m", mid[0]), 1, 2, 0),
        ("xy_mid", format!("x–y plane, z = {:.3} m", mid[2]), 0, 1, 2),
    ];
    let mut records = Vec::new();
    for (name, plane, ua, va, fa) in planes {
        let evals = plane_evals(be, plan, (lo, hi), (ua, va, fa), mid[fa], res)?;
        let shown: Vec<bool> = evals.iter().map(|e| e.reachable).collect();
        let (a_lo, a_hi) = evals
            .iter()
            .filter(|e| e.reachable && e.accel_max.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), e| {
                (a.min(e.accel_max), b.max(e.accel_max))
            });
        // Cells of unbounded capability (no f_max), hatched on the top colour.
        let unbounded: Vec<bool> = evals
            .iter()
            .map(|e| e.reachable && e.accel_max == f64::INFINITY)
            .collect();
        let required = cfg.requirements.accel.value;
        let (c_lo, c_hi) = match (a_lo <= a_hi, unbounded.contains(&true)) {
            (true, false) => (a_lo, a_hi),
            (true, true) => (a_lo, a_hi.max(required)),
            (false, _) => (0.0, required),
        };
        let axis = ["x (m)", "y (m)", "z (m, down)"];
        let mut view = SliceView {
            title: String::new(),
            u_label: axis[ua].into(),
            v_label: axis[va].into(),
            u_range: (lo[ua], hi[ua]),
            v_range: (lo[va], hi[va]),
            v_down: va == 2,
            boundary: Vec::new(),
            outlines: Vec::new(),
            markers: anchors
                .iter()
                .enumerate()
                .map(|(i, a)| ((a[ua], a[va]), format!("A{}", i + 1)))
                .collect(),
            boundary_label: "feasibility boundary".into(),
            markers_label: "anchors (projected)".into(),
            outlines_label: String::new(),
            equal_aspect: true,
            extras: Overlays {
                grey_label: Some("unreachable".into()),
                ..Default::default()
            },
        };
        let feasible: Vec<bool> = evals.iter().map(|e| e.feasible).collect();
        let raster = |values: Vec<f64>, shown: Vec<bool>| Raster {
            nu: res,
            nv: res,
            values,
            shown,
        };
        let accel = raster(evals.iter().map(|e| e.accel_max).collect(), shown.clone());
        view.segments_from_samples(&boundary_segments(&feasible, res, res), &accel);
        let category = raster(
            evals.iter().map(|e| e.category().raster_value()).collect(),
            vec![true; res * res],
        );
        let title = |what: &str| {
            format!(
                "{what} | {} cables{}, a = {}{} | {plane}",
                anchors.len(),
                if cfg.cables.has_leg() {
                    " and the leg"
                } else {
                    ""
                },
                cfg.requirements.accel,
                rigid_label(plan)
            )
        };
        let mut images = Vec::new();
        for (metric, what, r, legend) in [
            (
                "accel_max",
                "accel_max (exact, hyperplane shifting)",
                accel,
                Legend::Scale {
                    scale: ColorScale::Capability {
                        min: c_lo,
                        max: c_hi,
                        required,
                    },
                    label: "accel_max (m/s²)".into(),
                },
            ),
            ("category", "feasibility", category, Legend::Categories),
        ] {
            let mut v = view.clone();
            v.title = title(what);
            if metric == "accel_max" && unbounded.contains(&true) {
                v.extras.hatched = Some((
                    unbounded.clone(),
                    "accel_max = inf (no f_max: the cables balance any force)".into(),
                ));
            }
            let file = format!("{name}_{metric}.png");
            save_png(
                &out.file(&file),
                &render_slice(&v, &r, &legend)?,
                crate::render::SLICE_SIZE,
            )?;
            images.push(file);
        }
        records.push(SliceRecord {
            name: name.into(),
            what: "accel_max and the feasibility categories".into(),
            plane,
            resolution: [res, res],
            u_range: [lo[ua], hi[ua]],
            v_range: [lo[va], hi[va]],
            t_min_range: None,
            t_max_range: None,
            reachable_fraction: shown.iter().filter(|&&s| s).count() as f64 / (res * res) as f64,
            accel_max_range: [a_lo, a_hi],
            images,
        });
    }
    Ok(records)
}

/// What a general robot's meshes and 3-D view show besides the workspaces: its anchors and,
/// with a leg, the leg's base.
fn extras(plan: &MapPlan) -> super::solid::Extras {
    let cfg = &plan.config;
    let n = cfg.cables.cables.len();
    super::solid::Extras {
        anchors: cfg
            .anchors()
            .iter()
            .enumerate()
            .map(|(i, a)| (format!("A{}", i + 1), [a.x, a.y, a.z]))
            .collect(),
        leg_base: cfg.cables.has_leg().then_some([0.0; 3]),
        cylinder: None,
        base_circle: None,
        frame: plan.bounds,
        title: format!(
            "workspace in 3-D | {n} cables{}, a = {}{}",
            if cfg.cables.has_leg() {
                " and the leg"
            } else {
                ""
            },
            cfg.requirements.accel,
            rigid_label(plan)
        ),
        accel: cfg.requirements.accel.to_string(),
    }
}

/// The general robot's fields: flags and the value, in the files' order.
const GENERAL_FLAGS: [&str; 2] = ["reachable", "feasible"];
const GENERAL_VALUES: [&str; 1] = ["accel_max"];

/// What streaming the grid gives besides the files: the meshes, the volumes' point counts and
/// how many points have accel_max = +inf.
struct Streamed {
    meshes: [crate::mesh::Mesh; 2],
    reachable: u64,
    feasible: u64,
    unbounded: usize,
}

/// Evaluates the grid slab by slab of whole planes (about a million points each) on `be`,
/// handing each slab to the data files and the meshes at once and keeping none of it: memory
/// O(slab), as the seed robot's map.
fn stream(be: &mut dyn Backend, plan: &MapPlan, data: &super::DataFiles) -> Result<Streamed> {
    let cfg = &plan.config;
    let grid = &plan.grid;
    let anchors = cfg.anchors();
    let meshes = crate::mesh::WorkspaceMeshes::new(grid);
    let plane = grid.dims[0] * grid.dims[1];
    let mut s = Streamed {
        meshes: Default::default(),
        reachable: 0,
        feasible: 0,
        unbounded: 0,
    };
    let pb = crate::ui::progress_bar(grid.dims[2] as u64, plan.run.quiet, "grid planes");
    for (z0, z1) in super::fields::slabs(grid) {
        let points: Vec<Vec3> = (z0 * plane..z1 * plane).map(|i| grid.point(i)).collect();
        let evals = evaluate_at(be, plan, &anchors, &points)?;
        let reachable: Vec<u8> = evals.iter().map(|e| u8::from(e.reachable)).collect();
        let feasible: Vec<u8> = evals.iter().map(|e| u8::from(e.feasible)).collect();
        let accel: Vec<f64> = evals.iter().map(|e| e.accel_max).collect();
        let mut margins = [
            Vec::with_capacity(evals.len()),
            Vec::with_capacity(evals.len()),
        ];
        for (p, e) in points.iter().zip(&evals) {
            let [r, f] = crate::physics::cables::general_margins(
                &cfg.mechanism,
                &cfg.design,
                &cfg.requirements,
                cfg.cables.has_leg(),
                p,
                e,
            );
            margins[0].push(r);
            margins[1].push(f);
        }
        data.put_fields(z0 * plane, &[&reachable, &feasible], &[&accel])?;
        meshes.put(z0 * plane, [&margins[0], &margins[1]]);
        s.reachable += evals.iter().filter(|e| e.reachable).count() as u64;
        s.feasible += evals.iter().filter(|e| e.feasible).count() as u64;
        s.unbounded += accel.iter().filter(|&&a| a == f64::INFINITY).count();
        pb.inc((z1 - z0) as u64);
    }
    pb.finish_and_clear();
    s.meshes = meshes.finish();
    Ok(s)
}

/// The whole map of a general robot into `out` (staged: all or nothing): the grid streamed
/// into its files and meshes, then the slices, meshes and views.
pub fn run_on(plan: &MapPlan, be: &mut dyn Backend, out: OutputDir) -> Result<MapSummary> {
    let started = Instant::now();
    let grid = &plan.grid;
    let data = super::DataFiles::start_fields(&out, grid, &GENERAL_FLAGS, &GENERAL_VALUES)?;
    let streamed = stream(be, plan, &data)?;
    data.finish()?;
    let t_grid = started.elapsed().as_secs_f64();
    let t = Instant::now();
    let slice_records = slices(be, plan, &out)?;
    let t_slices = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let meshes = streamed.meshes;
    let (solids, mesh_volumes) =
        super::solid::write(be, &out, plan.mesh, plan.views, &meshes, &extras(plan))?;
    let (lo, hi) = plan.bounds;
    let cell: f64 = grid.step.iter().product();
    let cables = &plan.config.cables;
    let summary = MapSummary {
        command: "map".into(),
        schema: crate::schema::MAP.into(),
        wsmap_version: env!("CARGO_PKG_VERSION").into(),
        model: match cables.is_spatial() {
            true => format!(
                "cable robot with a rigid platform: {} cables, six degrees of freedom; exact \
                    capability by hyperplane shifting in the 6-D wrench space (docs/MODEL.md \
                    §11)",
                cables.cables.len()
            ),
            false => format!(
                "general translational cable robot: {} cables{}; exact capability by \
                    hyperplane shifting (docs/MODEL.md §10)",
                cables.cables.len(),
                if cables.has_leg() {
                    " and the spring leg"
                } else {
                    ", no leg"
                }
            ),
        },
        inputs: MapInputs {
            config: plan.config.clone(),
            directions: super::slices::directions_label(&plan.dirs),
            grid: super::GridRecord {
                points_per_axis: plan.points_per_axis,
                origin: grid.origin,
                step: grid.step,
                dims: grid.dims,
                bounds: super::BoxRecord { lo, hi },
                note: format!("{}; arrays are indexed [iz][iy][ix]", plan.box_note),
            },
            slice_resolution: plan.slice_res,
            memory_estimate_bytes: plan.memory,
        },
        backend: be.info(),
        threads: rayon::current_num_threads(),
        timings_s: MapTimings {
            grid: t_grid,
            task: 0.0,
            slices: t_slices,
            write: t.elapsed().as_secs_f64(),
            total: started.elapsed().as_secs_f64(),
        },
        results: MapResults {
            volumes_m3: Volumes {
                reachable: streamed.reachable as f64 * cell,
                static_feasible: None,
                feasible: streamed.feasible as f64 * cell,
            },
            mesh_volumes_m3: Some(mesh_volumes),
            meshes: Some(solids),
            task_cylinder: None,
            why: Vec::new(),
            orientations: cables.is_spatial().then(|| plan.orientations.clone()),
            notes: crate::physics::cables::unbounded_note(streamed.unbounded, grid.len())
                .into_iter()
                .collect(),
        },
        slices: slice_records,
    };
    crate::ui::finish(out, &summary, &plan.run, |log, files| {
        let v = &summary.results.volumes_m3;
        log.info(format!(
            "wrote {} files to {} (general cable robot: reachable {:.4} m³, feasible {:.4} m³)",
            files.len(),
            plan.target.display(),
            v.reachable,
            v.feasible
        ));
        for n in &summary.results.notes {
            log.warn(n);
        }
    })?;
    Ok(summary)
}
