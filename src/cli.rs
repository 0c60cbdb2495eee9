//! Command-line definitions (clap derive): the only module that sees clap. Each command's flags
//! become its plain request ([`crate::request`]), which checks them into a plan.
//!
//! The same flag means the same thing in every command: `--config`, the mechanism and design
//! flags, `--accel`, `--fmin`, `--fmax`, `--backend`, `-o/--output`, `--quiet`, `--json`,
//! `--force`.

use crate::backend::BackendChoice;
use crate::error::Result;
use crate::model::Accel;
use crate::sweep::Method;
use crate::ui::RunOptions;
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// Without a subcommand, wsmap maps one design (`wsmap --k 1300 --ls 0.6`).
#[derive(Debug, Parser)]
#[command(
    name = "wsmap",
    version,
    about = "Workspace maps and spring design for the 3T cable-driven parallel \
        robot of ZHU et \
        al. 2021",
    args_conflicts_with_subcommands = true
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    #[command(flatten)]
    pub map: MapArgs,
}

// Parsed once per run: the size of the largest variant does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Map one design's workspace (the default command): PNG slices, .npy/.vti fields,
    /// summary.json.
    Map(MapArgs),
    /// Evaluate tensions, acceleration capability and flags at positions read from a CSV file.
    Eval(EvalArgs),
    /// Evaluate many (k, L_s) candidates over a task workspace and choose the design.
    Sweep(SweepArgs),
    /// Inverse dynamics along a trajectory, with a forward-dynamics cross-check.
    Traj(TrajArgs),
    /// Reproduce the paper's analysis and write report.md beside its printed numbers.
    Paper(PaperArgs),
    /// Combine sweep shards (shard-*.json) into sweep.csv, summary.json and plots.
    Merge(MergeArgs),
    /// Print the full default configuration file (TOML, units in comments).
    Config,
    /// List the GPU adapters wgpu can see (name, backend, type, driver, key limits).
    Devices {
        /// JSON on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Throughput of the sweep-shaped workload on every available backend.
    Bench(BenchArgs),
}

/// `wsmap bench`.
#[derive(Debug, Clone, Args)]
pub struct BenchArgs {
    /// Design candidates (a block of (k, L_s) around the configured design) [default 64]; the
    /// three-group workload only.
    #[arg(long)]
    pub candidates: Option<usize>,
    /// Grid points per axis (positions = grid³).
    #[arg(long, default_value_t = 64)]
    pub grid: usize,
    /// Sampled directions for the sampled-bounds run [default 256]; the three-group workload
    /// only (a general cable robot from --config is timed on its exact test).
    #[arg(long)]
    pub dirs: Option<usize>,
    /// Runs per measurement (the best is reported).
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub run: RunArgs,
}

/// Mechanism, design and requirement flags shared by every computing command. Each overrides
/// the value from `--config FILE`, which overrides the defaults (paper Table 1).
#[derive(Debug, Clone, Args)]
pub struct ModelArgs {
    /// Spring stiffness k, N/m [default 1300].
    #[arg(long, value_name = "N/m", allow_negative_numbers = true)]
    pub k: Option<f64>,
    /// Spring free length L_s, m [default 0.6].
    #[arg(long, value_name = "m", allow_negative_numbers = true)]
    pub ls: Option<f64>,
    #[command(flatten)]
    pub common: CommonModelArgs,
}

impl ModelArgs {
    /// The request's robot and its requirements; the design is `k`, `ls`.
    pub fn request(&self) -> crate::request::ModelRequest {
        self.common.request()
    }
}

