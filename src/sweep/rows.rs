//! The rows of a sweep, one per candidate (k, L_s), as `sweep.csv` writes them, and the paper's
//! rule over them: the three-group robot's [`Row`] (tensions) and a general robot's
//! [`GeneralRow`] (capability). Every other part of the sweep reads them; they read nothing of
//! it.

use crate::backend::CandidateReduction;
use crate::io::num;
use crate::model::{Design, Requirements};
use crate::num::NumCache;
use crate::physics::Vec3;
use serde::{Deserialize, Serialize};

/// The exact header of `sweep.csv` (users' scripts depend on its first eight columns).
pub const SWEEP_HEADER: &str = "k,ls,task_height,t_min,t_max,accel_min,task_reachable,feasible,n_points,n_reachable,n_feasible,t_min_x,t_min_y,t_min_z,t_max_x,t_max_y,t_max_z,accel_min_x,accel_min_y,accel_min_z";

/// One candidate's result over the task workspace.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub k: f64,
    pub ls: f64,
    pub task_height: f64,
    pub t_min: f64,
    pub t_max: f64,
    pub accel_min: f64,
    /// Every task point is reachable.
    pub task_reachable: bool,
    /// task_reachable, t_min ≥ f_min and (no f_max or t_max ≤ f_max).
    pub feasible: bool,
    pub n_points: u64,
    pub n_reachable: u64,
    pub n_feasible: u64,
    /// Where t_min, t_max and accel_min occur (NaN when the task has no usable point).
    pub at: [Vec3; 3],
}

impl Row {
    pub fn new(
        d: &Design,
        task_height: f64,
        r: &CandidateReduction,
        req: &Requirements,
        at: [Vec3; 3],
    ) -> Row {
        let task_reachable = r.all_reachable();
        Row {
            k: d.k,
            ls: d.ls,
            task_height,
            t_min: r.t_min,
            t_max: r.t_max,
            accel_min: r.accel_min,
            task_reachable,
            feasible: task_reachable
                && r.t_min >= req.fmin
                && req.fmax.is_none_or(|f| r.t_max <= f),
            n_points: r.n_masked,
            n_reachable: r.n_reachable,
            n_feasible: r.n_feasible,
            at,
        }
    }

    /// No task point has defined tensions (every one singular): t_min, t_max, accel_min and
    /// where they occur are the reductions' identities (+inf, −inf, +inf, NaN), written empty.
    pub fn no_usable_point(&self) -> bool {
        self.t_min == f64::INFINITY && self.t_max == f64::NEG_INFINITY
    }

    /// The CSV line (no newline), numbers in shortest round-trip form; the extremes and their
    /// positions empty where no task point has defined tensions ([`Row::no_usable_point`]).
    pub fn to_csv(&self) -> String {
        let mut line = String::with_capacity(320);
        self.push_csv(&mut line, &mut crate::num::push_num);
        line
    }

    /// The CSV lines of `rows` ([`Row::to_csv`] each), their numbers through one [`NumCache`]
    /// (most of them recur from row to row).
    pub fn csv_lines(rows: &[Row]) -> impl Iterator<Item = String> + '_ {
        let mut cache = NumCache::new();
        rows.iter().map(move |r| {
            let mut line = String::with_capacity(320);
            r.push_csv(&mut line, &mut |out: &mut String, v: f64| {
                cache.push(out, v)
            });
            line
        })
    }

    /// [`Row::to_csv`] onto `line`, each number written by `num` (push_num's text).
    fn push_csv(&self, line: &mut String, num: &mut dyn FnMut(&mut String, f64)) {
        use std::fmt::Write;
        let none = self.no_usable_point();
        for v in [self.k, self.ls, self.task_height] {
            num(line, v);
            line.push(',');
        }
        let mut x = |v: f64, line: &mut String| {
            if !none {
                num(line, v);
            }
            line.push(',');
        };
        for v in [self.t_min, self.t_max, self.accel_min] {
            x(v, line);
        }
        let flags = [self.task_reachable, self.feasible].map(u64::from);
        for n in flags
            .into_iter()
            .chain([self.n_points, self.n_reachable, self.n_feasible])
        {
            let _ = write!(line, "{n},");
        }
        for p in &self.at {
            for v in [p.x, p.y, p.z] {
                x(v, line);
            }
        }
        line.pop();
    }

    /// Parses a line written by [`Row::to_csv`] (exact: shortest round-trip numbers; a row
    /// without a usable point has all its extremes and positions empty, or none).
    pub fn from_csv(line: &str) -> Option<Row> {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 20 {
            return None;
        }
        let extremes = [3, 4, 5].into_iter().chain(11..20);
        let none = extremes.clone().all(|i| f[i].is_empty());
        if !none && extremes.clone().any(|i| f[i].is_empty()) {
            return None;
        }
        let x = |i: usize| f[i].parse::<f64>().ok();
        let e = |i: usize, identity: f64| if none { Some(identity) } else { x(i) };
        let u = |i: usize| f[i].parse::<u64>().ok();
        let b = |i: usize| match f[i] {
            "1" => Some(true),
            "0" => Some(false),
            _ => None,
        };
        let nan = f64::NAN;
        let v = |i: usize| Some(Vec3::new(e(i, nan)?, e(i + 1, nan)?, e(i + 2, nan)?));
        Some(Row {
            k: x(0)?,
            ls: x(1)?,
            task_height: x(2)?,
            t_min: e(3, f64::INFINITY)?,
            t_max: e(4, f64::NEG_INFINITY)?,
            accel_min: e(5, f64::INFINITY)?,
            task_reachable: b(6)?,
            feasible: b(7)?,
            n_points: u(8)?,
            n_reachable: u(9)?,
            n_feasible: u(10)?,
            at: [v(11)?, v(14)?, v(17)?],
        })
    }
}

