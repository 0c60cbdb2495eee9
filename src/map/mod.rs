//! `wsmap --k 1300 --ls 0.6`: map one design's workspace over a dense 3-D grid, explain where
//! the task cylinder fails, and write PNG slices, `.npy` / `.vti` fields, a slice CSV and
//! `summary.json`.
//!
//! Plan → compute → write: [`MapPlan`] (checked inputs), [`compute`] (the grid's fields, the
//! task cylinder's extremes and diagnosis, the slices, all on the backend) and [`write`] (the
//! files and [`MapSummary`], the typed `summary.json`).

pub mod fields;
pub mod files;
pub mod general;
pub mod resources;
pub mod slices;
pub mod solid;
pub mod summary;

pub use fields::{evaluate_fields, stream_fields, FieldSlab, Fields, FLAG_FIELDS, VALUE_FIELDS};
pub use files::{axis_files, npy_pieces, write_pieces, DataFiles};
pub use resources::check_resources;
pub use summary::{
    BoxRecord, Extreme, GridRecord, MapInputs, MapResults, MapSummary, MapTimings,
    TaskCylinderResult, Volumes,
};

use crate::backend::{self, Backend, CandidateReduction, EvalJob, Poses};
use crate::error::{Error, Result};
use crate::io::outdir::OutputDir;
use crate::model::{Config, Design};
use crate::physics::{Directions, Vec3};
use crate::ui::RunOptions;
use crate::why::Finding;
use crate::workspace::grid::Cylinder;
use crate::workspace::grid::{reachable_box, Grid};
use crate::workspace::task::{
    initial_height, task_cylinder, task_height, task_height_eq12, task_points,
};
use std::path::PathBuf;
use std::time::Instant;

fn xyz(v: &Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The default output folder for a design: `outputs/k<k>_ls<L_s>`.
pub fn default_dir(d: &Design) -> PathBuf {
    PathBuf::from(format!("outputs/k{}_ls{}", d.k, d.ls))
}

/// What `wsmap` (the map) is asked to do, checked before any work or output.
#[derive(Clone, Debug)]
pub struct MapPlan {
    pub config: Config,
    pub dirs: Directions,
    /// Points per axis of the dense grid over the reachable box, and that grid.
    pub points_per_axis: usize,
    pub grid: Grid,
    /// What the fields need, bytes (checked against the memory available).
    pub memory: u64,
    /// Points per axis of each slice image's own grid.
    pub slice_res: usize,
    pub target: PathBuf,
    /// What the grid's box is, in words (`summary.json`'s `inputs.grid.note`).
    pub box_note: &'static str,
    /// The box's corners as given (the grid's first and last points).
    pub bounds: ([f64; 3], [f64; 3]),
    /// The boundary meshes' format (`--mesh`) and the orbiting views (`--views`).
    pub mesh: crate::mesh::MeshFormat,
    pub views: usize,
    /// A rigid platform's orientations (docs/MODEL.md §11): one for the constant-orientation
    /// workspace, several for the total-orientation workspace.
    pub orientations: OrientationSet,
    pub run: RunOptions,
}

/// The orientations a rigid platform's map holds at every position, and the rule that made
/// them (`summary.json`'s `orientations`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OrientationSet {
    pub rule: String,
    pub rpy_deg: Vec<[f64; 3]>,
}

/// The most orientations a total-orientation map takes (each multiplies the work).
pub const MAX_ORIENTATIONS: usize = 10_000;

impl Default for OrientationSet {
    fn default() -> Self {
        OrientationSet::constant(crate::physics::spatial::Orientation::IDENTITY)
    }
}

impl OrientationSet {
    /// The constant-orientation workspace at `o`.
    pub fn constant(o: crate::physics::spatial::Orientation) -> OrientationSet {
        let [r, p, y] = o.rpy_deg.map(crate::io::num);
        OrientationSet {
            rule: format!("constant orientation roll {r}°, pitch {p}°, yaw {y}°"),
            rpy_deg: vec![o.rpy_deg],
        }
    }