/// The flags of [`ModelArgs`] other than the design (k, L_s), for commands that take many
/// designs (`sweep`).
#[derive(Debug, Clone, Args)]
pub struct CommonModelArgs {
    /// TOML configuration file (see `wsmap config`).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Acceleration magnitude required in every direction: `5g` or a number in m/s² [default 5g].
    #[arg(long, value_name = "A", allow_hyphen_values = true)]
    pub accel: Option<Accel>,
    /// Least group tension f_min, N [default 10].
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub fmin: Option<f64>,
    /// Largest group tension f_max, N [default: none].
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub fmax: Option<f64>,
    /// Base circle radius R, m [default 0.3].
    #[arg(long, value_name = "m", allow_negative_numbers = true)]
    pub base_radius: Option<f64>,
    /// Platform radius r, m [default 0.1].
    #[arg(long, value_name = "m", allow_negative_numbers = true)]
    pub platform_radius: Option<f64>,
    /// Platform mass m, kg [default 0.6].
    #[arg(long, value_name = "kg", allow_negative_numbers = true)]
    pub mass: Option<f64>,
    /// Guide rod length S, m [default 0.4].
    #[arg(long, value_name = "m", allow_negative_numbers = true)]
    pub rod_length: Option<f64>,
    /// Gravitational acceleration g, m/s² [default 9.81].
    #[arg(long, value_name = "m/s²", allow_negative_numbers = true)]
    pub gravity: Option<f64>,
    /// Leg swing limit from the z axis, degrees [default 45].
    #[arg(long, value_name = "deg", allow_negative_numbers = true)]
    pub swing_limit: Option<f64>,
    /// Largest spring compression, fraction of L_s [default 0.5].
    #[arg(long, value_name = "fraction", allow_negative_numbers = true)]
    pub compression_limit: Option<f64>,
    /// A rigid platform's angular acceleration required in every direction with the linear
    /// one, rad/s² [default 0].
    #[arg(long, value_name = "rad/s²", allow_negative_numbers = true)]
    pub angular_accel: Option<f64>,
    /// A rigid platform's least distance between two cable segments, m: closer poses count
    /// as infeasible [default: not checked].
    #[arg(long, value_name = "m", allow_negative_numbers = true)]
    pub cable_clearance: Option<f64>,
}

impl CommonModelArgs {
    pub fn request(&self) -> crate::request::ModelRequest {
        crate::request::ModelRequest {
            config: self.config.clone().map(crate::request::ConfigSource::File),
            accel: self.accel,
            fmin: self.fmin,
            fmax: self.fmax,
            base_radius: self.base_radius,
            platform_radius: self.platform_radius,
            mass: self.mass,
            rod_length: self.rod_length,
            gravity: self.gravity,
            swing_limit: self.swing_limit,
            compression_limit: self.compression_limit,
            angular_accel: self.angular_accel,
            cable_clearance: self.cable_clearance,
        }
    }
}

/// The sweep's mechanism and requirement flags: each takes what `--k` takes — one value, a
/// comma list or `a..=b` with `--NAME-num`/`--NAME-step` — and several values make it an axis
/// of the design space (`sweep::space`).
macro_rules! sweep_model_args {
    ($($param:ident: $field:ident, $num:ident, $step:ident, $flag:literal, $unit:literal,
        $help:literal;)*) => {
        /// [`CommonModelArgs`] for `wsmap sweep`: every number may be several values.
        #[derive(Debug, Clone, Args)]
        pub struct SweepModelArgs {
            /// TOML configuration file (see `wsmap config`).
            #[arg(long, value_name = "FILE")]
            pub config: Option<PathBuf>,
            $(
                #[arg(
                    long = $flag,
                    value_name = $unit,
                    allow_hyphen_values = true,
                    help = concat!($help, " Several values (`a,b,c`, or `a..=b` with --", $flag,
                        "-num/-step) make it an axis of the design space.")
                )]
                pub $field: Option<String>,
                #[arg(
                    long = concat!($flag, "-num"),
                    value_name = "N",
                    hide_short_help = true,
                    help = concat!("Points in the --", $flag, " range (ends included).")
                )]
                pub $num: Option<usize>,
                #[arg(
                    long = concat!($flag, "-step"),
                    value_name = $unit,
                    allow_negative_numbers = true,
                    hide_short_help = true,
                    help = concat!("Step of the --", $flag, " range.")
                )]
                pub $step: Option<f64>,
            )*
        }

        impl SweepModelArgs {
            /// The configuration file, and each flag given as an axis request (one value
            /// included: the request layer sets it, several make an axis).
            pub fn request(
                &self,
            ) -> (crate::request::ModelRequest, Vec<crate::request::AxisRequest>) {
                let model = crate::request::ModelRequest {
                    config: self.config.clone().map(crate::request::ConfigSource::File),
                    ..Default::default()
                };
                let mut axes = Vec::new();
                $(
                    if self.$field.is_some() || self.$num.is_some() || self.$step.is_some() {
                        axes.push(crate::request::AxisRequest {
                            param: crate::model::param::Param::$param,
                            values: self.$field.clone().map(crate::model::config::ValuesSpec::Text),
                            num: self.$num,
                            step: self.$step,
                        });
                    }
                )*
                (model, axes)
            }
        }
    };
}