/// The paper's rule: among feasible candidates with task height ≥ `min_height`, the least
/// T_max (the first in candidate order on ties).
pub fn optimum(rows: &[Row], min_height: f64) -> Option<usize> {
    rows.iter()
        .enumerate()
        .filter(|(_, r)| r.feasible && r.task_height >= min_height)
        .min_by(|a, b| a.1.t_max.total_cmp(&b.1.t_max).then(a.0.cmp(&b.0)))
        .map(|(i, _)| i)
}

/// Feasible candidates not dominated in (least T_max, largest task height), by height.
pub fn pareto(rows: &[Row]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..rows.len()).filter(|&i| rows[i].feasible).collect();
    idx.sort_by(|&a, &b| {
        rows[b]
            .task_height
            .total_cmp(&rows[a].task_height)
            .then(rows[a].t_max.total_cmp(&rows[b].t_max))
            .then(a.cmp(&b))
    });
    let mut front = Vec::new();
    let mut best = f64::INFINITY;
    for i in idx {
        if rows[i].t_max < best {
            best = rows[i].t_max;
            front.push(i);
        }
    }
    front
}

/// The Pareto front of a sweep over a design space: feasible candidates not dominated in
/// (least T_max, largest task height) and in the varied parameters that are objectives (less
/// of a cost — mass, radii, lengths, anchor scales —, more of a benefit — the required
/// acceleration; `per` candidates a geometry). Without such axes, [`pareto`]. A candidate off
/// its own geometry's 2-D front is dominated there, so only those fronts are compared.
pub fn pareto_over_space(rows: &[Row], space: &super::space::Space, per: usize) -> Vec<usize> {
    use super::space::Objective;
    let objectives: Vec<(usize, Objective)> = (space.axes.iter().enumerate())
        .map(|(i, a)| (i, a.name.objective()))
        .filter(|(_, o)| *o != Objective::Neither)
        .collect();
    if objectives.is_empty() {
        return pareto(rows);
    }
    // Each candidate's objectives, all to be minimised.
    let key = |i: usize| -> Vec<f64> {
        let p = space.point(i / per);
        let mut k = vec![rows[i].t_max, -rows[i].task_height];
        k.extend(objectives.iter().map(|&(a, o)| match o {
            Objective::Benefit => -p[a],
            _ => p[a],
        }));
        k
    };
    let mut fronts: Vec<usize> = Vec::new();
    for g in 0..space.len() {
        let local = pareto(&rows[g * per..(g + 1) * per]);
        fronts.extend(local.into_iter().map(|i| g * per + i));
    }
    // In lexicographic order of the keys every dominator of a candidate comes before it, and
    // a dominated dominator's own dominator dominates too: checking each candidate against
    // the front accepted so far is exact, at a cost of candidates × front size.
    let mut keyed: Vec<(Vec<f64>, usize)> = fronts.iter().map(|&i| (key(i), i)).collect();
    keyed.sort_by(|a, b| {
        (a.0.iter().zip(&b.0))
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(a.1.cmp(&b.1))
    });
    let dominates = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x <= y) && a != b;
    let mut kept: Vec<(Vec<f64>, usize)> = Vec::new();
    for (k, i) in keyed {
        if !kept.iter().any(|(f, _)| dominates(f, &k)) {
            kept.push((k, i));
        }
    }
    let mut front: Vec<usize> = kept.into_iter().map(|(_, i)| i).collect();
    // As the 2-D front lists it: by height, then T_max.
    front.sort_by(|&a, &b| {
        rows[b]
            .task_height
            .total_cmp(&rows[a].task_height)
            .then(rows[a].t_max.total_cmp(&rows[b].t_max))
            .then(a.cmp(&b))
    });
    front
}

