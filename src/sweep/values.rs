//! Candidate value lists: `a..=b` with a number of points or a step, comma lists, single
//! values (flags or the `[sweep]` table of the configuration file).

use crate::error::{Error, Result};
use crate::model::config::ValuesSpec;

/// The decimal places of a number as written (`0.25` → 2, `1e-3` → 3, `1300` → 0); None for
/// what is not a plain decimal number.
fn decimals(text: &str) -> Option<u32> {
    let t = text.trim().trim_start_matches(['+', '-']);
    let (mant, exp) = match t.split_once(['e', 'E']) {
        Some((m, e)) => (m, e.parse::<i32>().ok()?),
        None => (t, 0),
    };
    let frac = mant.split_once('.').map_or(0, |(_, f)| f.len() as i32);
    if !mant.chars().all(|c| c.is_ascii_digit() || c == '.') {
        return None;
    }
    Some((frac - exp).max(0) as u32)
}

/// Where a part of a values axis was given: a flag (`--k`, `--k-num`) or the config file's
/// `[sweep]` table (`k`, `k_num`). Messages name the part as the user wrote it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    Flag,
    File,
}

/// The names of one axis's parts: the values and the count or step beside them.
#[derive(Clone, Copy, Debug)]
pub struct AxisNames<'a> {
    pub what: &'a str,
    pub values: Source,
    pub count: Source,
}

impl AxisNames<'_> {
    /// Every part given by flags.
    pub fn flags(what: &str) -> AxisNames<'_> {
        AxisNames {
            what,
            values: Source::Flag,
            count: Source::Flag,
        }
    }

    /// The part `suffix` ("" for the values, "num", "step") as written: `--k-num`,
    /// `[sweep] k_num`.
    pub fn name(&self, suffix: &str) -> String {
        let source = if suffix.is_empty() {
            self.values
        } else {
            self.count
        };
        match (source, suffix) {
            (Source::Flag, "") => format!("--{}", self.what),
            (Source::Flag, s) => format!("--{}-{s}", self.what),
            (Source::File, "") => format!("[sweep] {}", self.what),
            (Source::File, s) => format!("[sweep] {}_{s}", self.what),
        }
    }

    /// The part with its value: `--k-num 0`, `[sweep] k_num = 0`.
    fn given(&self, suffix: &str, value: impl std::fmt::Display) -> String {
        match self.count {
            Source::Flag => format!("{} {value}", self.name(suffix)),
            Source::File => format!("{} = {value}", self.name(suffix)),
        }
    }
}

/// Expands a value spec. `a..=b` (or `a..b`, the same: both ends are candidates) takes
/// `num` (evenly spaced, ends included) or `step` (a, a + step, … ≤ b), else `default_num`
/// points; a list or a single value takes neither (a count given with one is refused, not
/// ignored). Empty list items, a trailing comma and duplicate values are refused. `what`
/// names the flag in errors.
pub fn expand(
    spec: &ValuesSpec,
    num: Option<usize>,
    step: Option<f64>,
    default_num: usize,
    what: &str,
) -> Result<Vec<f64>> {
    expand_named(spec, num, step, default_num, AxisNames::flags(what))
}

/// [`expand`], the errors naming each part where it was given (`names`).
pub fn expand_named(
    spec: &ValuesSpec,
    num: Option<usize>,
    step: Option<f64>,
    default_num: usize,
    names: AxisNames,
) -> Result<Vec<f64>> {
    expand_checked(spec, num, step, default_num, names, false)
}

/// The values of a design-space axis (`--mass 0.4..=0.8 --mass-num 3`): as [`expand_named`],
/// but a range needs its count or step (there is no default), and with `zero_ok` a value may
/// be 0 (f_min, the required acceleration).
pub fn expand_axis(
    spec: &ValuesSpec,
    num: Option<usize>,
    step: Option<f64>,
    names: AxisNames,
    zero_ok: bool,
) -> Result<Vec<f64>> {
    if let ValuesSpec::Text(t) = spec {
        if t.contains("..") && num.is_none() && step.is_none() {
            return Err(Error::input(format!(
                "{}: range `{t}` needs {} N or {} S",
                names.name(""),
                names.name("num"),
                names.name("step")
            )));
        }
    }
    expand_checked(spec, num, step, 0, names, zero_ok)
}

