//! The request layer: what a caller asks each command for, in plain structs (no clap), turned
//! into the commands' checked plans in one place. The CLI ([`crate::cli`], which only parses
//! flags into these) and the Python module both fill them, so every default, every
//! precedence (flag, then config file, then default) and every refusal is written here once.
//! (The shape of ripgrep's low-level arguments → high-level arguments.)

use crate::error::{Error, Result};
use crate::model::{Accel, Config};
use crate::physics::spatial::Orientation;
use crate::physics::{Directions, Vec3};
use crate::sweep::Method;
use crate::ui::RunOptions;
use crate::workspace::directions::{fibonacci_sphere, normalised, read_directions};
use std::path::PathBuf;

/// Where the configuration comes from.
#[derive(Clone, Debug)]
pub enum ConfigSource {
    /// A TOML file (`--config FILE`).
    File(PathBuf),
    /// TOML text (the Python module's `config=dict`).
    Toml(String),
}

/// The robot and its requirements: a configuration, then these values over it (each `None`
/// keeps the configuration's value, whose own absent keys are the defaults of paper Table 1).
/// The spring design (k, L_s) is the command's own (one design, or a sweep's many).
#[derive(Clone, Debug, Default)]
pub struct ModelRequest {
    pub config: Option<ConfigSource>,
    pub accel: Option<Accel>,
    pub fmin: Option<f64>,
    pub fmax: Option<f64>,
    pub base_radius: Option<f64>,
    pub platform_radius: Option<f64>,
    pub mass: Option<f64>,
    pub rod_length: Option<f64>,
    pub gravity: Option<f64>,
    pub swing_limit: Option<f64>,
    pub compression_limit: Option<f64>,
    /// A rigid platform's required angular acceleration, rad/s².
    pub angular_accel: Option<f64>,
    /// A rigid platform's least cable clearance, m.
    pub cable_clearance: Option<f64>,
}

fn set<T>(slot: &mut T, v: Option<T>) {
    if let Some(v) = v {
        *slot = v;
    }
}

impl ModelRequest {
    /// Defaults, then the configuration, then these values (not validated yet).
    pub fn load(&self) -> Result<Config> {
        let mut c = match &self.config {
            Some(ConfigSource::File(p)) => Config::from_file(p)?,
            Some(ConfigSource::Toml(text)) => {
                Config::from_toml(text).map_err(|m| Error::input(format!("config: {m}")))?
            }
            None => Config::default(),
        };
        let m = &mut c.mechanism;
        set(&mut m.base_radius, self.base_radius);
        set(&mut m.platform_radius, self.platform_radius);
        set(&mut m.mass, self.mass);
        set(&mut m.rod_length, self.rod_length);
        set(&mut m.gravity, self.gravity);
        set(&mut m.swing_limit_deg, self.swing_limit);
        set(&mut m.compression_limit, self.compression_limit);
        set(&mut c.requirements.accel, self.accel);
        set(&mut c.requirements.fmin, self.fmin);
        if self.fmax.is_some() {
            c.requirements.fmax = self.fmax;
        }
        set(&mut c.requirements.angular_accel, self.angular_accel);
        if self.cable_clearance.is_some() {
            c.requirements.cable_clearance = self.cable_clearance;
        }
        if !c.cables.cables.is_empty() {
            // A cable robot's geometry is its anchors; its cables meet at the platform centre.
            for (flag, given) in [
                ("--base-radius", self.base_radius.is_some()),
                ("--platform-radius", self.platform_radius.is_some()),
            ] {
                if given {
                    eprintln!(
                        "wsmap: warning: {flag}: this robot's cables are given by their \
                            anchors \
                            (mechanism.cable) and meet at the platform centre, so {flag} \
                            changes nothing"
                    );
                }
            }
        }
        Ok(c)
    }

    /// The parameters this request sets over the configuration.
    pub fn params_set(&self) -> Vec<crate::model::param::Param> {
        use crate::model::param::Param;
        [
            (Param::Accel, self.accel.is_some()),
            (Param::Fmin, self.fmin.is_some()),
            (Param::Fmax, self.fmax.is_some()),
            (Param::BaseRadius, self.base_radius.is_some()),
            (Param::PlatformRadius, self.platform_radius.is_some()),
            (Param::Mass, self.mass.is_some()),
            (Param::RodLength, self.rod_length.is_some()),
            (Param::Gravity, self.gravity.is_some()),
            (Param::SwingLimitDeg, self.swing_limit.is_some()),
            (Param::CompressionLimit, self.compression_limit.is_some()),
        ]
        .into_iter()
        .filter_map(|(p, set)| set.then_some(p))
        .collect()
    }

