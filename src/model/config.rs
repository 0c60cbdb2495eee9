//! The TOML configuration file (`--config FILE`) and its validation.
//!
//! A file may set any subset of the fields; the rest keep the defaults. Flags given on the
//! command line override the file. [`Config::validate`] runs before any work starts and names
//! the offending parameter.

use super::param::Param;
use super::{Analysis, Design, Mechanism, Requirements};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Everything that defines one computation: the robot, the spring and the requirements.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawConfig", into = "RawConfig")]
pub struct Config {
    pub mechanism: Mechanism,
    /// The cables of a general translational cable robot (`[[mechanism.cable]]` entries) and
    /// whether it has the spring leg; empty: the seed robot (three groups and the leg).
    pub cables: Cables,
    pub design: Design,
    pub requirements: Requirements,
    /// Candidate ranges and task of `wsmap sweep` (flags override).
    pub sweep: SweepFile,
}

/// One cable of a general robot: its anchor, m (base frame, z down), and where it holds the
/// platform. Without `attach` (or with `attach = [0, 0, 0]` on every cable) the cable runs
/// from the platform centre to the anchor (all cable lines meet at the centre: pure
/// translation); with attachment points the platform is a rigid body with six degrees of
/// freedom (docs/MODEL.md §11).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cable {
    #[serde(deserialize_with = "three_numbers")]
    pub anchor: [f64; 3],
    /// The cable's point on the platform b_i, platform frame, m.
    #[serde(
        default,
        deserialize_with = "three_numbers_some",
        skip_serializing_if = "Option::is_none"
    )]
    pub attach: Option<[f64; 3]>,
}

impl Cable {
    /// A cable to `anchor` from the platform centre.
    pub fn to(anchor: [f64; 3]) -> Cable {
        Cable {
            anchor,
            attach: None,
        }
    }

    /// The attachment point b_i, m ([0, 0, 0] when not given).
    pub fn attach_point(&self) -> [f64; 3] {
        self.attach.unwrap_or([0.0; 3])
    }
}

/// `[x, y, z]`: exactly three numbers (a fourth is refused, never dropped).
fn three_numbers<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<[f64; 3], D::Error> {
    let v: Vec<f64> = Deserialize::deserialize(d)?;
    <[f64; 3]>::try_from(v.as_slice()).map_err(|_| {
        serde::de::Error::custom(format!(
            "{v:?}: a point is [x, y, z], three numbers in m, not {}",
            v.len()
        ))
    })
}

fn three_numbers_some<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Option<[f64; 3]>, D::Error> {
    three_numbers(d).map(Some)
}

/// `inertia = [Ixx, Iyy, Izz]` (principal moments) or a 3×3 table, kg·m².
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum InertiaSpec {
    Principal([f64; 3]),
    Table([[f64; 3]; 3]),
}

impl InertiaSpec {
    /// The 3×3 inertia matrix about the centre of mass, platform frame, kg·m².
    pub fn matrix(&self) -> [[f64; 3]; 3] {
        match *self {
            InertiaSpec::Principal([a, b, c]) => [[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]],
            InertiaSpec::Table(m) => m,
        }
    }
}

fn inertia_spec<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Option<InertiaSpec>, D::Error> {
    let v = toml::Value::deserialize(d)?;
    let numbers = |v: &toml::Value| -> Option<Vec<f64>> {
        v.as_array()?
            .iter()
            .map(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)))
            .collect()
    };
    let err = || {
        serde::de::Error::custom(format!(
            "inertia = {v}: write [Ixx, Iyy, Izz] (principal moments about the centre of \
                mass, kg·m²) or a 3×3 table [[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]]"
        ))
    };
    if let Some(p) = numbers(&v) {
        return <[f64; 3]>::try_from(p.as_slice())
            .map(|p| Some(InertiaSpec::Principal(p)))
            .map_err(|_| err());
    }
    let rows: Vec<Vec<f64>> = v
        .as_array()
        .ok_or_else(err)?
        .iter()
        .map(|r| numbers(r).ok_or_else(err))
        .collect::<std::result::Result<_, _>>()?;
    let rows: Vec<[f64; 3]> = rows
        .iter()
        .map(|r| <[f64; 3]>::try_from(r.as_slice()).map_err(|_| err()))
        .collect::<std::result::Result<_, _>>()?;
    <[[f64; 3]; 3]>::try_from(rows.as_slice())
        .map(|t| Some(InertiaSpec::Table(t)))
        .map_err(|_| err())
}