    /// `--tilt DEG` about `base`: the platform tilted by 0, DEG/2 and DEG about eight
    /// horizontal axes 45° apart (17 orientations), each after `base`.
    pub fn tilt(deg: f64, base: crate::physics::spatial::Orientation) -> Result<OrientationSet> {
        use crate::physics::spatial::Orientation;
        if !deg.is_finite() || !(0.0..=90.0).contains(&deg) {
            return Err(Error::input(format!(
                "--tilt {}: a tilt is between 0 and 90 degrees",
                crate::io::num(deg)
            )));
        }
        let b = base.matrix();
        let mut rpy = vec![base.rpy_deg];
        for t in [deg / 2.0, deg] {
            for k in 0..8 {
                let r = Orientation::tilt(t, 45.0 * k as f64).matrix() * b;
                rpy.push(Orientation::of_matrix(&r).rpy_deg);
            }
        }
        let [r, p, y] = base.rpy_deg.map(crate::io::num);
        Ok(OrientationSet {
            rule: format!(
                "total-orientation workspace: every orientation tilted by 0, {h}° \
                    and {d}° about \
                    8 horizontal axes 45° apart (17 orientations) from roll {r}°, \
                    pitch {p}°, \
                    yaw {y}°; feasible where all are, accel_max the least",
                h = crate::io::num(deg / 2.0),
                d = crate::io::num(deg)
            ),
            rpy_deg: rpy,
        })
    }

    /// `--orientations FILE`: a CSV of roll,pitch,yaw rows (degrees).
    pub fn file(path: &std::path::Path) -> Result<OrientationSet> {
        let name = path.display().to_string();
        let f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        let rows = crate::io::points::parse_columns(f, &name, ["roll", "pitch", "yaw"])?;
        if rows.is_empty() || rows.len() > MAX_ORIENTATIONS {
            return Err(Error::input(format!(
                "--orientations {name}: {} orientations; give between 1 and \
                    {MAX_ORIENTATIONS}",
                rows.len()
            )));
        }
        let limit = crate::io::points::MAX_ANGLE_DEG;
        if let Some(i) = rows.iter().position(|r| r.iter().any(|v| v.abs() > limit)) {
            return Err(Error::input(format!(
                "--orientations {name}: line {}: an angle beyond {limit} degrees",
                i + 2
            )));
        }
        Ok(OrientationSet {
            rule: format!(
                "total-orientation workspace over the {} orientations of {name}; \
                    feasible \
                    where all are, accel_max the least",
                rows.len()
            ),
            rpy_deg: rows,
        })
    }

    /// The orientations.
    pub fn list(&self) -> Vec<crate::physics::spatial::Orientation> {
        self.rpy_deg
            .iter()
            .map(|&rpy_deg| crate::physics::spatial::Orientation { rpy_deg })
            .collect()
    }
}

/// What a map draws besides its fields: `--slice-res`, `--mesh` and `--views`.
#[derive(Clone, Copy, Debug)]
pub struct Drawings {
    pub slice_res: usize,
    pub mesh: crate::mesh::MeshFormat,
    pub views: usize,
}

impl Drawings {
    /// The slices at `slice_res`, STL meshes and the one view (the defaults).
    pub fn slices(slice_res: usize) -> Drawings {
        Drawings {
            slice_res,
            mesh: crate::mesh::MeshFormat::Stl,
            views: 0,
        }
    }
}

impl MapPlan {
    /// `output` `None` is [`default_dir`] (`outputs/map_<n>cables` for a general cable
    /// robot); `bbox` (`--box`) is the grid's box, which by default is the reachable box of the
    /// seed robot, or for a general cable robot the anchors' bounding box
    /// ([`general::default_box`]).
    pub fn new(
        config: Config,
        dirs: Directions,
        points_per_axis: usize,
        drawings: Drawings,
        output: Option<PathBuf>,
        bbox: Option<([f64; 3], [f64; 3])>,
        run: RunOptions,
    ) -> Result<MapPlan> {
        let Drawings {
            slice_res,
            mesh,
            views,
        } = drawings;
        let n = points_per_axis;
        solid::check_views(views)?;
        if n < 2 {
            return Err(Error::input(format!(
                "--grid {n}: need at least 2 points per axis"
            )));
        }
        if !(8..=2000).contains(&slice_res) {
            return Err(Error::input(format!(
                "--slice-res {slice_res}: must be between 8 and 2000"
            )));
        }
        let general = !config.cables.is_square();
        if general {
            dirs.exact_for_general_robot("--dirs", "mapped")?;
        }
        let robot_box = match general {
            true => general::default_box(&config),
            false => Ok(reachable_box(&config.mechanism, &config.design)),
        };
        let ((lo, hi), box_note) = match bbox {
            Some(b) => {
                coarse_box_warning(b, robot_box.ok(), n, &run);
                (b, "the box given by --box")
            }
            None if general && !config.cables.has_leg() => {
                (robot_box?, "the anchors' bounding box")
            }
            None => (
                robot_box?,
                "bounding box of the spring range and swing limit",
            ),
        };
        // A robot of the file's cable entries beside its sweep and trajectory (`…_<n>cables`),
        // never into the built-in robot's folder.
        let target = match output {
            Some(o) => o,
            None if !config.cables.cables.is_empty() => {
                format!("outputs/map_{}cables", config.cables.cables.len()).into()
            }
            None => default_dir(&config.design),
        };
        let solids = solid::file_bytes(n, mesh, views);
        let memory = check_resources(n, general, slice_res, solids, &target)?;
        Ok(MapPlan {
            mesh,
            views,
            target,
            grid: Grid::spanning(lo, hi, [n, n, n]),
            config,
            dirs,
            points_per_axis: n,
            memory,
            slice_res,
            box_note,
            bounds: (lo, hi),
            orientations: OrientationSet::default(),
            run,
        })
    }