    /// The configuration with one spring design (`k`, `ls` over the configuration's),
    /// validated.
    pub fn config(&self, k: Option<f64>, ls: Option<f64>) -> Result<Config> {
        let mut c = self.load()?;
        set(&mut c.design.k, k);
        set(&mut c.design.ls, ls);
        c.validate()?;
        if !c.cables.has_leg() && (k.is_some() || ls.is_some()) {
            eprintln!(
                "wsmap: warning: --k/--ls: this robot has no leg (mechanism.leg = \
                    false), so \
                    the spring design changes nothing"
            );
        }
        Ok(c)
    }
}

/// The acceleration directions of the tension bounds.
#[derive(Clone, Debug, Default)]
pub enum DirectionsRequest {
    /// Every direction, in closed form.
    #[default]
    Exact,
    /// `--dirs`'s text: `exact` or a number of Fibonacci-sphere directions.
    Text(String),
    /// That many Fibonacci-sphere directions.
    Count(usize),
    /// A CSV file (header x,y,z), normalised on read.
    File(PathBuf),
    /// Given directions, normalised.
    List(Vec<Vec3>),
}

/// The most sampled directions a run may use (40 bytes each: f64 and f32 copies).
pub const MAX_DIRECTIONS: usize = 1_000_000;

impl DirectionsRequest {
    pub fn resolve(&self) -> Result<Directions> {
        let capped = |d: Vec<Vec3>, what: String| {
            if d.len() > MAX_DIRECTIONS {
                return Err(Error::input(format!(
                    "{what}: {} directions, more than the {MAX_DIRECTIONS} a run takes \
                        (exact \
                        bounds need none: --dirs exact)",
                    d.len()
                )));
            }
            Ok(Directions::Sampled(d))
        };
        match self {
            DirectionsRequest::Exact => Ok(Directions::Exact),
            DirectionsRequest::File(f) => {
                capped(read_directions(f)?, format!("--dirs-file {}", f.display()))
            }
            DirectionsRequest::List(l) => capped(normalised(l, "directions")?, "directions".into()),
            DirectionsRequest::Count(n) => fibonacci(*n, &n.to_string()),
            DirectionsRequest::Text(t) if t.eq_ignore_ascii_case("exact") => Ok(Directions::Exact),
            DirectionsRequest::Text(t) => match t.parse::<usize>() {
                Ok(n) => fibonacci(n, t),
                Err(_) => fibonacci(0, t),
            },
        }
    }
}

/// `n` Fibonacci-sphere directions (`text` as the user wrote the count).
fn fibonacci(n: usize, text: &str) -> Result<Directions> {
    if n > MAX_DIRECTIONS {
        return Err(Error::input(format!(
            "--dirs {n}: the directions alone would need {:.1} GiB of memory, \
                and every \
                position would take {n} dot products; at most {MAX_DIRECTIONS} \
                (exact bounds need none: --dirs exact)",
            n as f64 * 40.0 / (1u64 << 30) as f64
        )));
    }
    if n == 0 {
        return Err(Error::input(format!(
            "invalid --dirs `{text}` (write `exact` or a number of directions ≥ 1)"
        )));
    }
    Ok(Directions::Sampled(fibonacci_sphere(n)))
}

/// `wsmap [map]`.
#[derive(Clone, Debug)]
pub struct MapRequest {
    pub model: ModelRequest,
    pub k: Option<f64>,
    pub ls: Option<f64>,
    pub dirs: DirectionsRequest,
    pub grid: usize,
    pub slice_res: usize,
    /// `--box X0,X1,Y0,Y1,Z0,Z1`.
    pub bbox: Option<String>,
    pub output: Option<PathBuf>,
    /// `--mesh`'s text.
    pub mesh: String,
    pub views: usize,
    /// A rigid platform's `--orientation R,P,Y` (the constant-orientation workspace, or the
    /// base of `--tilt`).
    pub orientation: Option<String>,
    /// `--orientations FILE` (roll,pitch,yaw rows: the total-orientation workspace).
    pub orientations: Option<PathBuf>,
    /// `--tilt DEG` (the total-orientation workspace over the tilts up to DEG).
    pub tilt: Option<f64>,
    pub run: RunOptions,
}

