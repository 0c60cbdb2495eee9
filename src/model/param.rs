//! The numeric parameters of a configuration that a sweep may vary (`sweep::space`): their
//! names in the file and on the command line, their units, and how each sets a [`Config`].

use super::{Accel, Config};
use serde::{Deserialize, Serialize};

/// A parameter that can be a sweep axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Param {
    BaseRadius,
    PlatformRadius,
    RodLength,
    Mass,
    Gravity,
    SwingLimitDeg,
    CompressionLimit,
    Accel,
    Fmin,
    Fmax,
    AnchorScale,
    AnchorScaleXy,
    AnchorScaleZ,
}

/// Whether more of a parameter makes a design better or worse, as a Pareto objective (or
/// neither: it describes the robot's world, not a choice with a price).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Objective {
    /// Less is better (a heavier, larger or longer robot costs more).
    Cost,
    /// More is better (a larger required acceleration is a stronger guarantee).
    Benefit,
    /// Not an objective (gravity, the tension limits, the leg's limits).
    Neither,
}

impl Param {
    /// Every parameter, in the order of the columns and of the axes.
    pub const ALL: [Param; 13] = [
        Param::BaseRadius,
        Param::PlatformRadius,
        Param::RodLength,
        Param::Mass,
        Param::Gravity,
        Param::SwingLimitDeg,
        Param::CompressionLimit,
        Param::Accel,
        Param::Fmin,
        Param::Fmax,
        Param::AnchorScale,
        Param::AnchorScaleXy,
        Param::AnchorScaleZ,
    ];

    /// The name in the configuration file, `sweep.csv`'s column and `summary.json`.
    pub fn name(self) -> &'static str {
        match self {
            Param::BaseRadius => "base_radius",
            Param::PlatformRadius => "platform_radius",
            Param::RodLength => "rod_length",
            Param::Mass => "mass",
            Param::Gravity => "gravity",
            Param::SwingLimitDeg => "swing_limit_deg",
            Param::CompressionLimit => "compression_limit",
            Param::Accel => "accel",
            Param::Fmin => "fmin",
            Param::Fmax => "fmax",
            Param::AnchorScale => "anchor_scale",
            Param::AnchorScaleXy => "anchor_scale_xy",
            Param::AnchorScaleZ => "anchor_scale_z",
        }
    }

    /// The command-line flag (without `--`; `-num`/`-step` follow it).
    pub fn flag(self) -> &'static str {
        match self {
            Param::BaseRadius => "base-radius",
            Param::PlatformRadius => "platform-radius",
            Param::RodLength => "rod-length",
            Param::Mass => "mass",
            Param::Gravity => "gravity",
            Param::SwingLimitDeg => "swing-limit",
            Param::CompressionLimit => "compression-limit",
            Param::Accel => "accel",
            Param::Fmin => "fmin",
            Param::Fmax => "fmax",
            Param::AnchorScale => "anchor-scale",
            Param::AnchorScaleXy => "anchor-scale-xy",
            Param::AnchorScaleZ => "anchor-scale-z",
        }
    }

    /// The unit of the values (as `sweep.csv` holds them).
    pub fn unit(self) -> &'static str {
        match self {
            Param::BaseRadius | Param::PlatformRadius | Param::RodLength => "m",
            Param::Mass => "kg",
            Param::Gravity | Param::Accel => "m/s²",
            Param::SwingLimitDeg => "deg",
            Param::CompressionLimit => "fraction of L_s",
            Param::Fmin | Param::Fmax => "N",
            Param::AnchorScale | Param::AnchorScaleXy | Param::AnchorScaleZ => "1",
        }
    }

    /// The parameter whose config name or flag is `name`.
    pub fn named(name: &str) -> Option<Param> {
        Param::ALL
            .into_iter()
            .find(|p| p.name() == name || p.flag() == name)
    }

    pub fn objective(self) -> Objective {
        match self {
            Param::BaseRadius
            | Param::PlatformRadius
            | Param::RodLength
            | Param::Mass
            | Param::AnchorScale
            | Param::AnchorScaleXy
            | Param::AnchorScaleZ => Objective::Cost,
            Param::Accel => Objective::Benefit,
            _ => Objective::Neither,
        }
    }

    /// Whether 0 is a value the parameter may take (f_min, the required acceleration, g and
    /// the rod length); the others must be > 0.
    pub fn allows_zero(self) -> bool {
        matches!(
            self,
            Param::Fmin | Param::Accel | Param::Gravity | Param::RodLength | Param::PlatformRadius
        )
    }

    /// Whether the parameter means something for `cfg`'s robot: the anchor scales need cable
    /// entries, the base and platform radii the built-in three groups. A varied parameter that
    /// cannot apply is refused; `Ok(Some(note))` is one that applies but changes no result
    /// (the platform radius: said, not silently swept).
    pub fn applies_to(self, cfg: &Config) -> std::result::Result<Option<String>, String> {
        let file = !cfg.cables.cables.is_empty();
        match self {
            Param::AnchorScale | Param::AnchorScaleXy | Param::AnchorScaleZ if !file => Err(
                "scales the anchors of [[mechanism.cable]] entries; the built-in robot's winch \
                    points follow --base-radius"
                    .into(),
            ),
            Param::BaseRadius | Param::PlatformRadius if file => Err(
                "this robot's cables are given by their anchors (mechanism.cable) and meet at \
                    the platform centre, so it changes nothing; scale the anchors with \
                    --anchor-scale"
                    .into(),
            ),
            Param::PlatformRadius => Ok(Some(
                "--platform-radius: the platform radius r changes no tension or flag (each \
                    group's two cables act along its virtual cable, docs/MODEL.md §1), so its \
                    geometries repeat one another's rows"
                    .into(),
            )),
            _ => Ok(None),
        }
    }

    /// `cfg` with this parameter set to `v` (SI units; an anchor scale multiplies the
    /// anchors about the base centre, the square anchors placed again).
    pub fn apply(self, cfg: &mut Config, v: f64) {
        let m = &mut cfg.mechanism;
        let r = &mut cfg.requirements;
        match self {
            Param::BaseRadius => m.base_radius = v,
            Param::PlatformRadius => m.platform_radius = v,
            Param::RodLength => m.rod_length = v,
            Param::Mass => m.mass = v,
            Param::Gravity => m.gravity = v,
            Param::SwingLimitDeg => m.swing_limit_deg = v,
            Param::CompressionLimit => m.compression_limit = v,
            Param::Accel => r.accel = Accel::from_value(v),
            Param::Fmin => r.fmin = v,
            Param::Fmax => r.fmax = Some(v),
            Param::AnchorScale | Param::AnchorScaleXy | Param::AnchorScaleZ => {
                let axes: &[usize] = match self {
                    Param::AnchorScale => &[0, 1, 2],
                    Param::AnchorScaleXy => &[0, 1],
                    _ => &[2],
                };
                for c in &mut cfg.cables.cables {
                    for &k in axes {
                        c.anchor[k] *= v;
                    }
                }
                cfg.mechanism = cfg.cables.place(cfg.mechanism);
            }
        }
    }
}