    /// This plan over a rigid platform's `orientations` (refused for a platform that only
    /// translates); the memory check counts the work of each.
    pub fn with_orientations(self, orientations: OrientationSet) -> Result<MapPlan> {
        (self.config.cables).require_spatial("--orientation/--orientations/--tilt")?;
        Ok(MapPlan {
            orientations,
            ..self
        })
    }
}

/// A warning when `--box` puts the grid's points farther apart than the robot is large (its
/// default box, `robot`): the volumes then count a handful of points, each standing for a
/// cell larger than the robot.
fn coarse_box_warning(
    (lo, hi): ([f64; 3], [f64; 3]),
    robot: Option<([f64; 3], [f64; 3])>,
    n: usize,
    run: &RunOptions,
) {
    let Some((rlo, rhi)) = robot else { return };
    let coarse = (0..3).find(|&a| (hi[a] - lo[a]) / (n - 1) as f64 > rhi[a] - rlo[a]);
    if let Some(a) = coarse {
        let r = crate::io::readable;
        crate::ui::Log::new(run.quiet).warn(format!(
            "--box with --grid {n}: grid points {} m apart along {}, more than \
                the robot's own \
                box spans ({} m): the volumes and slices count a handful of \
                points; use a smaller box or more points",
            r((hi[a] - lo[a]) / (n - 1) as f64),
            ["x", "y", "z"][a],
            r(rhi[a] - rlo[a])
        ));
    }
}

/// The largest box `--box` may give, m³ (a cube 1 km on a side): beyond any cable robot, and
/// small enough that a cell's volume stays a meaningful number.
pub const BOX_MAX_VOLUME: f64 = 1e9;

/// `--box X0,X1,Y0,Y1,Z0,Z1` (m): the map's box, each pair increasing and finite.
pub fn parse_box(text: &str) -> Result<([f64; 3], [f64; 3])> {
    let v: Vec<f64> = text
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| {
            Error::input(format!(
                "--box `{text}`: expected six numbers X0,X1,Y0,Y1,Z0,Z1 (m)"
            ))
        })?;
    if v.len() != 6 || v.iter().any(|x| !x.is_finite()) {
        return Err(Error::input(format!(
            "--box `{text}`: expected six finite numbers X0,X1,Y0,Y1,Z0,Z1 (m)"
        )));
    }
    if v.iter()
        .any(|x| x.abs() > crate::model::config::MAGNITUDE_LIMIT)
    {
        return Err(Error::input(format!(
            "--box `{text}`: a coordinate beyond 1e9 m; results would overflow"
        )));
    }
    for (k, name) in ["x", "y", "z"].iter().enumerate() {
        if v[2 * k + 1] <= v[2 * k] {
            return Err(Error::input(format!(
                "--box `{text}`: {name} from {} to {} is empty (the second must be \
                    larger)",
                v[2 * k],
                v[2 * k + 1]
            )));
        }
    }
    let volume = (v[1] - v[0]) * (v[3] - v[2]) * (v[5] - v[4]);
    if volume > BOX_MAX_VOLUME {
        return Err(Error::input(format!(
            "--box `{text}`: spans {} m³, more than {BOX_MAX_VOLUME:e} m³ (a \
                cube 1 km on a \
                side, beyond any cable robot); give the region to map",
            crate::io::readable(volume)
        )));
    }
    Ok(([v[0], v[2], v[4]], [v[1], v[3], v[5]]))
}