/// `[[mechanism.cable]]`, `leg`, and a rigid platform's `inertia` and `com` of the
/// `[mechanism]` table.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Cables {
    pub cables: Vec<Cable>,
    /// `leg = true|false`; unset: true without cable entries, false with them.
    pub leg: Option<bool>,
    /// A rigid platform's inertia about its centre of mass (platform frame), kg·m².
    pub inertia: Option<InertiaSpec>,
    /// A rigid platform's centre of mass (platform frame), m; unset: the platform origin.
    pub com: Option<[f64; 3]>,
}

impl Cables {
    /// The analysis of this robot: [`Analysis::Square`] for the built-in three groups (no
    /// cable entries) and for three cable entries with the leg, else [`Analysis::Zonotope`].
    pub fn analysis(&self) -> Analysis {
        match (self.cables.len(), self.has_leg()) {
            (0 | 3, true) => Analysis::Square,
            _ => Analysis::Zonotope,
        }
    }

    /// Whether the tensions are unique and the closed form applies ([`Analysis::Square`]).
    pub fn is_square(&self) -> bool {
        self.analysis() == Analysis::Square
    }

    /// The three anchors of a square robot given as cable entries (what
    /// [`Mechanism::anchors`] holds); `None` for the built-in groups and for other robots.
    pub fn square_anchors(&self) -> Option<[[f64; 3]; 3]> {
        match self.cables.as_slice() {
            [a, b, c] if self.has_leg() => Some([a.anchor, b.anchor, c.anchor]),
            _ => None,
        }
    }

    /// `mechanism` with this robot's square anchors in it ([`Mechanism::anchors`]): every
    /// [`Config`] is built through here, so the two cannot disagree.
    pub fn place(&self, mechanism: Mechanism) -> Mechanism {
        Mechanism {
            anchors: self.square_anchors(),
            ..mechanism
        }
    }

    /// Whether the spring leg is there.
    pub fn has_leg(&self) -> bool {
        self.leg.unwrap_or(self.cables.is_empty())
    }

    /// Whether the platform is a rigid body with six degrees of freedom: some cable holds it
    /// away from its origin (`attach` not [0, 0, 0]). Otherwise every cable line meets at the
    /// centre and the platform only translates, whatever `attach = [0, 0, 0]` says.
    pub fn is_spatial(&self) -> bool {
        self.cables
            .iter()
            .any(|c| c.attach_point().iter().any(|&v| v != 0.0))
    }

    /// Refuses `what` (an orientation, given for a pose or a path) unless the platform is
    /// rigid ([`Cables::is_spatial`]): a platform that only translates has no orientation.
    pub fn require_spatial(&self, what: &str) -> Result<()> {
        if self.is_spatial() {
            return Ok(());
        }
        Err(Error::input(format!(
            "{what}: this robot's platform only translates (no cable has an attach point), so \
                it has no orientation; orientations apply to a rigid platform (docs/MODEL.md §11)"
        )))
    }

    /// The rigid platform of a spatial robot ([`Cables::is_spatial`]): attachment points,
    /// inertia about the centre of mass (zero when not given) and the centre of mass.
    pub fn rigid(&self) -> Option<crate::physics::spatial::Rigid> {
        self.is_spatial().then(|| crate::physics::spatial::Rigid {
            attach: self
                .cables
                .iter()
                .map(|c| crate::vec3::Vec3::from(c.attach_point()))
                .collect(),
            inertia: nalgebra::Matrix3::from(self.inertia.map_or([[0.0; 3]; 3], |i| i.matrix()))
                .transpose(),
            com: crate::vec3::Vec3::from(self.com.unwrap_or([0.0; 3])),
        })
    }