impl MapRequest {
    pub fn plan(&self) -> Result<crate::map::MapPlan> {
        let plan = self.plan_one()?;
        let base = self
            .orientation
            .as_deref()
            .map(|t| parse_orientation(t, "--orientation"))
            .transpose()?;
        let set = match (&self.orientations, self.tilt, base) {
            (None, None, None) => return Ok(plan),
            (Some(_), _, Some(_)) | (Some(_), Some(_), _) => {
                return Err(Error::input(
                    "--orientations FILE lists every orientation: give it without \
                        --orientation and --tilt",
                ))
            }
            (Some(f), None, None) => crate::map::OrientationSet::file(f)?,
            (None, Some(t), b) => {
                crate::map::OrientationSet::tilt(t, b.unwrap_or(Orientation::IDENTITY))?
            }
            (None, None, Some(b)) => crate::map::OrientationSet::constant(b),
        };
        plan.with_orientations(set)
    }

    fn plan_one(&self) -> Result<crate::map::MapPlan> {
        crate::map::MapPlan::new(
            self.model.config(self.k, self.ls)?,
            self.dirs.resolve()?,
            self.grid,
            crate::map::Drawings {
                slice_res: self.slice_res,
                mesh: crate::mesh::MeshFormat::parse(&self.mesh)?,
                views: self.views,
            },
            self.output.clone(),
            self.bbox
                .as_deref()
                .map(crate::map::parse_box)
                .transpose()?,
            self.run,
        )
    }
}

/// `wsmap eval`.
#[derive(Clone, Debug)]
pub struct EvalRequest {
    pub model: ModelRequest,
    pub k: Option<f64>,
    pub ls: Option<f64>,
    pub dirs: DirectionsRequest,
    pub points: PathBuf,
    pub output: Option<PathBuf>,
    /// `--orientation R,P,Y`'s text.
    pub orientation: Option<String>,
    pub run: RunOptions,
}

impl EvalRequest {
    pub fn plan(&self) -> Result<crate::eval::EvalPlan> {
        crate::eval::EvalPlan::new(
            self.model.config(self.k, self.ls)?,
            self.dirs.resolve()?,
            self.points.clone(),
            self.output.clone(),
            self.orientation
                .as_deref()
                .map(|t| parse_orientation(t, "--orientation"))
                .transpose()?,
            self.run,
        )
    }
}

/// `R,P,Y`: roll, pitch, yaw in degrees (R = Rz(yaw)·Ry(pitch)·Rx(roll)); `what` names the
/// input in errors.
pub fn parse_orientation(text: &str, what: &str) -> Result<Orientation> {
    let bad = |why: &str| {
        Error::input(format!(
            "{what} `{text}`: {why} (write roll,pitch,yaw in degrees, e.g. \
                0,10,-30)"
        ))
    };
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| bad("not three numbers"))?;
    let rpy_deg = <[f64; 3]>::try_from(v.as_slice()).map_err(|_| bad("not three numbers"))?;
    if rpy_deg.iter().any(|a| !a.is_finite()) {
        return Err(bad("an angle is not a finite number"));
    }
    if rpy_deg
        .iter()
        .any(|a| a.abs() > crate::io::points::MAX_ANGLE_DEG)
    {
        return Err(bad("an angle beyond 10000 degrees"));
    }
    Ok(Orientation { rpy_deg })
}

/// `wsmap sweep`: the candidates as `--k`/`--ls` values (`a..=b` with a count or step, a
/// comma list, one value), each over the config file's `[sweep]` table.
#[derive(Clone, Debug)]
pub struct SweepRequest {
    pub model: ModelRequest,
    /// Mechanism and requirement parameters as the sweep's flags give them (over `model` and
    /// the file's `[sweep]` table): one value sets it, several make a design-space axis.
    pub axes: Vec<AxisRequest>,
    pub dirs: DirectionsRequest,
    pub k: Option<String>,
    pub k_num: Option<usize>,
    pub k_step: Option<f64>,
    pub ls: Option<String>,
    pub ls_num: Option<usize>,
    pub ls_step: Option<f64>,
    pub task: Option<String>,
    pub grid: Option<usize>,
    pub min_height: Option<f64>,
    pub refine: bool,
    pub method: Method,
    pub shard_index: Option<usize>,
    pub shard_count: Option<usize>,
    pub merge: Option<PathBuf>,
    pub allow_mixed: bool,
    pub output: Option<PathBuf>,
    pub run: RunOptions,
}

/// One parameter of a sweep as given: its values (`0.26,0.31,0.36`, `a..=b`, one value; for
/// `accel` each may be written `3g`) and the count or step of a range.
#[derive(Clone, Debug)]
pub struct AxisRequest {
    pub param: crate::model::param::Param,
    pub values: Option<crate::model::config::ValuesSpec>,
    pub num: Option<usize>,
    pub step: Option<f64>,
}