/// What [`compute`] returns: the grid's volumes (its fields went to `on_part`), the task
/// cylinder, the slices, and how long each stage took.
pub struct MapResult {
    pub volumes_m3: Volumes,
    pub cylinder: Cylinder,
    pub task: TaskCylinderResult,
    pub why: Vec<Finding>,
    pub slices: Vec<slices::SliceData>,
    pub backend: crate::backend::BackendInfo,
    pub seconds: MapTimings,
}

/// Computes the map on `be`: 1. the dense grid's fields, 2. the task cylinder's extremes
/// (reduced on the backend) and why it fails where it does, 3. the slices.
pub fn compute(
    plan: &MapPlan,
    be: &mut dyn Backend,
    on_part: &(dyn Fn(FieldSlab) -> Result<()> + Sync),
) -> Result<MapResult> {
    let (cfg, dirs, n) = (&plan.config, &plan.dirs, plan.points_per_axis);
    let (mech, design) = (&cfg.mechanism, &cfg.design);
    let mut seconds = MapTimings::default();

    let pb = crate::ui::progress_bar(n as u64, plan.run.quiet, "grid planes");
    let t = Instant::now();
    let counts = stream_fields(be, cfg, dirs, &plan.grid, &pb, on_part)?;
    pb.finish_and_clear();
    seconds.grid = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let cylinder = task_cylinder(mech, design);
    // The task's points: its grid, rim and axis on every level (as a sweep samples it).
    let n_task = n.clamp(8, 96);
    let tpoints = task_points(&cylinder, n_task);
    let tposes = Poses::Points {
        points: &tpoints,
        mask: None,
    };
    let designs = [*design];
    let job = EvalJob {
        mech,
        req: &cfg.requirements,
        dirs,
        designs: &designs,
        poses: tposes,
    };
    let red: CandidateReduction = be.reduce(&job)?[0];
    let why = crate::why::explain(cfg, dirs, &tposes, &crate::why::Outcome::of(&red, &tposes));
    let h = task_height(mech, design);
    let task = TaskCylinderResult {
        height_eq11: h,
        height_eq12_as_printed: task_height_eq12(design),
        radius: cylinder.radius,
        top: cylinder.top,
        bottom: cylinder.bottom,
        initial_height_h: initial_height(mech, design, h),
        grid_points_per_axis: n_task,
        points: red.n_masked,
        reachable_points: red.n_reachable,
        feasible_points: red.n_feasible,
        feasible: red.all_feasible(),
        t_min: Extreme::of(red.t_min, red.t_min_at, &tpoints),
        t_max: Extreme::of(red.t_max, red.t_max_at, &tpoints),
        accel_min: Extreme::of(red.accel_min, red.accel_min_at, &tpoints),
    };
    seconds.task = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let specs = slices::standard_slices(mech, design, &cylinder);
    let pb = crate::ui::progress_bar(specs.len() as u64, plan.run.quiet, "slices");
    let slices = slices::evaluate_all(be, cfg, dirs, &specs, plan.slice_res, &pb)?;
    pb.finish_and_clear();
    seconds.slices = t.elapsed().as_secs_f64();
    let cell: f64 = plan.grid.step.iter().product();
    let [reachable, static_feasible, feasible] = counts.map(|c| c as f64 * cell);
    Ok(MapResult {
        volumes_m3: Volumes {
            reachable,
            static_feasible: Some(static_feasible),
            feasible,
        },
        cylinder,
        task,
        why,
        slices,
        backend: be.info(),
        seconds,
    })
}