    /// Refuses a rigid platform without its inertia where `command` needs its dynamics
    /// (Newton–Euler turns it: the inertia is not optional there).
    pub fn require_inertia(&self, command: &str) -> Result<()> {
        if !self.is_spatial() || self.inertia.is_some() {
            return Ok(());
        }
        Err(Error::input(format!(
            "mechanism.inertia: {command} moves this rigid platform by Newton–Euler, which needs \
                its inertia: give inertia = [Ixx, Iyy, Izz] (kg·m², about the centre of mass) \
                or a 3×3 table in [mechanism]"
        )))
    }
}

/// The `[mechanism]` table as written: the seed parameters, and the cables and the leg.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
struct RawMechanism {
    #[serde(flatten)]
    base: Mechanism,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    cable: Vec<Cable>,
    #[serde(skip_serializing_if = "Option::is_none")]
    leg: Option<bool>,
    #[serde(
        default,
        deserialize_with = "inertia_spec",
        skip_serializing_if = "Option::is_none"
    )]
    inertia: Option<InertiaSpec>,
    #[serde(
        default,
        deserialize_with = "three_numbers_some",
        skip_serializing_if = "Option::is_none"
    )]
    com: Option<[f64; 3]>,
    /// Keys neither the seed parameters nor `cable`/`leg` claim (a typo): refused when read.
    #[serde(flatten, skip_serializing)]
    unknown: std::collections::BTreeMap<String, serde::de::IgnoredAny>,
}

/// The file's form of [`Config`] (serde reads and writes this, then converts).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct RawConfig {
    mechanism: RawMechanism,
    design: Design,
    requirements: Requirements,
    #[serde(skip_serializing_if = "SweepFile::is_empty")]
    sweep: SweepFile,
}

impl TryFrom<RawConfig> for Config {
    type Error = String;

    fn try_from(r: RawConfig) -> std::result::Result<Config, String> {
        if let Some(key) = r.mechanism.unknown.keys().next() {
            return Err(format!(
                "unknown field `{key}` in [mechanism], expected one of the mechanism parameters \
                    (`wsmap config` lists them), `cable`, `leg`, `inertia` or `com`"
            ));
        }
        r.sweep.check_axes()?;
        let cables = Cables {
            cables: r.mechanism.cable,
            leg: r.mechanism.leg,
            inertia: r.mechanism.inertia,
            com: r.mechanism.com,
        };
        Ok(Config {
            mechanism: cables.place(r.mechanism.base),
            cables,
            design: r.design,
            requirements: r.requirements,
            sweep: r.sweep,
        })
    }
}

impl From<Config> for RawConfig {
    fn from(c: Config) -> RawConfig {
        RawConfig {
            mechanism: RawMechanism {
                base: c.mechanism,
                cable: c.cables.cables,
                leg: c.cables.leg,
                inertia: c.cables.inertia,
                com: c.cables.com,
                unknown: Default::default(),
            },
            design: c.design,
            requirements: c.requirements,
            sweep: c.sweep,
        }
    }
}

/// A list of values as written in TOML: `"200..=6000"`, `"800,1000"`, `1300`, `[800, 1000]`
/// or a list of texts (`["3g", "5g"]`, read as the comma list `"3g,5g"`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ValuesSpec {
    Number(f64),
    List(Vec<f64>),
    Texts(Vec<String>),
    Text(String),
}

impl ValuesSpec {
    /// A list of texts as the one comma list it stands for; the other forms as they are.
    pub fn joined(&self) -> ValuesSpec {
        match self {
            ValuesSpec::Texts(v) => ValuesSpec::Text(v.join(",")),
            other => other.clone(),
        }
    }
}