/// The sweep's parameters resolved over `cfg`: the flag's values (`flags`), else the file's
/// `[sweep]` table's; one value is set in `cfg` (an acceleration keeps how it was written),
/// several become an axis of the returned space. A flag that changes nothing for this robot
/// (`--base-radius` with cable entries) is said on stderr, as for the other commands.
/// `set`: the parameters the model request already set (one value each, as the Python
/// module's scalars): like a flag, they override the file's axis.
fn resolve_axes(
    cfg: &mut Config,
    flags: &[AxisRequest],
    set: &[crate::model::param::Param],
) -> Result<crate::sweep::space::Space> {
    use crate::model::config::ValuesSpec;
    use crate::model::param::Param;
    use crate::sweep::values::{expand_axis, AxisNames, Source};
    let file = cfg.sweep.clone();
    let mut axes = Vec::new();
    for param in Param::ALL {
        let (given, source) = match flags.iter().find(|a| a.param == param) {
            Some(a) => ((a.values.clone(), a.num, a.step), Source::Flag),
            None if set.contains(&param) => continue,
            None => (file.axis(param), Source::File),
        };
        let (values, num, step) = given;
        let what = match source {
            Source::Flag => param.flag(),
            Source::File => param.name(),
        };
        let names = AxisNames {
            what,
            values: source,
            count: source,
        };
        let Some(spec) = values else {
            if num.is_some() || step.is_some() {
                return Err(Error::input(format!(
                    "{}: goes with a range {} a..=b",
                    names.name(if num.is_some() { "num" } else { "step" }),
                    names.name("")
                )));
            }
            continue;
        };
        // An acceleration's values may carry `g`: read each as an `Accel`, then as m/s².
        let mut accels = Vec::new();
        let spec = match (param, &spec.joined()) {
            (Param::Accel, ValuesSpec::Text(t)) => {
                let bad = |m: String| Error::input(format!("{}: {m}", names.name("")));
                let read = |t: &str| t.trim().parse::<Accel>().map_err(&bad);
                match t.split_once("..") {
                    Some((a, b)) => {
                        let (b, inclusive) = (b.strip_prefix('=').unwrap_or(b), "..=");
                        let (a, b) = (read(a)?.value, read(b)?.value);
                        ValuesSpec::Text(format!(
                            "{}{inclusive}{}",
                            crate::io::num(a),
                            crate::io::num(b)
                        ))
                    }
                    None => {
                        accels = t.split(',').map(read).collect::<Result<Vec<_>>>()?;
                        ValuesSpec::List(accels.iter().map(|a| a.value).collect())
                    }
                }
            }
            (_, joined) => joined.clone(),
        };
        let values = expand_axis(&spec, num, step, names, param.allows_zero())?;
        match values.as_slice() {
            [v] => {
                // One value of a parameter this robot does not have: said as for the other
                // commands (a radius of a cable list changes nothing), or refused (a scale of
                // anchors the robot does not list).
                match (param, param.applies_to(cfg)) {
                    (Param::BaseRadius | Param::PlatformRadius, Err(m)) => {
                        eprintln!("wsmap: warning: {}: {m}", names.name(""))
                    }
                    (_, Err(m)) => return Err(Error::input(format!("{}: {m}", names.name("")))),
                    (_, Ok(_)) => {}
                }
                param.apply(cfg, *v);
                if let [a] = accels.as_slice() {
                    cfg.requirements.accel = *a;
                }
            }
            _ => axes.push(crate::sweep::space::Axis {
                name: param,
                values,
            }),
        }
    }
    crate::sweep::space::Space::new(axes)
}