sweep_model_args! {
    BaseRadius: base_radius, base_radius_num, base_radius_step, "base-radius", "m",
        "Base circle radius R, m [default 0.3].";
    PlatformRadius: platform_radius, platform_radius_num, platform_radius_step,
        "platform-radius", "m",
        "Platform radius r, m [default 0.1].";
    RodLength: rod_length, rod_length_num, rod_length_step, "rod-length", "m",
        "Guide rod length S, m [default 0.4].";
    Mass: mass, mass_num, mass_step, "mass", "kg", "Platform mass m, kg [default 0.6].";
    Gravity: gravity, gravity_num, gravity_step, "gravity", "m/s²",
        "Gravitational acceleration g, m/s² [default 9.81].";
    SwingLimitDeg: swing_limit, swing_limit_num, swing_limit_step, "swing-limit", "deg",
        "Leg swing limit from the z axis, degrees [default 45].";
    CompressionLimit: compression_limit, compression_limit_num, compression_limit_step,
        "compression-limit", "fraction",
        "Largest spring compression, fraction of L_s [default 0.5].";
    Accel: accel, accel_num, accel_step, "accel", "A",
        "Acceleration magnitude required in every direction: `5g` or m/s²; \
            `3g,5g` or `1g..=5g` sweep it [default 5g].";
    Fmin: fmin, fmin_num, fmin_step, "fmin", "N", "Least group tension f_min, N [default 10].";
    Fmax: fmax, fmax_num, fmax_step, "fmax", "N", "Largest group tension f_max, N [default: none].";
    AnchorScale: anchor_scale, anchor_scale_num, anchor_scale_step, "anchor-scale", "factor",
        "A mechanism file's anchors scaled about the base centre [default 1].";
    AnchorScaleXy: anchor_scale_xy, anchor_scale_xy_num, anchor_scale_xy_step,
        "anchor-scale-xy", "factor",
        "A mechanism file's anchors scaled in x and y only [default 1].";
    AnchorScaleZ: anchor_scale_z, anchor_scale_z_num, anchor_scale_z_step,
        "anchor-scale-z", "factor",
        "A mechanism file's anchors scaled in z only [default 1].";
}

/// `--backend`'s values, with the help `wsmap --help` shows for each.
impl clap::ValueEnum for BackendChoice {
    fn value_variants<'a>() -> &'a [Self] {
        &[BackendChoice::Auto, BackendChoice::Gpu, BackendChoice::Cpu]
    }
    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        use clap::builder::PossibleValue as V;
        Some(match self {
            BackendChoice::Auto => V::new("auto").help(
                "The GPU when an adapter and device can \
                be had, else the CPU (says which on stderr)",
            ),
            BackendChoice::Gpu => V::new("gpu").help(
                "wgpu compute shaders (f32); fails when no \
                adapter or device can be had",
            ),
            BackendChoice::Cpu => V::new("cpu").help(
                "The f64 reference on all cores (rayon); \
                never touches wgpu",
            ),
        })
    }
}

/// `--method`'s values.
impl clap::ValueEnum for Method {
    fn value_variants<'a>() -> &'a [Self] {
        &[Method::Auto, Method::Lines, Method::Brute]
    }
    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        use clap::builder::PossibleValue as V;
        Some(match self {
            Method::Auto => V::new("auto").help("`lines` on the CPU backend, `brute` on the GPU"),
            Method::Lines => V::new("lines").help(
                "From the per-position lines in k: cost flat in the number of k \
                    values (f64, host)",
            ),
            Method::Brute => {
                V::new("brute").help("Every (k, L_s) pair evaluated and reduced on the backend")
            }
        })
    }
}

impl MapArgs {
    pub fn request(&self) -> crate::request::MapRequest {
        crate::request::MapRequest {
            model: self.model.request(),
            k: self.model.k,
            ls: self.model.ls,
            dirs: self.dirs.request(),
            grid: self.grid,
            slice_res: self.slice_res,
            bbox: self.bbox.clone(),
            output: self.output.clone(),
            mesh: self.mesh.clone(),
            views: self.views,
            orientation: self.orientation.clone(),
            orientations: self.orientations.clone(),
            tilt: self.tilt,
            run: self.run.options(),
        }
    }
    pub fn plan(&self) -> Result<crate::map::MapPlan> {
        self.request().plan()
    }
}