fn expand_checked(
    spec: &ValuesSpec,
    num: Option<usize>,
    step: Option<f64>,
    default_num: usize,
    names: AxisNames,
    zero_ok: bool,
) -> Result<Vec<f64>> {
    let spec = &spec.joined();
    let (num_name, step_name) = (names.name("num"), names.name("step"));
    let bad = |m: String| Error::input(format!("{}: {m}", names.name("")));
    let parse = |t: &str| -> Result<f64> {
        t.trim()
            .parse::<f64>()
            .map_err(|_| bad(format!("`{t}` is not a number")))
    };
    let values = match spec {
        ValuesSpec::Number(v) => vec![*v],
        ValuesSpec::List(l) => l.clone(),
        ValuesSpec::Texts(_) => unreachable!("joined above"),
        ValuesSpec::Text(t) if t.contains("..") => {
            let (a, b) = t.split_once("..").ok_or_else(|| bad(format!("`{t}`")))?;
            let b = b.strip_prefix('=').unwrap_or(b);
            let (a_text, b_text) = (a.trim(), b.trim());
            if b_text.starts_with('.') {
                return Err(bad(format!(
                    "`{t}`: write a range with two dots, a..=b (e.g. 200..=6000)"
                )));
            }
            let (a, b) = (parse(a)?, parse(b)?);
            if !(a.is_finite() && b.is_finite()) {
                return Err(bad(format!("`{t}`: a range's ends must be finite numbers")));
            }
            if b < a {
                return Err(bad(format!("range `{t}` is empty (end below start)")));
            }
            let num = if num.is_none() && step.is_none() {
                Some(default_num)
            } else {
                num
            };
            match (num, step) {
                (Some(_), Some(_)) => {
                    return Err(bad(format!("give {num_name} or {step_name}, not both")))
                }
                (Some(n), None) => {
                    if n == 0 || (n == 1 && a != b) {
                        return Err(bad(format!(
                            "{}: need at least 2 points for a range",
                            names.given("num", n)
                        )));
                    }
                    if n == 1 {
                        vec![a]
                    } else {
                        // The end is the value typed, not a + (b − a) rounded once more.
                        (0..n)
                            .map(|i| match i {
                                _ if i == n - 1 => b,
                                _ => a + (b - a) * i as f64 / (n - 1) as f64,
                            })
                            .collect()
                    }
                }
                (None, Some(s)) => stepped((a, a_text), (b, b_text), s, &names, &bad)?,
                (None, None) => {
                    return Err(bad(format!(
                        "range `{t}` needs {num_name} N or {step_name} S"
                    )))
                }
            }
        }
        ValuesSpec::Text(t) => {
            if t.split(',').any(|s| s.trim().is_empty()) {
                return Err(bad(format!(
                    "`{t}`: an empty item (two commas, or one at an end)"
                )));
            }
            t.split(',').map(parse).collect::<Result<Vec<_>>>()?
        }
    };
    let is_range = matches!(spec, ValuesSpec::Text(t) if t.contains(".."));
    if !is_range {
        if let Some(n) = num {
            return Err(bad(format!(
                "{} goes with a range a..=b, not with a list or one value",
                names.given("num", n)
            )));
        }
        if let Some(s) = step {
            return Err(bad(format!(
                "{} goes with a range a..=b, not with a list or one value",
                names.given("step", s)
            )));
        }
    }
    if values.is_empty() {
        return Err(bad("no values".into()));
    }
    let least_ok = |v: f64| if zero_ok { v >= 0.0 } else { v > 0.0 };
    if let Some(v) = values.iter().find(|v| !(v.is_finite() && least_ok(**v))) {
        return Err(bad(format!(
            "{} is not a finite value {}",
            crate::io::num(*v),
            if zero_ok { "≥ 0" } else { "> 0" }
        )));
    }
    let limit = crate::model::config::MAGNITUDE_LIMIT;
    if let Some(v) = values.iter().find(|v| **v > limit) {
        return Err(bad(format!(
            "{} is beyond 1e9 in SI units; results would overflow",
            crate::io::num(*v)
        )));
    }
    let mut sorted = values.clone();
    sorted.sort_by(f64::total_cmp);
    if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
        return Err(bad(format!(
            "the value {} appears more than once (each candidate once)",
            crate::io::num(w[0])
        )));
    }
    Ok(values)
}