/// The `[sweep]` table of the configuration file. Beside k and L_s, any parameter of
/// [`Param`] may be given several values (`base_radius = "0.26,0.31,0.36"`, with
/// `base_radius_num` or `base_radius_step` for a range): the sweep's design-space axes. Other
/// keys are refused when read ([`SweepFile::check_axes`]).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SweepFile {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k: Option<ValuesSpec>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k_num: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k_step: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ls: Option<ValuesSpec>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ls_num: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ls_step: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub task: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grid: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_height: Option<f64>,
    /// The design-space axes as written: `NAME`, `NAME_num`, `NAME_step` by key.
    #[serde(flatten)]
    pub axes: std::collections::BTreeMap<String, ValuesSpec>,
}

impl SweepFile {
    pub fn is_empty(&self) -> bool {
        *self == SweepFile::default()
    }

    /// Every axis key names a parameter (with `_num` a whole number, with `_step` a number).
    fn check_axes(&self) -> std::result::Result<(), String> {
        for (key, v) in &self.axes {
            let (base, suffix) = match (key.strip_suffix("_num"), key.strip_suffix("_step")) {
                (Some(b), _) => (b, "num"),
                (_, Some(b)) => (b, "step"),
                _ => (key.as_str(), ""),
            };
            if Param::named(base).is_none_or(|p| p.name() != base) {
                let names: Vec<&str> = Param::ALL.iter().map(|p| p.name()).collect();
                return Err(format!(
                    "unknown field `{key}` in [sweep], expected k, ls (with _num or _step), \
                        task, grid, min_height, or a parameter to sweep: {} (with _num or \
                        _step)",
                    names.join(", ")
                ));
            }
            let whole = |x: f64| x >= 0.0 && x.fract() == 0.0 && x <= 1e9;
            match (suffix, v) {
                ("num", ValuesSpec::Number(x)) if whole(*x) => {}
                ("num", _) => return Err(format!("[sweep] {key}: a whole number of values")),
                ("step", ValuesSpec::Number(_)) => {}
                ("step", _) => return Err(format!("[sweep] {key}: a number")),
                _ => {}
            }
        }
        Ok(())
    }

    /// What the file gives for `param`'s axis: its values, count and step.
    pub fn axis(&self, param: Param) -> (Option<ValuesSpec>, Option<usize>, Option<f64>) {
        let get = |suffix: &str| self.axes.get(&format!("{}{suffix}", param.name()));
        let number = |v: Option<&ValuesSpec>| match v {
            Some(ValuesSpec::Number(x)) => Some(*x),
            _ => None,
        };
        (
            get("").cloned(),
            number(get("_num")).map(|x| x as usize),
            number(get("_step")),
        )
    }
}

impl Config {
    /// Reads a TOML file; unknown keys are errors (a typo must not be silently ignored).
    pub fn from_file(path: &Path) -> Result<Config> {
        // A configuration is a few kB: read at most 16 MiB (not /dev/zero to the end).
        const MAX_CONFIG_BYTES: u64 = 16 << 20;
        let mut text = String::new();
        use std::io::Read;
        std::fs::File::open(path)
            .and_then(|f| f.take(MAX_CONFIG_BYTES + 1).read_to_string(&mut text))
            .map_err(|e| Error::io(path, e))?;
        if text.len() as u64 > MAX_CONFIG_BYTES {
            return Err(Error::input(format!(
                "{}: more than {} MiB: not a wsmap configuration",
                path.display(),
                MAX_CONFIG_BYTES >> 20
            )));
        }
        Config::from_toml(&text).map_err(|msg| Error::input(format!("{}: {msg}", path.display())))
    }

    /// Parses TOML text; the error is a one-line message.
    pub fn from_toml(text: &str) -> std::result::Result<Config, String> {
        let c: Config = toml::from_str(text).map_err(|e| {
            let m = e.message().replace('\n', " ");
            // serde's words for a value none of ValuesSpec's forms reads, said for a user,
            // with the line it stands on.
            let m = m.replace(
                "data did not match any variant of untagged enum ValuesSpec",
                "values are a number, a text (\"200..=6000\", \"800,1000\", \"3g,5g\"), a list \
                    of numbers ([0.4, 0.8]) or a list of texts ([\"3g\", \"5g\"]), not a mix",
            );
            match e.span() {
                Some(span) => format!("line {}: {m}", text[..span.start].lines().count().max(1)),
                None => m,
            }
        })?;
        // `cable = []` lists no cables: it would silently be the three-group robot.
        let raw: toml::Value = toml::from_str(text).map_err(|e| e.message().to_string())?;
        let empty = raw
            .get("mechanism")
            .and_then(|m| m.get("cable"))
            .and_then(|c| c.as_array())
            .is_some_and(|a| a.is_empty());
        if empty {
            return Err(
                "mechanism.cable = []: no cables; give [[mechanism.cable]] entries, or \
                leave the key out for the three-group robot"
                    .into(),
            );
        }
        Ok(c)
    }