impl SweepArgs {
    pub fn request(&self) -> crate::request::SweepRequest {
        let (model, axes) = self.model.request();
        crate::request::SweepRequest {
            model,
            axes,
            dirs: self.dirs.request(),
            k: self.k.clone(),
            k_num: self.k_num,
            k_step: self.k_step,
            ls: self.ls.clone(),
            ls_num: self.ls_num,
            ls_step: self.ls_step,
            task: self.task.clone(),
            grid: self.grid,
            min_height: self.min_height,
            refine: self.refine,
            method: self.method,
            shard_index: self.shard_index,
            shard_count: self.shard_count,
            merge: self.merge.clone(),
            allow_mixed: self.allow_mixed,
            output: self.output.clone(),
            run: self.run.options(),
        }
    }
    /// Flags, then the config file's `[sweep]` table, then defaults.
    pub fn plan(&self) -> Result<crate::sweep::SweepRun> {
        self.request().plan()
    }
}

impl MergeArgs {
    pub fn plan(&self) -> crate::sweep::merge::MergePlan {
        crate::sweep::merge::MergePlan {
            dirs: self.dirs.clone(),
            output: self.output.clone(),
            expect: None,
            allow_mixed: self.allow_mixed,
            run: self.run.options(),
        }
    }
}

impl TrajArgs {
    pub fn request(&self) -> crate::request::TrajRequest {
        crate::request::TrajRequest {
            model: self.model.request(),
            k: self.model.k,
            ls: self.model.ls,
            path: self.path.clone(),
            timing: crate::traj::Timing {
                duration: self.duration,
                vmax: self.vmax,
                amax: self.amax,
            },
            dt: self.dt,
            fd_dt: self.fd_dt,
            leg_mass: self.leg_mass,
            output: self.output.clone(),
            run: self.run.options(),
        }
    }
    pub fn plan(&self) -> Result<crate::traj::TrajPlan> {
        self.request().plan()
    }
}

impl PaperArgs {
    pub fn plan(&self) -> Result<crate::paper::PaperPlan> {
        crate::paper::PaperPlan::new(
            self.grid,
            self.sweep_k_num,
            self.sweep_ls_num,
            self.output.clone(),
            self.run.options(),
        )
    }
}

impl BenchArgs {
    pub fn plan(&self) -> Result<crate::bench::BenchPlan> {
        crate::request::BenchRequest {
            model: self.model.request(),
            k: self.model.k,
            ls: self.model.ls,
            candidates: self.candidates,
            grid: self.grid,
            dirs: self.dirs,
            repeat: self.repeat,
            run: self.run.options(),
        }
        .plan()
    }
}

impl EvalArgs {
    pub fn plan(&self) -> Result<crate::eval::EvalPlan> {
        crate::request::EvalRequest {
            model: self.model.request(),
            k: self.model.k,
            ls: self.model.ls,
            dirs: self.dirs.request(),
            points: self.points.clone(),
            output: self.output.clone(),
            orientation: self.orientation.clone(),
            run: self.run.options(),
        }
        .plan()
    }
}

impl RunArgs {
    /// The flags as the library takes them.
    pub fn options(&self) -> RunOptions {
        RunOptions {
            backend: self.backend,
            quiet: self.quiet,
            json: self.json,
            force: self.force,
        }
    }
}

/// Output and run-control flags shared by every command.
#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// Compute backend.
    #[arg(long, value_enum, default_value_t = BackendChoice::Auto)]
    pub backend: BackendChoice,
    /// No progress or informational output on stderr (warnings and errors still print).
    #[arg(long)]
    pub quiet: bool,
    /// Print a machine-readable summary (JSON) on stdout.
    #[arg(long)]
    pub json: bool,
    /// Overwrite existing output files.
    #[arg(long)]
    pub force: bool,
}

/// Acceleration direction set flags.
#[derive(Debug, Clone, Args)]
pub struct DirArgs {
    /// Directions for the tension bounds: `exact` (every direction, closed form) or a number N
    /// of Fibonacci-sphere samples.
    #[arg(long, value_name = "N|exact", default_value = "exact")]
    pub dirs: String,
    /// CSV file (header x,y,z) of acceleration directions to use instead (normalised on read).
    #[arg(long, value_name = "FILE", conflicts_with = "dirs")]
    pub dirs_file: Option<PathBuf>,
}

