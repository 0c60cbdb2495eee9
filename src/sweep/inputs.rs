//! Everything that defines a sweep's rows, as shards and summaries store it, and its
//! fingerprint: a hash of the *values* of the inputs (the bits of every f64), never their text,
//! so a shard read back always reproduces the fingerprint it was written with.

use super::task::TaskSpec;
use super::SweepPlan;
use crate::error::{Error, Result};
use crate::model::{Config, Mechanism, Requirements};
use crate::physics::{Directions, Vec3};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::path::PathBuf;

/// Everything that defines a sweep's rows, as stored in shards and summaries (fields in
/// alphabetical order, as `summary.json` has always listed them).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepInputs {
    /// The design-space axes (`[{"name": "base_radius", "values": [...]}, …]`, SI units, in
    /// the order of the columns); absent for a (k, L_s) sweep.
    #[serde(default, skip_serializing_if = "super::space::Space::is_empty")]
    pub axes: super::space::Space,
    /// The anchors of a robot given by cable entries (with the leg); absent for the built-in
    /// three-group robot.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cables: Option<Vec<[f64; 3]>>,
    /// `"exact"` or the unit vectors of the direction set.
    pub directions: DirectionsInput,
    pub grid: usize,
    pub k: Vec<f64>,
    pub ls: Vec<f64>,
    pub mechanism: Mechanism,
    pub min_height: f64,
    pub requirements: Requirements,
    /// The `--task` text as given.
    pub task: String,
    /// The positions of a `points:FILE` task (the file itself may be gone at merge time).
    pub task_points: Option<Vec<[f64; 3]>>,
}

/// A direction set as stored: the word `exact` or the vectors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum DirectionsInput {
    Named(String),
    Vectors(Vec<[f64; 3]>),
}

fn triples(v: &[Vec3]) -> Vec<[f64; 3]> {
    v.iter().map(|e| [e.x, e.y, e.z]).collect()
}

fn vectors(v: &[[f64; 3]]) -> Vec<Vec3> {
    v.iter().map(|e| Vec3::new(e[0], e[1], e[2])).collect()
}

impl SweepInputs {
    pub fn of(plan: &SweepPlan) -> SweepInputs {
        SweepInputs {
            axes: plan.space.clone(),
            cables: (!plan.cfg.cables.cables.is_empty())
                .then(|| plan.cfg.cables.cables.iter().map(|c| c.anchor).collect()),
            directions: match &plan.dirs {
                Directions::Exact => DirectionsInput::Named("exact".into()),
                Directions::Sampled(d) => DirectionsInput::Vectors(triples(d)),
            },
            grid: plan.grid,
            k: plan.ks.clone(),
            ls: plan.lss.clone(),
            mechanism: plan.cfg.mechanism,
            min_height: plan.min_height,
            requirements: plan.cfg.requirements,
            task: plan.task_text.clone(),
            task_points: match &plan.task {
                TaskSpec::Points(_, p) => Some(triples(p)),
                _ => None,
            },
        }
    }

    /// The robot's cable entries (with the leg: a sweep designs it), none for the built-in
    /// robot; their [`analysis`](crate::model::config::Cables::analysis) says which rows the
    /// shards hold.
    pub fn cables(&self) -> crate::model::config::Cables {
        match &self.cables {
            Some(a) => crate::model::config::Cables {
                cables: a
                    .iter()
                    .map(|&anchor| crate::model::config::Cable::to(anchor))
                    .collect(),
                leg: Some(true),
                ..Default::default()
            },
            None => Default::default(),
        }
    }

    /// The plan these inputs describe (what `merge` summarises).
    pub fn to_plan(&self) -> Result<SweepPlan> {
        let bad = |k: &str| Error::input(format!("shard inputs: bad `{k}`"));
        let task = match (self.task.strip_prefix("points:"), &self.task_points) {
            (Some(p), Some(pts)) => TaskSpec::Points(PathBuf::from(p), vectors(pts)),
            (Some(_), None) => return Err(bad("task_points")),
            (None, _) => TaskSpec::parse(&self.task)?,
        };
        let dirs = match &self.directions {
            DirectionsInput::Named(s) if s == "exact" => Directions::Exact,
            DirectionsInput::Named(_) => return Err(bad("directions")),
            DirectionsInput::Vectors(v) => Directions::Sampled(vectors(v)),
        };
        let cables = self.cables();
        Ok(SweepPlan {
            cfg: Config {
                mechanism: cables.place(self.mechanism),
                requirements: self.requirements,
                cables,
                ..Default::default()
            },
            dirs,
            ks: self.k.clone(),
            lss: self.ls.clone(),
            task_text: self.task.clone(),
            task,
            grid: self.grid,
            min_height: self.min_height,
            space: self.axes.clone(),
        })
    }

    /// FNV-1a 64 over the inputs' values (f64 bits, integers, strings, structure), as 16 hex
    /// digits. Independent of how any number is written as text.
    pub fn fingerprint(&self) -> String {
        let v = serde_json::to_value(self).expect("sweep inputs are plain data");
        let mut h = Fnv(0xcbf2_9ce4_8422_2325);
        h.value(&v);
        format!("{:016x}", h.0)
    }
}

/// FNV-1a, 64 bit, over bytes and JSON values (the fingerprint; the shards' row checksum).
pub(crate) struct Fnv(pub u64);

impl Fnv {
    pub(crate) fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 ^= u64::from(x);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn tag(&mut self, t: u8, len: usize) {
        self.bytes(&[t]);
        self.bytes(&(len as u64).to_le_bytes());
    }
    fn value(&mut self, v: &Value) {
        match v {
            Value::Null => self.tag(0, 0),
            Value::Bool(b) => self.tag(1, usize::from(*b)),
            Value::Number(n) => {
                if let Some(u) = n.as_u64() {
                    self.tag(2, 8);
                    self.bytes(&u.to_le_bytes());
                } else if let Some(i) = n.as_i64() {
                    self.tag(3, 8);
                    self.bytes(&i.to_le_bytes());
                } else {
                    self.tag(4, 8);
                    let x = n.as_f64().unwrap_or(f64::NAN);
                    self.bytes(&x.to_bits().to_le_bytes());
                }
            }
            Value::String(s) => {
                self.tag(5, s.len());
                self.bytes(s.as_bytes());
            }
            Value::Array(a) => {
                self.tag(6, a.len());
                a.iter().for_each(|x| self.value(x));
            }
            Value::Object(m) => {
                self.tag(7, m.len());
                for (k, x) in m {
                    self.tag(5, k.len());
                    self.bytes(k.as_bytes());
                    self.value(x);
                }
            }
        }
    }
}
