//! Task workspaces of a sweep (`--task`): the paper's inscribed cylinder (changes with L_s),
//! the same with a fixed height, a fixed cylinder, the eq. (44) path, or points from a file;
//! and the positions a pass over a task evaluates ([`PassPoints`]: one of each pair of mirror
//! images where the robot and the task are symmetric).

use crate::error::{Error, Result};
use crate::model::{Design, Mechanism, Requirements};
use crate::physics::block::{for_each_block, TermsBlock, LANES};
use crate::physics::{Directions, RobotTerms, Vec3};
use crate::workspace::grid::Cylinder;
use crate::workspace::path::{sample, PaperPath};
use crate::workspace::task::{task_cylinder, task_points_mirrored, Halves, TaskLevels};
use std::path::PathBuf;
use std::sync::OnceLock;

/// A parsed `--task` value.
#[derive(Clone, Debug, PartialEq)]
pub enum TaskSpec {
    /// Radius 2H, top at p_min, bottom at p_min + H; H from eq. (11) or fixed.
    Inscribed { height: Option<f64> },
    /// A fixed cylinder (the same for every candidate).
    Cylinder(Cylinder),
    /// The positions of the eq. (44) trajectory, sampled every millisecond.
    PaperPath,
    /// Positions from a CSV file (header x,y,z).
    Points(PathBuf, Vec<Vec3>),
}

fn params(text: &str, keys: &[&str]) -> Result<Vec<f64>> {
    let mut vals = vec![None; keys.len()];
    for kv in text.split(',') {
        let (k, v) = kv
            .split_once('=')
            .ok_or_else(|| Error::input(format!("--task: `{kv}` is not key=value")))?;
        let i = keys.iter().position(|&kk| kk == k.trim()).ok_or_else(|| {
            Error::input(format!(
                "--task: unknown key `{}` (expected {})",
                k.trim(),
                keys.join(", ")
            ))
        })?;
        let x: f64 = v
            .trim()
            .parse()
            .map_err(|_| Error::input(format!("--task: `{v}` is not a number")))?;
        if !x.is_finite() {
            return Err(Error::input(format!(
                "--task: `{v}` is not a finite number"
            )));
        }
        if vals[i].replace(x).is_some() {
            return Err(Error::input(format!(
                "--task: `{}` is given twice",
                k.trim()
            )));
        }
    }
    keys.iter()
        .zip(vals)
        .map(|(k, v)| v.ok_or_else(|| Error::input(format!("--task: missing `{k}=`"))))
        .collect()
}

impl TaskSpec {
    pub fn parse(text: &str) -> Result<TaskSpec> {
        let (kind, rest) = text.split_once(':').unwrap_or((text, ""));
        match kind.trim() {
            "inscribed" if rest.is_empty() => Ok(TaskSpec::Inscribed { height: None }),
            "inscribed" => {
                let h = params(rest, &["h"])?[0];
                if h <= 0.0 {
                    return Err(Error::input(format!(
                        "--task inscribed:h={h}: the height must be \
                        > 0"
                    )));
                }
                Ok(TaskSpec::Inscribed { height: Some(h) })
            }
            "cylinder" => {
                let v = params(rest, &["r", "top", "bottom"])?;
                if v[0] <= 0.0 || v[2] < v[1] {
                    return Err(Error::input(format!(
                        "--task {text}: need r > 0 and bottom ≥ top \
                        (z down)"
                    )));
                }
                Ok(TaskSpec::Cylinder(Cylinder {
                    radius: v[0],
                    top: v[1],
                    bottom: v[2],
                }))
            }
            "path" if rest == "paper" => Ok(TaskSpec::PaperPath),
            "points" if !rest.is_empty() => {
                let p = PathBuf::from(rest);
                let pts = crate::io::points::read_points(&p)?;
                if pts.is_empty() {
                    return Err(Error::input(format!("--task points:{rest}: no positions")));
                }
                Ok(TaskSpec::Points(p, pts))
            }
            _ => Err(Error::input(format!(
                "--task `{text}`: expected inscribed, inscribed:h=H, \
                    cylinder:r=R,top=T,bottom=B, path:paper or points:FILE"
            ))),
        }
    }