impl SweepRequest {
    /// Flags, then the config file's `[sweep]` table, then defaults.
    pub fn plan(&self) -> Result<crate::sweep::SweepRun> {
        use crate::model::config::ValuesSpec;
        let mut cfg = self.model.load()?;
        let space = resolve_axes(&mut cfg, &self.axes, &self.model.params_set())?;
        cfg.validate()?;
        let f = &cfg.sweep;
        let spec =
            |flag: &Option<String>, file: &Option<ValuesSpec>, default: &str| match (flag, file) {
                (Some(t), _) => ValuesSpec::Text(t.clone()),
                (None, Some(v)) => v.clone(),
                (None, None) => ValuesSpec::Text(default.into()),
            };
        // The count or step given by flags, else by the file (never one from each).
        use crate::sweep::values::{expand_named, AxisNames, Source};
        let source = |flag: bool| if flag { Source::Flag } else { Source::File };
        let pick = |a: Option<usize>,
                    b: Option<usize>,
                    step_a: Option<f64>,
                    step_b: Option<f64>| match (a, step_a) {
            (None, None) => (b, step_b, source(b.is_none() && step_b.is_none())),
            (a, s) => (a, s, Source::Flag),
        };
        // The values are the file's only where the file gives them and no flag does.
        let names = |what, flag: &Option<String>, file: &Option<ValuesSpec>, count| AxisNames {
            what,
            values: source(flag.is_some() || file.is_none()),
            count,
        };
        let (k_num, k_step, k_count) = pick(self.k_num, f.k_num, self.k_step, f.k_step);
        let (ls_num, ls_step, ls_count) = pick(self.ls_num, f.ls_num, self.ls_step, f.ls_step);
        let ks = expand_named(
            &spec(&self.k, &f.k, "200..=6000"),
            k_num,
            k_step,
            96,
            names("k", &self.k, &f.k, k_count),
        )?;
        let lss = expand_named(
            &spec(&self.ls, &f.ls, "0.3..=1.5"),
            ls_num,
            ls_step,
            64,
            names("ls", &self.ls, &f.ls, ls_count),
        )?;
        let task_text = self
            .task
            .clone()
            .or_else(|| f.task.clone())
            .unwrap_or_else(|| "inscribed".into());
        let grid = self.grid.or(f.grid).unwrap_or(24);
        let min_height = self.min_height.or(f.min_height).unwrap_or(0.25);
        let (plan, notes) = crate::sweep::SweepPlan::new(
            cfg,
            self.dirs.resolve()?,
            ks,
            lss,
            task_text,
            grid,
            min_height,
        )?
        .with_space(space)?;
        for n in notes {
            eprintln!("wsmap: warning: {n}");
        }
        // A general robot's sweep beside its map and trajectory (`…_<n>cables`), never into
        // the built-in robot's folder.
        let default_target = match plan.cfg.cables.cables.is_empty() {
            true => "outputs/sweep".into(),
            false => format!("outputs/sweep_{}cables", plan.cfg.cables.cables.len()).into(),
        };
        Ok(crate::sweep::SweepRun {
            plan,
            method: self.method,
            refine: self.refine,
            shard_index: self.shard_index,
            shard_count: self.shard_count,
            merge_into: self.merge.clone(),
            allow_mixed: self.allow_mixed,
            target: self.output.clone().unwrap_or(default_target),
            run: self.run,
        })
    }
}

/// `wsmap traj`.
#[derive(Clone, Debug)]
pub struct TrajRequest {
    pub model: ModelRequest,
    pub k: Option<f64>,
    pub ls: Option<f64>,
    /// `paper`, `door`, a CSV of samples or `waypoints:FILE`.
    pub path: String,
    pub timing: crate::traj::Timing,
    pub dt: f64,
    pub fd_dt: f64,
    pub leg_mass: f64,
    pub output: Option<PathBuf>,
    pub run: RunOptions,
}

impl TrajRequest {
    pub fn plan(&self) -> Result<crate::traj::TrajPlan> {
        let config = self.model.config(self.k, self.ls)?;
        config.cables.require_inertia("traj")?;
        crate::traj::TrajPlan::new(
            config,
            &self.path,
            self.timing,
            self.dt,
            self.fd_dt,
            self.leg_mass,
            self.output.clone(),
            self.run,
        )
    }
}

/// `wsmap bench`.
#[derive(Clone, Debug)]
pub struct BenchRequest {
    pub model: ModelRequest,
    pub k: Option<f64>,
    pub ls: Option<f64>,
    pub candidates: Option<usize>,
    pub grid: usize,
    pub dirs: Option<usize>,
    pub repeat: usize,
    pub run: RunOptions,
}

impl BenchRequest {
    pub fn plan(&self) -> Result<crate::bench::BenchPlan> {
        let config = self.model.config(self.k, self.ls)?;
        if !config.cables.is_square() && (self.candidates.is_some() || self.dirs.is_some()) {
            return Err(Error::input(
                "--candidates/--dirs: they size the three-group workload; a \
                    general cable \
                    robot's bench times its exact test over --grid³ poses (and, with \
                    a leg, its design sweep)",
            ));
        }
        crate::bench::BenchPlan::new(
            config,
            self.candidates.unwrap_or(64),
            self.grid,
            self.dirs.unwrap_or(256),
            self.repeat,
            self.run,
        )
    }
}