impl DirArgs {
    pub fn request(&self) -> crate::request::DirectionsRequest {
        use crate::request::DirectionsRequest as D;
        match &self.dirs_file {
            Some(f) => D::File(f.clone()),
            None => D::Text(self.dirs.clone()),
        }
    }
}

/// `wsmap eval`.
#[derive(Debug, Clone, Args)]
pub struct EvalArgs {
    /// Positions: CSV with header x,y,z (m, z down); `-` reads standard input.
    #[arg(long, value_name = "FILE")]
    pub points: PathBuf,
    /// Output CSV file (default, or `-`: standard output).
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// A rigid platform's orientation at every position, roll,pitch,yaw in degrees
    /// (R = Rz(yaw)·Ry(pitch)·Rx(roll)) [default 0,0,0; or the file's roll,pitch,yaw columns].
    #[arg(long, value_name = "R,P,Y", allow_hyphen_values = true)]
    pub orientation: Option<String>,
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub dirs: DirArgs,
    #[command(flatten)]
    pub run: RunArgs,
}

/// `wsmap [map]`: one design's workspace on a dense 3-D grid.
#[derive(Debug, Clone, Args)]
pub struct MapArgs {
    /// Grid points per axis of the 3-D grid over the reachable workspace's bounding box.
    #[arg(long, default_value_t = 128)]
    pub grid: usize,
    /// Samples per axis of each slice image.
    #[arg(long, default_value_t = 200)]
    pub slice_res: usize,
    /// The grid's box, m [default: the reachable box; for a general cable robot, the anchors'
    /// bounding box].
    #[arg(
        long = "box",
        value_name = "X0,X1,Y0,Y1,Z0,Z1",
        allow_hyphen_values = true
    )]
    pub bbox: Option<String>,
    /// Output folder [default: outputs/k<k>_ls<L_s>].
    #[arg(short, long, value_name = "DIR")]
    pub output: Option<PathBuf>,
    /// Boundary meshes of the reachable and feasible workspaces: stl | ply | glb | none
    /// (`reachable.stl`, `feasible.stl`; metres, z down).
    #[arg(long, value_name = "FORMAT", default_value = "stl")]
    pub mesh: String,
    /// Orbiting 3-D views about the vertical axis besides `view_3d.png` (`view_3d_000.png` …).
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub views: usize,
    /// A rigid platform's orientation at every grid point, roll,pitch,yaw in degrees (the
    /// constant-orientation workspace) [default 0,0,0].
    #[arg(long, value_name = "R,P,Y", allow_hyphen_values = true)]
    pub orientation: Option<String>,
    /// The total-orientation workspace over a CSV of roll,pitch,yaw rows (degrees): feasible
    /// where every orientation is, accel_max the least.
    #[arg(long, value_name = "FILE")]
    pub orientations: Option<PathBuf>,
    /// The total-orientation workspace over tilts up to DEG: 0, DEG/2 and DEG about eight
    /// horizontal axes 45° apart, from --orientation.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub tilt: Option<f64>,
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub dirs: DirArgs,
    #[command(flatten)]
    pub run: RunArgs,
}