/// `a..=b` by `step`: a, a + s, … ≤ b, as the decimal values typed (a + i·s rounded to the
/// inputs' decimals: 0.3, 0.4, … 1.5, not 0.6000000000000001), an end within rounding exactly b.
fn stepped(
    (a, a_text): (f64, &str),
    (b, b_text): (f64, &str),
    s: f64,
    names: &AxisNames,
    bad: &dyn Fn(String) -> Error,
) -> Result<Vec<f64>> {
    if s <= 0.0 || !s.is_finite() {
        return Err(bad(format!("{}: must be > 0", names.given("step", s))));
    }
    let n = ((b - a) / s * (1.0 + 1e-12)).floor() as usize + 1;
    if n > 10_000_000 {
        return Err(bad(format!(
            "{}: {n} values is too many",
            names.given("step", s)
        )));
    }
    let places = [a_text, b_text, &crate::io::num(s)]
        .iter()
        .map(|t| decimals(t))
        .try_fold(0u32, |m, d| d.map(|d| m.max(d)));
    Ok((0..n)
        .map(|i| {
            let v = a + s * i as f64;
            let v = match places {
                Some(d) if d <= 15 => {
                    let p = 10f64.powi(d as i32);
                    (v * p).round() / p
                }
                _ => v,
            };
            if (v - b).abs() <= 1e-9 * s {
                b
            } else {
                v.min(b)
            }
        })
        .collect())
}

/// The least and the largest of `v` ((+∞, −∞) when empty): the range of requested values.
pub fn span(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        })
}

/// Whether `v` is evenly spaced (for contour maps), to 1e-9 relative.
pub fn evenly_spaced(v: &[f64]) -> bool {
    if v.len() < 2 {
        return false;
    }
    let d = (v[v.len() - 1] - v[0]) / (v.len() - 1) as f64;
    d > 0.0
        && v.windows(2)
            .all(|w| ((w[1] - w[0]) - d).abs() <= 1e-9 * d.abs().max(1e-300) + 1e-12 * w[1].abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stepped_ranges_give_the_decimals_typed_and_end_on_the_end() {
        let t = |s: &str| ValuesSpec::Text(s.into());
        let v = expand(&t("0.3..=1.5"), None, Some(0.1), 64, "ls").unwrap();
        let typed: Vec<f64> = [
            "0.3", "0.4", "0.5", "0.6", "0.7", "0.8", "0.9", "1", "1.1", "1.2", "1.3", "1.4", "1.5",
        ]
        .iter()
        .map(|s| s.parse().unwrap())
        .collect();
        assert_eq!(v, typed);
        let v = expand(&t("200..=6000"), None, Some(0.25e3), 1, "k").unwrap();
        assert_eq!(v.len(), 24);
        assert_eq!(*v.last().unwrap(), 5950.0);
        // Counts: the last value is the end as typed.
        let v = expand(&t("0.4..=1.2"), Some(7), None, 1, "ls").unwrap();
        assert_eq!(*v.last().unwrap(), 1.2);
        assert_eq!(decimals("1e-3"), Some(3));
        assert_eq!(decimals("2.5E2"), Some(0));
        assert_eq!(decimals("0.125"), Some(3));
        assert_eq!(decimals("inf"), None);
    }

    fn t(s: &str) -> ValuesSpec {
        ValuesSpec::Text(s.into())
    }

    #[test]
    fn ranges_lists_and_errors() {
        assert_eq!(
            expand(&t("200..=6000"), Some(3), None, 96, "k").unwrap(),
            vec![200.0, 3100.0, 6000.0]
        );
        assert_eq!(
            expand(&t("0.3..1.5"), None, Some(0.4), 96, "ls")
                .unwrap()
                .len(),
            4
        );
        assert_eq!(
            expand(&t("800, 1000,1300"), None, None, 96, "k").unwrap(),
            vec![800.0, 1000.0, 1300.0]
        );
        assert_eq!(
            expand(&ValuesSpec::Number(1300.0), None, None, 96, "k").unwrap(),
            vec![1300.0]
        );
        assert!(expand(&t("2..=1"), Some(3), None, 96, "k").is_err());
        assert!(expand(&t("-1,2"), None, None, 96, "k").is_err());
        assert!(expand(&t("1,x"), None, None, 96, "k").is_err());
        // What users mistype: an empty item, a trailing comma, duplicates, a count with a list.
        for (spec, num) in [
            ("1000,,2000", None),
            ("1000,2000,", None),
            ("1000,1000", None),
            ("500..=500", Some(3)),
            ("1000", Some(5)),
            ("1000,1300", Some(2)),
        ] {
            let e = expand(&t(spec), num, None, 96, "k");
            assert!(e.is_err(), "{spec} {num:?}");
        }
        assert_eq!(
            expand(&t("500..=500"), Some(1), None, 96, "k").unwrap(),
            [500.0]
        );
        assert_eq!(expand(&t("1..=2"), None, None, 5, "k").unwrap().len(), 5);
        assert!(evenly_spaced(&[1.0, 2.0, 3.0]) && !evenly_spaced(&[1.0, 2.0, 4.0]));
    }
}