/// Writes the map into `out` (staged): the slices drawn while the last blocks of the data
/// files (started by [`run_on`], filled by [`compute`]) reach the disk; returns the summary
/// (`summary.json` is written by the caller, see [`crate::ui::finish`]).
pub fn write(
    plan: &MapPlan,
    r: &MapResult,
    data: DataFiles,
    meshes: &[crate::mesh::Mesh; 2],
    be: &mut dyn Backend,
    out: &OutputDir,
    started: Instant,
) -> Result<MapSummary> {
    let (cfg, grid, n) = (&plan.config, &plan.grid, plan.points_per_axis);
    let t = Instant::now();
    let records = slices::write_all(cfg, &plan.dirs, &r.cylinder, &r.slices, out)?;
    let (solids, mesh_volumes) = solid::write(
        be,
        out,
        plan.mesh,
        plan.views,
        meshes,
        &seed_extras(plan, &r.cylinder),
    )?;
    data.finish()?;
    let mut seconds = r.seconds;
    seconds.write = t.elapsed().as_secs_f64();
    seconds.total = started.elapsed().as_secs_f64();
    let (lo, hi) = plan.bounds;
    Ok(MapSummary {
        command: "map".into(),
        schema: crate::schema::MAP.into(),
        wsmap_version: env!("CARGO_PKG_VERSION").into(),
        model: "three cable groups (or three anchors) and the spring leg: the \
            square case, \
            unique tensions in closed form, exact and sampled bounds \
            (docs/MODEL.md §2–7)"
            .into(),
        inputs: MapInputs {
            config: cfg.clone(),
            directions: slices::directions_label(&plan.dirs),
            grid: GridRecord {
                points_per_axis: n,
                origin: grid.origin,
                step: grid.step,
                dims: grid.dims,
                bounds: BoxRecord { lo, hi },
                note: format!("{}; arrays are indexed [iz][iy][ix]", plan.box_note),
            },
            slice_resolution: plan.slice_res,
            memory_estimate_bytes: plan.memory,
        },
        backend: r.backend.clone(),
        threads: rayon::current_num_threads(),
        timings_s: seconds,
        results: MapResults {
            volumes_m3: r.volumes_m3,
            mesh_volumes_m3: Some(mesh_volumes),
            meshes: Some(solids),
            task_cylinder: Some(r.task.clone()),
            why: r.why.clone(),
            orientations: None,
            notes: Vec::new(),
        },
        slices: records,
    })
}

/// What the seed robot's meshes and 3-D view show besides the workspaces: the winch points,
/// the leg's base, the task cylinder and the base circle.
fn seed_extras(plan: &MapPlan, c: &Cylinder) -> solid::Extras {
    let cfg = &plan.config;
    let winches = crate::physics::winch_points(&cfg.mechanism);
    solid::Extras {
        anchors: winches
            .iter()
            .enumerate()
            .map(|(i, w)| (format!("B{}", i + 1), xyz(w)))
            .collect(),
        leg_base: Some([0.0; 3]),
        cylinder: Some((c.radius, c.top, c.bottom)),
        base_circle: Some(cfg.mechanism.base_radius),
        frame: plan.bounds,
        title: format!(
            "workspace in 3-D | k = {} N/m, L_s = {} m, a = {}",
            crate::io::readable(cfg.design.k),
            crate::io::readable(cfg.design.ls),
            cfg.requirements.accel
        ),
        accel: cfg.requirements.accel.to_string(),
    }
}

/// Runs the map on `be` into `out` (the staged `plan.target`: all or nothing) and returns
/// its summary.
pub fn run_on(plan: &MapPlan, be: &mut dyn Backend, out: OutputDir) -> Result<MapSummary> {
    if !plan.config.cables.is_square() {
        return Err(Error::input(
            "internal: a general cable robot's map is general::run_on",
        ));
    }
    let started = Instant::now();
    let data = DataFiles::start(&out, &plan.grid)?;
    let meshes = crate::mesh::WorkspaceMeshes::new(&plan.grid);
    let result = compute(plan, be, &|slab| {
        meshes.put(slab.start, slab.margins);
        data.put(&slab)
    })?;
    let meshes = meshes.finish();
    let summary = write(plan, &result, data, &meshes, be, &out, started)?;
    crate::ui::finish(out, &summary, &plan.run, |log, files| {
        log.info(format!(
            "wrote {} files to {} in {:.1} s",
            files.len(),
            plan.target.display(),
            started.elapsed().as_secs_f64()
        ));
        for f in &summary.results.why {
            log.info(f.line());
        }
    })?;
    Ok(summary)
}

/// Runs `wsmap` (the map) on the backend the plan names.
pub fn run(plan: &MapPlan) -> Result<()> {
    // The output folder is refused (exists, unwritable) before a GPU is sought.
    let out = OutputDir::create(&plan.target, plan.run.force)?;
    let mut be = backend::select_for(plan.run.backend, plan.run.quiet, &plan.config)?;
    if !plan.config.cables.is_square() {
        return general::run_on(plan, be.as_mut(), out).map(|_| ());
    }
    run_on(plan, be.as_mut(), out).map(|_| ())
}