    /// Checks every parameter for physical sense; the error names the parameter.
    pub fn validate(&self) -> Result<()> {
        let m = &self.mechanism;
        positive("mechanism.base_radius (R, m)", m.base_radius)?;
        non_negative("mechanism.platform_radius (r, m)", m.platform_radius)?;
        positive("mechanism.mass (m, kg)", m.mass)?;
        non_negative("mechanism.rod_length (S, m)", m.rod_length)?;
        non_negative("mechanism.gravity (g, m/s²)", m.gravity)?;
        positive("mechanism.swing_limit_deg (degrees)", m.swing_limit_deg)?;
        if m.swing_limit_deg >= 90.0 {
            return Err(bad(
                "mechanism.swing_limit_deg (degrees)",
                m.swing_limit_deg,
                "must be < 90",
            ));
        }
        positive(
            "mechanism.compression_limit (fraction of L_s)",
            m.compression_limit,
        )?;
        if m.compression_limit >= 1.0 {
            return Err(bad(
                "mechanism.compression_limit (fraction of L_s)",
                m.compression_limit,
                "must be < 1",
            ));
        }
        validate_design(&self.design)?;
        self.validate_cables()?;
        let r = &self.requirements;
        non_negative("accel (m/s²)", r.accel.value)?;
        finite("accel (m/s²)", r.accel.value)?;
        if r.fmin < 0.0 {
            return Err(bad(
                "fmin (N)",
                r.fmin,
                "must be ≥ 0: a cable can only pull",
            ));
        }
        finite("fmin (N)", r.fmin)?;
        if let Some(fmax) = r.fmax {
            finite("fmax (N)", fmax)?;
            if fmax <= r.fmin {
                return Err(bad(
                    "fmax (N)",
                    fmax,
                    &format!("must be > fmin = {}", r.fmin),
                ));
            }
        }
        Ok(())
    }
}

impl Config {
    /// Refuses a robot that is not [`Analysis::Square`] where a caller reached the closed
    /// form's pipeline with it (the commands route by [`Cables::analysis`] first).
    pub fn require_square(&self, command: &str) -> Result<()> {
        if self.cables.is_square() {
            return Ok(());
        }
        Err(Error::input(format!(
            "mechanism.cable: {command} is the closed form of three cables and the leg; this \
                robot ({} cables{}) is analysed by hyperplane shifting (its command's zonotope \
                pipeline)",
            self.cables.cables.len(),
            if self.cables.has_leg() {
                ", with the leg"
            } else {
                ", no leg"
            }
        )))
    }