    /// Whether the task's positions change with the candidate's L_s.
    pub fn depends_on_ls(&self) -> bool {
        matches!(self, TaskSpec::Inscribed { .. })
    }

    /// The task cylinder for `design` (inscribed / fixed cylinder tasks).
    pub fn cylinder(&self, mech: &Mechanism, design: &Design) -> Option<Cylinder> {
        match self {
            TaskSpec::Inscribed { height: None } => Some(task_cylinder(mech, design)),
            TaskSpec::Inscribed { height: Some(h) } => {
                let top = design.leg_min(mech);
                Some(Cylinder {
                    radius: 2.0 * h,
                    top,
                    bottom: top + h,
                })
            }
            TaskSpec::Cylinder(c) => Some(*c),
            _ => None,
        }
    }

    /// The task's positions for `design`: a cylinder's
    /// [`task_points`](crate::workspace::task::task_points) (its grid, rim and axis at `grid`
    /// levels, with their [`Halves`]), the path's or the file's positions otherwise.
    pub fn poses(&self, mech: &Mechanism, design: &Design, grid: usize) -> TaskPoses {
        match self {
            TaskSpec::PaperPath => {
                TaskPoses::of(sample(&PaperPath, 1e-3).iter().map(|s| s.p).collect())
            }
            TaskSpec::Points(_, p) => TaskPoses::of(p.clone()),
            _ => {
                let c = self.cylinder(mech, design).expect("cylinder task");
                let (levels, mirror) = task_points_mirrored(&c, grid);
                TaskPoses {
                    points: OnceLock::new(),
                    levels: Some(levels),
                    mirror,
                }
            }
        }
    }

    /// The task height for `design`, m, given its generated positions `tp`: the cylinder's
    /// height, or the z extent of the points.
    pub fn height_of(&self, mech: &Mechanism, design: &Design, tp: &TaskPoses) -> f64 {
        match self.cylinder(mech, design) {
            Some(c) => c.bottom - c.top,
            None => {
                let (lo, hi) = tp
                    .points()
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
                        (a.min(q.z), b.max(q.z))
                    });
                hi - lo
            }
        }
    }

    pub fn describe(&self) -> String {
        match self {
            TaskSpec::Inscribed { height: None } => "inscribed cylinder of eq. (11): radius 2H, \
                top z = p_min, bottom z = p_min + H, H solved exactly"
                .into(),
            TaskSpec::Inscribed { height: Some(h) } => format!(
                "inscribed placement with fixed \
                H = {h} m: radius {} m, top z = p_min, bottom z = p_min + H",
                2.0 * h
            ),
            TaskSpec::Cylinder(c) => format!(
                "fixed cylinder r = {} m, top z = {} m, bottom z = \
                {} m",
                c.radius, c.top, c.bottom
            ),
            TaskSpec::PaperPath => "positions of the eq. (44) trajectory, every 1 ms".into(),
            TaskSpec::Points(p, v) => format!("{} positions from {}", v.len(), p.display()),
        }
    }
}

/// Task positions, every one of which counts. A cylinder task's are listed only when a caller
/// needs the list ([`TaskPoses::points`]); the sweep's pass reads one of each pair of images
/// and a few points by index ([`TaskPoses::point`]), so it never lists them.
#[derive(Clone, Debug)]
pub struct TaskPoses {
    points: OnceLock<Vec<Vec3>>,
    /// A cylinder task's points level by level (None: `points` holds them from the start).
    levels: Option<TaskLevels>,
    /// One point of each pair of mirror images (x, ±y, z), to the bit, where the task is its
    /// own image (the cylinder tasks, [`task_points_mirrored`], whose images are checked; set
    /// nowhere else, as [`PassPoints`] trusts it).
    mirror: Option<Halves>,
}