/// `wsmap sweep`.
#[derive(Debug, Clone, Args)]
pub struct SweepArgs {
    /// Stiffness candidates, N/m: `a..=b` (with --k-num or --k-step), `a,b,c` or one value
    /// [default 200..=6000, 96 points].
    #[arg(long, value_name = "SPEC")]
    pub k: Option<String>,
    /// Points in the k range (ends included).
    #[arg(long, value_name = "N")]
    pub k_num: Option<usize>,
    /// Step of the k range, N/m.
    #[arg(long, value_name = "N/m")]
    pub k_step: Option<f64>,
    /// Free-length candidates, m (as --k) [default 0.3..=1.5, 64 points].
    #[arg(long, value_name = "SPEC")]
    pub ls: Option<String>,
    /// Points in the L_s range (ends included).
    #[arg(long, value_name = "N")]
    pub ls_num: Option<usize>,
    /// Step of the L_s range, m.
    #[arg(long, value_name = "m")]
    pub ls_step: Option<f64>,
    /// Task workspace: inscribed | inscribed:h=H | cylinder:r=R,top=T,bottom=B | path:paper |
    /// points:FILE [default inscribed].
    #[arg(long, value_name = "TASK")]
    pub task: Option<String>,
    /// Task grid points per axis (x and y from −r to r, z from top to bottom) [default 24].
    #[arg(long, value_name = "N")]
    pub grid: Option<usize>,
    /// Least task height for the design rule, m [default 0.25, the paper's].
    #[arg(long, value_name = "m")]
    pub min_height: Option<f64>,
    /// Refine the optimum on a finer local grid (9 × 9, one step either side).
    #[arg(long)]
    pub refine: bool,
    /// How rows are computed: `lines` (from the per-position lines in k, cost flat in the
    /// number of k values, f64), `brute` (every pair on the backend), `auto` (lines on the CPU
    /// backend, brute on the GPU).
    #[arg(long, value_enum, default_value_t = Method::Auto)]
    pub method: Method,
    /// Run only shard I of N (default from SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT, or
    /// JOB_COMPLETION_INDEX with --shard-count); writes shard-IIII-of-NNNN.json.
    #[arg(long, value_name = "I")]
    pub shard_index: Option<usize>,
    #[arg(long, value_name = "N")]
    pub shard_count: Option<usize>,
    /// Merge this sweep's shards (in -o DIR) into OUT instead of running: the merge of
    /// exactly the sweep these flags define (its fingerprint); shards of any other sweep in
    /// the folder are refused. The cluster's merge job: the array's own command line + this.
    #[arg(long, value_name = "OUT")]
    pub merge: Option<PathBuf>,
    /// With --merge: merge shards computed on different backends or by different methods.
    #[arg(long, requires = "merge")]
    pub allow_mixed: bool,
    /// Output folder [default outputs/sweep; outputs/sweep_<n>cables for a general robot].
    #[arg(short, long, value_name = "DIR")]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub model: SweepModelArgs,
    #[command(flatten)]
    pub dirs: DirArgs,
    #[command(flatten)]
    pub run: RunArgs,
}

/// `wsmap merge`.
#[derive(Debug, Clone, Args)]
pub struct MergeArgs {
    /// Folders holding shard-*.json files of one sweep.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Merge shards computed on different backends (f32 GPU, f64 CPU) or by different methods
    /// (lines, brute); without it such a mix is refused.
    #[arg(long)]
    pub allow_mixed: bool,
    /// Output folder [default: DIR/merged for the first DIR].
    #[arg(short, long, value_name = "DIR")]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub run: RunArgs,
}

/// `wsmap traj`.
#[derive(Debug, Clone, Args)]
pub struct TrajArgs {
    /// paper (eq. 44) | door (Table 2, quintic segments) | FILE.csv (samples t,x,y,z) |
    /// waypoints:FILE.csv (x,y,z joined by quintic segments; with a t column, at those times).
    /// --backend chooses where the workspace slices behind the path are evaluated; the
    /// dynamics always run in f64 on the CPU.
    #[arg(long, default_value = "paper")]
    pub path: String,
    /// Total duration of a waypoint path, s [default 2], shared in proportion to segment length.
    #[arg(long, value_name = "s")]
    pub duration: Option<f64>,
    /// Speed limit that times each waypoint segment (with --amax), m/s.
    #[arg(long, value_name = "m/s")]
    pub vmax: Option<f64>,
    /// Acceleration limit that times each waypoint segment (with --vmax), m/s².
    #[arg(long, value_name = "m/s²")]
    pub amax: Option<f64>,
    /// Sample step of traj.csv, s.
    #[arg(long, default_value_t = 1e-3)]
    pub dt: f64,
    /// Largest RK4 step of the forward-dynamics check, s.
    #[arg(long, default_value_t = 1e-4)]
    pub fd_dt: f64,
    /// Leg parameter m_r of eq. (42), kg (see README: the printed m + m_r/l mixes units).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub leg_mass: f64,
    /// Output folder [default outputs/traj_<path>].
    #[arg(short, long, value_name = "DIR")]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub run: RunArgs,
}

/// `wsmap paper`.
#[derive(Debug, Clone, Args)]
pub struct PaperArgs {
    /// Task and map grid points per axis.
    #[arg(long, default_value_t = 32)]
    pub grid: usize,
    /// Stiffness values of the sweeps (200..=6000 N/m; 59 gives a 100 N/m step).
    #[arg(long, default_value_t = 59)]
    pub sweep_k_num: usize,
    /// Free-length values of the sweeps (0.3..=1.5 m; 61 gives a 0.02 m step).
    #[arg(long, default_value_t = 61)]
    pub sweep_ls_num: usize,
    /// Output folder [default outputs/paper].
    #[arg(short, long, value_name = "DIR")]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub run: RunArgs,
}