    /// The anchors' bounding box (lo, hi), m (infinite bounds without cable entries).
    pub fn anchor_bounds(&self) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for c in &self.cables.cables {
            for k in 0..3 {
                lo[k] = lo[k].min(c.anchor[k]);
                hi[k] = hi[k].max(c.anchor[k]);
            }
        }
        (lo, hi)
    }

    /// The anchors of the cable entries, m.
    pub fn anchors(&self) -> Vec<crate::vec3::Vec3> {
        self.cables
            .cables
            .iter()
            .map(|c| crate::vec3::Vec3::from(c.anchor))
            .collect()
    }

    /// The cable entries: none (the seed robot), or at least three finite, distinct anchors
    /// (whether they span space depends on the pose: a coplanar pose is reported singular).
    fn validate_cables(&self) -> Result<()> {
        let c = &self.cables.cables;
        if self.mechanism.anchors != self.cables.square_anchors() {
            return Err(Error::input(
                "internal: mechanism.anchors out of step with the cable entries (build the \
                    mechanism with Cables::place)",
            ));
        }
        if c.is_empty() {
            if self.cables.leg == Some(false) {
                return Err(Error::input(
                    "mechanism.leg = false needs [[mechanism.cable]] entries: the seed robot's \
                        three groups hang on the leg",
                ));
            }
            return Ok(());
        }
        if c.len() < 3 {
            return Err(Error::input(format!(
                "mechanism.cable: {} cable(s); a translational cable robot needs at least 3",
                c.len()
            )));
        }
        let spatial = self.cables.is_spatial();
        for (i, a) in c.iter().enumerate() {
            for v in a.anchor {
                finite(&format!("mechanism.cable[{i}].anchor (m)"), v)?;
            }
            for v in a.attach_point() {
                finite(&format!("mechanism.cable[{i}].attach (m)"), v)?;
            }
            let same = |b: &Cable| b.anchor == a.anchor && (!spatial || b.attach == a.attach);
            if let Some(j) = c[..i].iter().position(same) {
                return Err(Error::input(format!(
                    "mechanism.cable[{i}]: anchor {:?}{}: the same as mechanism.cable[{j}]'s",
                    a.anchor,
                    if spatial { " and attach point" } else { "" }
                )));
            }
        }
        if spatial {
            self.validate_rigid()
        } else if self.cables.inertia.is_some() || self.cables.com.is_some() {
            Err(Error::input(
                "mechanism.inertia/com: every cable meets the platform at its origin (no \
                    cable has an attach point), so the platform only translates and its \
                    inertia changes nothing; give the cables' `attach = [x, y, z]` for a rigid \
                    platform",
            ))
        } else if self.requirements.angular_accel > 0.0 {
            Err(Error::input(
                "--angular-accel (requirements.angular_accel): this platform only translates \
                    (no cable has an attach point); angular accelerations apply to a rigid \
                    platform",
            ))
        } else if self.requirements.cable_clearance.is_some() {
            Err(Error::input(
                "--cable-clearance (requirements.cable_clearance): every cable of this robot \
                    meets the others at the platform centre; clearances apply to cables with \
                    attach points",
            ))
        } else {
            Ok(())
        }
    }

    /// A rigid platform: at least six cables, no leg, a symmetric positive-definite inertia
    /// (needed when angular accelerations are required), a finite centre of mass.
    fn validate_rigid(&self) -> Result<()> {
        let n = self.cables.cables.len();
        if n < 6 {
            return Err(Error::input(format!(
                "mechanism.cable: {n} cables with attach points; a rigid platform has six \
                    degrees of freedom and needs at least 6 cables"
            )));
        }
        if self.cables.has_leg() {
            return Err(Error::input(
                "mechanism.leg = true with attach points: the spring leg is modelled for a \
                    translating platform only; set leg = false for a 6-DOF robot",
            ));
        }
        if let Some(c) = self.cables.com {
            for v in c {
                finite("mechanism.com (m)", v)?;
            }
        }
        let r = &self.requirements;
        non_negative("angular_accel (rad/s²)", r.angular_accel)?;
        finite("angular_accel (rad/s²)", r.angular_accel)?;
        if let Some(d) = r.cable_clearance {
            non_negative("cable_clearance (m)", d)?;
            finite("cable_clearance (m)", d)?;
        }
        match self.cables.inertia {
            None if r.angular_accel > 0.0 => Err(Error::input(
                "--angular-accel needs the platform's inertia: give mechanism.inertia = [Ixx, \
                    Iyy, Izz] (kg·m², about the centre of mass)",
            )),
            None => Ok(()),
            Some(spec) => check_inertia(&spec.matrix()),
        }
    }
}