/// The exact header of a general robot's `sweep.csv`.
pub const GENERAL_SWEEP_HEADER: &str = "k,ls,task_height,accel_min,spring_force_max,n_points,n_reachable,n_feasible,feasible,accel_min_x,accel_min_y,accel_min_z";

/// One candidate over the task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GeneralRow {
    pub k: f64,
    pub ls: f64,
    pub task_height: f64,
    /// The least capability over the task's non-singular points, m/s² (NaN: none).
    pub accel_min: f64,
    /// The leg's largest push over the task, k (L_s + S − |p|) at the task's nearest point, N:
    /// the cables must hold it, so it sets their load (the rule's measure).
    pub spring_force_max: f64,
    pub n_points: usize,
    pub n_reachable: usize,
    pub n_feasible: usize,
    /// Every task point feasible.
    pub feasible: bool,
    pub accel_min_at: [f64; 3],
}

impl GeneralRow {
    /// Parses a line written by [`GeneralRow::to_csv`] (exact: shortest round-trip numbers).
    pub fn from_csv(line: &str) -> Option<GeneralRow> {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 12 {
            return None;
        }
        // Empty: no task point with defined tensions (accel_min and its position together).
        let none = [3, 9, 10, 11].iter().all(|&i| f[i].is_empty());
        let x = |i: usize| match f[i] {
            "" if none => Some(f64::NAN),
            t => t.parse::<f64>().ok().filter(|v| !v.is_nan()),
        };
        let u = |i: usize| f[i].parse::<usize>().ok();
        Some(GeneralRow {
            k: x(0)?,
            ls: x(1)?,
            task_height: x(2)?,
            accel_min: x(3)?,
            spring_force_max: x(4)?,
            n_points: u(5)?,
            n_reachable: u(6)?,
            n_feasible: u(7)?,
            feasible: match f[8] {
                "1" => true,
                "0" => false,
                _ => return None,
            },
            accel_min_at: [x(9)?, x(10)?, x(11)?],
        })
    }

    /// The `sweep.csv` line (no newline), numbers in shortest round-trip form; accel_min and
    /// its position empty where no task point has defined tensions (NaN).
    pub fn to_csv(&self) -> String {
        let x = |v: f64| if v.is_nan() { String::new() } else { num(v) };
        let mut f = vec![
            num(self.k),
            num(self.ls),
            num(self.task_height),
            x(self.accel_min),
            num(self.spring_force_max),
            self.n_points.to_string(),
            self.n_reachable.to_string(),
            self.n_feasible.to_string(),
            u8::from(self.feasible).to_string(),
        ];
        f.extend(self.accel_min_at.iter().map(|&v| x(v)));
        f.join(",")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::num::num;

    /// The line field by field as written before it was built in one string (each number's
    /// `num`, the flags 0/1, the counts, the positions), and back by `from_csv`: a row with
    /// every kind of number, and one without a usable point (extremes and positions empty).
    #[test]
    fn a_csv_line_is_its_fields_joined_and_reads_back() {
        let row = Row {
            k: 1300.0,
            ls: 0.4000000000000001,
            task_height: 2.5e-12,
            t_min: -83.38611234567891,
            t_max: f64::INFINITY,
            accel_min: 1e300,
            task_reachable: true,
            feasible: false,
            n_points: 54321,
            n_reachable: 0,
            n_feasible: u64::MAX,
            at: [
                Vec3::new(-0.4174, 0.0, 0.9087),
                Vec3::new(f64::NAN, -0.0, 1e-7),
                Vec3::new(1.0, 2.0, 3.0),
            ],
        };
        let none = Row {
            t_min: f64::INFINITY,
            t_max: f64::NEG_INFINITY,
            accel_min: f64::INFINITY,
            at: [Vec3::repeat(f64::NAN); 3],
            ..row.clone()
        };
        for (r, empty) in [(&row, false), (&none, true)] {
            let x = |v: f64| if empty { String::new() } else { num(v) };
            let mut fields = vec![num(r.k), num(r.ls), num(r.task_height)];
            fields.extend([x(r.t_min), x(r.t_max), x(r.accel_min)]);
            fields
                .extend([u8::from(r.task_reachable), u8::from(r.feasible)].map(|b| b.to_string()));
            fields.extend([r.n_points, r.n_reachable, r.n_feasible].map(|n| n.to_string()));
            fields.extend(r.at.iter().flat_map(|p| [x(p.x), x(p.y), x(p.z)]));
            let line = r.to_csv();
            assert_eq!(line, fields.join(","));
            assert_eq!(line.split(',').count(), SWEEP_HEADER.split(',').count());
            let back = Row::from_csv(&line).expect("reads back");
            assert_eq!(back.to_csv(), line);
        }
    }
}