impl TaskPoses {
    /// Positions with no known symmetry.
    pub fn of(points: Vec<Vec3>) -> TaskPoses {
        TaskPoses {
            points: OnceLock::from(points),
            levels: None,
            mirror: None,
        }
    }

    /// Every position, in order (listed at the first call).
    pub fn points(&self) -> &[Vec3] {
        self.points.get_or_init(|| {
            self.levels
                .as_ref()
                .map_or_else(Vec::new, TaskLevels::points)
        })
    }

    /// Position `j`, without listing them all.
    pub fn point(&self, j: usize) -> Vec3 {
        match (self.points.get(), &self.levels) {
            (None, Some(levels)) => levels.point(j),
            _ => self.points()[j],
        }
    }

    pub fn len(&self) -> usize {
        match (self.points.get(), &self.levels) {
            (None, Some(levels)) => levels.len(),
            _ => self.points().len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The positions as a list.
    pub fn into_points(self) -> Vec<Vec3> {
        self.points();
        self.points.into_inner().unwrap_or_default()
    }

    pub fn as_poses(&self) -> crate::backend::Poses<'_> {
        crate::backend::Poses::Points {
            points: self.points(),
            mask: None,
        }
    }
}

/// The positions a pass over a task evaluates and the task points each stands for: every
/// point for itself, or — where the robot and the task are their own mirror image in the plane
/// y = 0 ([`RobotTerms::mirror_symmetric`], [`TaskPoses::mirror`]) — one point of each pair of
/// images (the one of lower index) for both. An image's terms are the point's with groups 2
/// and 3 swapped, bit for bit, so its k interval, its lines in k and its tensions at every k
/// are the point's: the rows count it with the point (ties of value go to the lower index,
/// the point's, as in the brute force), and the curve folds and keeps it by its own index.
/// Half the work on the seed robot's cylinder tasks; tests/design.rs holds the rows and the
/// curve equal to the brute force's bit for bit.
pub enum PassPoints<'a> {
    /// Every point for itself.
    Every(&'a [Vec3]),
    /// One point of each pair of images.
    Halves(&'a Halves),
}

impl<'a> PassPoints<'a> {
    /// The positions of `task` for `robot` with direction set `dirs`: one of each pair of
    /// images where both are symmetric, else every point.
    pub fn of(task: &'a TaskPoses, robot: &RobotTerms, dirs: &Directions) -> PassPoints<'a> {
        match &task.mirror {
            Some(h) if robot.mirror_symmetric(dirs) => PassPoints::Halves(h),
            _ => PassPoints::Every(task.points()),
        }
    }

    /// How many positions the pass evaluates.
    pub fn len(&self) -> usize {
        match self {
            PassPoints::Every(p) => p.len(),
            PassPoints::Halves(h) => h.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Every block of the positions, with its terms and k intervals at free length `ls`
    /// ([`for_each_block`]): `f(task indices, their images' indices, block)`. The halves'
    /// positions are listed a block at a time ([`Halves::fill`]), never all at once.
    pub fn for_each_block(
        &self,
        robot: &RobotTerms,
        dirs: &Directions,
        consts: (&Mechanism, f64, &Requirements),
        mut f: impl FnMut(&[u32], &[u32], &TermsBlock),
    ) {
        // Each block's task indices and its images' (the block's own, beside its positions).
        let mut ids = ([0u32; LANES], [0u32; LANES]);
        for_each_block(
            robot,
            dirs,
            consts,
            (self.len(), &mut ids),
            |(at, twin), first, out| {
                let (at, twin) = (&mut at[..out.len()], &mut twin[..out.len()]);
                match self {
                    PassPoints::Every(p) => {
                        out.copy_from_slice(&p[first..first + out.len()]);
                        for (j, (a, t)) in at.iter_mut().zip(twin).enumerate() {
                            (*a, *t) = ((first + j) as u32, (first + j) as u32);
                        }
                    }
                    PassPoints::Halves(h) => h.fill(first, out, at, twin),
                }
            },
            |(at, twin), _, b| f(&at[..b.len()], &twin[..b.len()], b),
        );
    }
}