/// An inertia matrix: finite, symmetric (to 1e-9 of its largest entry) and positive definite.
fn check_inertia(m: &[[f64; 3]; 3]) -> Result<()> {
    let name = "mechanism.inertia (kg·m²)";
    for v in m.iter().flatten() {
        finite(name, *v)?;
    }
    let scale = m.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        if (m[i][j] - m[j][i]).abs() > 1e-9 * scale {
            return Err(Error::input(format!(
                "invalid {name}: {m:?} is not symmetric (row {} column {} differs from row {} \
                    column {})",
                i + 1,
                j + 1,
                j + 1,
                i + 1
            )));
        }
    }
    // Sylvester's criterion: every leading minor positive.
    let d1 = m[0][0];
    let d2 = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let d3 = nalgebra::Matrix3::from(*m).determinant();
    if d1 <= 0.0 || d2 <= 0.0 || d3 <= 0.0 {
        return Err(Error::input(format!(
            "invalid {name}: {m:?} is not positive definite (a rigid body's inertia has \
                positive principal moments)"
        )));
    }
    Ok(())
}

/// Checks one design candidate (k > 0, L_s > 0, both finite).
pub fn validate_design(d: &Design) -> Result<()> {
    positive("k (spring stiffness, N/m)", d.k)?;
    positive("ls (spring free length L_s, m)", d.ls)
}

fn bad(name: &str, v: f64, why: &str) -> Error {
    Error::input(format!("invalid {name}: {} ({why})", crate::num::num(v)))
}

/// The largest magnitude any parameter may have, in its SI unit. Far beyond any mechanism
/// (10⁹ kg, N/m, m, N, m/s²), and small enough that the products the equations form (three
/// factors at most, e.g. m·a·|w_i|) stay finite even in the GPU's f32 (≤ 3.4·10³⁸), so no
/// result overflows to ±inf or NaN.
pub const MAGNITUDE_LIMIT: f64 = 1e9;

fn finite(name: &str, v: f64) -> Result<()> {
    if !v.is_finite() {
        Err(bad(name, v, "must be a finite number"))
    } else if v.abs() > MAGNITUDE_LIMIT {
        Err(bad(
            name,
            v,
            "beyond 1e9 in SI units; results would overflow",
        ))
    } else {
        Ok(())
    }
}

fn positive(name: &str, v: f64) -> Result<()> {
    finite(name, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(bad(name, v, "must be > 0"))
    }
}

fn non_negative(name: &str, v: f64) -> Result<()> {
    finite(name, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(bad(name, v, "must be ≥ 0"))
    }
}

