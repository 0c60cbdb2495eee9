//! The design space of a sweep beyond (k, L_s): mechanism and requirement parameters given
//! several values (`--base-radius 0.26,0.31,0.36`, `--accel 3g,5g`, `--mass 0.4..=0.8
//! --mass-num 3`, or the `[sweep]` table's `base_radius`, …). Each combination of their values
//! is one *geometry*: a configuration of its own, over which the (k, L_s) candidates run as in
//! a two-axis sweep.
//!
//! Order: the axes in [`Param::ALL`]'s order (the order `wsmap sweep --help` lists the flags),
//! the first outermost; within a geometry L_s, then k. Candidate c of the whole sweep is
//! geometry c / (n_ls · n_k), and its place inside that geometry's sweep c % (n_ls · n_k).

use crate::error::{Error, Result};
pub use crate::model::param::{Objective, Param};
use crate::model::Config;
use serde::{Deserialize, Serialize};

/// A geometry's values, by parameter name (`base_radius`, `mass`, `accel` in m/s², …), as
/// summaries list them.
pub type Geometry = std::collections::BTreeMap<String, f64>;

/// One varied parameter and its values (at least two, distinct, finite).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    pub name: Param,
    pub values: Vec<f64>,
}

/// The varied parameters, in [`Param::ALL`]'s order; empty for a (k, L_s) sweep.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Space {
    pub axes: Vec<Axis>,
}

/// The most geometries a sweep may hold (each is a sweep of its own over the task).
pub const MAX_GEOMETRIES: usize = 100_000;

impl Space {
    /// The axes, sorted into [`Param::ALL`]'s order; a parameter given twice is refused.
    pub fn new(mut axes: Vec<Axis>) -> Result<Space> {
        axes.sort_by_key(|a| a.name);
        if let Some(w) = axes.windows(2).find(|w| w[0].name == w[1].name) {
            return Err(Error::input(format!("--{}: given twice", w[0].name.flag())));
        }
        let space = Space { axes };
        let n = space
            .axes
            .iter()
            .try_fold(1usize, |n, a| n.checked_mul(a.values.len()));
        match n {
            Some(n) if n <= MAX_GEOMETRIES => Ok(space),
            _ => Err(Error::input(format!(
                "{}: {} geometries, more than the {MAX_GEOMETRIES} a sweep takes (each is a \
                    sweep over the task of its own); shard the space into several sweeps",
                space.describe(),
                n.map_or("over 2^64".to_string(), |n| n.to_string())
            ))),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.axes.is_empty()
    }

    /// How many geometries (1 without axes).
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// The values of geometry `g`, one per axis (the first axis outermost).
    pub fn point(&self, g: usize) -> Vec<f64> {
        let mut rest = g;
        let mut v = vec![0.0; self.axes.len()];
        for (i, a) in self.axes.iter().enumerate().rev() {
            v[i] = a.values[rest % a.values.len()];
            rest /= a.values.len();
        }
        v
    }

    /// `base` at geometry `g`.
    pub fn config(&self, base: &Config, g: usize) -> Config {
        let mut c = base.clone();
        for (a, v) in self.axes.iter().zip(self.point(g)) {
            a.name.apply(&mut c, v);
        }
        c
    }

    /// The column names before `k,ls` (`base_radius,mass,`), empty without axes.
    pub fn header_prefix(&self) -> String {
        self.axes
            .iter()
            .map(|a| format!("{},", a.name.name()))
            .collect()
    }

    /// Geometry `g`'s values as `sweep.csv` writes them, each followed by a comma.
    pub fn row_prefix(&self, g: usize) -> String {
        self.point(g)
            .iter()
            .map(|v| format!("{},", crate::io::num(*v)))
            .collect()
    }

    /// Geometry `g` by parameter name, as summaries list it (`None` without axes).
    pub fn geometry(&self, g: usize) -> Option<Geometry> {
        (!self.is_empty()).then(|| {
            self.axes
                .iter()
                .zip(self.point(g))
                .map(|(a, v)| (a.name.name().to_string(), v))
                .collect()
        })
    }

    /// `base_radius = 0.26, mass = 0.4` for titles and messages.
    pub fn label(&self, g: usize) -> String {
        self.axes
            .iter()
            .zip(self.point(g))
            .map(|(a, v)| format!("{} = {}", a.name.name(), crate::io::readable(v)))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// What a rule's text adds over a space whose axes change the requirements or the leg
    /// (their values in the text are the base configuration's): empty otherwise.
    pub fn rule_note(&self) -> &'static str {
        let varies = self.axes.iter().any(|a| {
            matches!(
                a.name,
                Param::Accel | Param::Fmin | Param::Fmax | Param::RodLength
            )
        });
        match varies {
            true => {
                " (each geometry judged by its own a, f_min, f_max and leg: sweep.csv's \
                leading columns)"
            }
            false => "",
        }
    }

    /// `--base-radius (3 values) × --mass (2 values)`.
    pub fn describe(&self) -> String {
        self.axes
            .iter()
            .map(|a| format!("--{} ({} values)", a.name.flag(), a.values.len()))
            .collect::<Vec<_>>()
            .join(" × ")
    }

    /// The notes of the axes that apply to `base`'s robot but change nothing (the platform
    /// radius); an axis that cannot apply is an error naming its flag.
    pub fn notes(&self, base: &Config) -> Result<Vec<String>> {
        let mut notes = Vec::new();
        for a in &self.axes {
            let note = a
                .name
                .applies_to(base)
                .map_err(|m| Error::input(format!("--{}: {m}", a.name.flag())))?;
            notes.extend(note);
        }
        Ok(notes)
    }

    /// Checks every geometry before any work: each parameter applies to the robot
    /// ([`notes`](Self::notes), which it returns), and every combination is a valid
    /// configuration (the error names the geometry).
    pub fn check(&self, base: &Config) -> Result<Vec<String>> {
        let notes = self.notes(base)?;
        for g in 0..self.len() {
            self.config(base, g).validate().map_err(|e| {
                Error::input(format!("the sweep's geometry {}: {e}", self.label(g)))
            })?;
        }
        Ok(notes)
    }

    /// A CSV table with the axes' columns first: `header`, then `lines` (each without its
    /// newline), line i after the values of geometry i / `per`; without axes, the table as it
    /// is. Each geometry's values are written once, not once per line.
    pub fn prefixed_csv(
        &self,
        header: &str,
        lines: impl IntoIterator<Item = String>,
        per: usize,
    ) -> String {
        let mut csv = self.header_prefix() + header;
        csv.push('\n');
        let mut prefix = (usize::MAX, String::new());
        for (i, line) in lines.into_iter().enumerate() {
            if !self.is_empty() {
                let g = i / per;
                if prefix.0 != g {
                    prefix = (g, self.row_prefix(g));
                }
                csv.push_str(&prefix.1);
            }
            csv.push_str(&line);
            csv.push('\n');
        }
        csv
    }

    /// [`prefixed_csv`](Self::prefixed_csv) of a whole CSV text (header line first), `per`
    /// lines a geometry.
    pub fn prefixed_text(&self, text: &str, per: usize) -> String {
        let mut lines = text.lines();
        let header = lines.next().unwrap_or_default();
        self.prefixed_csv(header, lines.map(String::from), per)
    }
}