/// The full default configuration file with units, printed by `wsmap config`.
pub fn default_toml() -> String {
    let c = Config::default();
    let (m, d, r) = (c.mechanism, c.design, c.requirements);
    format!(
        "# wsmap configuration (defaults: ZHU et al. 2021, Table 1). Frame: origin at the base\n\
         # centre O, x towards winch C1, z pointing down. Every key is optional.\n\
         \n\
         [mechanism]\n\
         base_radius = {:?}        # R: radius of the circle of winch points C_i, m\n\
         platform_radius = {:?}    # r: platform radius (half the spacing of a group's cables), m\n\
         mass = {:?}               # m: platform mass, kg\n\
         rod_length = {:?}         # S: guide rod length of the middle leg, m\n\
         gravity = {:?}           # g: gravitational acceleration along +z (down), m/s^2\n\
         swing_limit_deg = {:?}   # largest angle of the leg from the z axis, degrees\n\
         compression_limit = {:?}  # largest spring compression, fraction of L_s\n\
         \n\
         [design]\n\
         k = {:?}   # spring stiffness, N/m\n\
         ls = {:?}     # spring free length L_s, m\n\
         \n\
         [requirements]\n\
         accel = \"{}\"     # acceleration magnitude in every direction: \"5g\" or a number in m/s^2\n\
         fmin = {:?}    # least group tension f_min, N\n\
         # fmax = 280.0  # largest group tension f_max, N (default: no limit)\n\
         \n\
         # [sweep]              # wsmap sweep (flags override); values: \"a..=b\", \"a,b,c\", a number or a list\n\
         # k = \"200..=6000\"   # spring stiffness candidates, N/m\n\
         # k_num = 96           # points in the k range (or k_step = 50.0, N/m)\n\
         # ls = \"0.3..=1.5\"   # free length candidates, m\n\
         # ls_num = 64          # points in the L_s range (or ls_step = 0.01, m)\n\
         # task = \"inscribed\" # inscribed | inscribed:h=0.25 | cylinder:r=0.2,top=0.8,bottom=0.95 | path:paper | points:FILE\n\
         # grid = 24            # task grid points per axis\n\
         # min_height = 0.25    # least task height for the design rule, m\n",
        m.base_radius,
        m.platform_radius,
        m.mass,
        m.rod_length,
        m.gravity,
        m.swing_limit_deg,
        m.compression_limit,
        d.k,
        d.ls,
        r.accel,
        r.fmin,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_file_parses_back_to_the_defaults() {
        let c = Config::from_toml(&default_toml()).unwrap();
        assert_eq!(c, Config::default());
        c.validate().unwrap();
    }

    #[test]
    fn partial_file_keeps_other_defaults_and_unknown_keys_fail() {
        let c =
            Config::from_toml("[design]\nk = 900.0\n[requirements]\naccel = 20.0\nfmax = 300.0")
                .unwrap();
        assert_eq!(c.design.k, 900.0);
        assert_eq!(c.design.ls, 0.6);
        assert_eq!(c.requirements.accel.value, 20.0);
        assert_eq!(c.requirements.fmax, Some(300.0));
        assert!(Config::from_toml("[design]\nkk = 1.0").is_err());
    }

    #[test]
    fn sweep_table_axes_take_every_form_and_unknown_keys_fail() {
        let c = Config::from_toml(
            "[sweep]\naccel = [\"3g\", \"5g\"]\nmass = \"0.4..=0.8\"\nmass_num = 3\n\
            base_radius = [0.26, 0.36]",
        )
        .unwrap();
        let texts = ValuesSpec::Texts(vec!["3g".into(), "5g".into()]);
        assert_eq!(c.sweep.axis(Param::Accel).0, Some(texts.clone()));
        assert_eq!(texts.joined(), ValuesSpec::Text("3g,5g".into()));
        assert_eq!(c.sweep.axis(Param::Mass).1, Some(3));
        for (bad, needle) in [
            ("[sweep]\nbase_radus = 0.3", "unknown field `base_radus`"),
            ("[sweep]\nmass_num = 2.5", "mass_num"),
            ("[sweep]\nk = [\"800\", 3]", "not a mix"),
        ] {
            let e = Config::from_toml(bad).unwrap_err();
            assert!(e.contains(needle), "{bad}: {e}");
        }
    }

    #[test]
    fn sweep_table_takes_ranges_lists_and_numbers() {
        let c = Config::from_toml(
            "[sweep]\nk = \"200..=6000\"\nk_num = 12\nls = [0.5, \
            0.6]\ntask = \"inscribed:h=0.25\"\ngrid = 16",
        )
        .unwrap();
        assert_eq!(c.sweep.k, Some(ValuesSpec::Text("200..=6000".into())));
        assert_eq!(c.sweep.ls, Some(ValuesSpec::List(vec![0.5, 0.6])));
        assert_eq!((c.sweep.k_num, c.sweep.grid), (Some(12), Some(16)));
        let c = Config::from_toml("[sweep]\nk = 1300").unwrap();
        assert_eq!(c.sweep.k, Some(ValuesSpec::Number(1300.0)));
        assert!(Config::from_toml("[sweep]\nkk = 1").is_err());
    }

    #[test]
    fn validation_names_the_parameter() {
        let mut c = Config::default();
        c.design.k = -5.0;
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains("k (spring stiffness"), "{e}");
        let mut c = Config::default();
        c.design.ls = f64::NAN;
        assert!(c.validate().unwrap_err().to_string().contains("ls"));
        let mut c = Config::default();
        c.requirements.fmax = Some(5.0);
        assert!(c.validate().unwrap_err().to_string().contains("fmax"));
    }
}
