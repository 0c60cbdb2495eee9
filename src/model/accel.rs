//! Acceleration magnitudes given as `5g` (multiples of standard gravity) or a number in m/s².

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::str::FromStr;

/// Standard gravity used to read `Ng` acceleration values, m/s².
///
/// The paper's requirement "a = 5g" is read with its own g = 9.81 m/s² (Table 1), so `5g`
/// means 49.05 m/s² whatever `mechanism.gravity` is set to.
pub const G_STANDARD: f64 = 9.81;

/// An acceleration magnitude, m/s², remembering how it was written for display.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Accel {
    /// Magnitude, m/s².
    pub value: f64,
    /// `Some(n)` when written as `n g`.
    pub in_g: Option<f64>,
}

impl Accel {
    /// `n` times [`G_STANDARD`].
    pub fn from_g(n: f64) -> Self {
        Accel {
            value: n * G_STANDARD,
            in_g: Some(n),
        }
    }

    /// A magnitude in m/s².
    pub fn from_mps2(value: f64) -> Self {
        Accel { value, in_g: None }
    }

    /// A magnitude in m/s², shown as `n g` where it is exactly what `n g` reads as (n with at
    /// most 6 decimals): a sweep axis's values, which are stored in m/s², keep the `3g` they
    /// were typed as in titles, and read back from a shard the same.
    pub fn from_value(value: f64) -> Self {
        let n = (value / G_STANDARD * 1e6).round() / 1e6;
        match Accel::from_g(n) {
            a if a.value == value => a,
            _ => Accel::from_mps2(value),
        }
    }
}

impl fmt::Display for Accel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.in_g {
            Some(n) => write!(f, "{n}g"),
            None => write!(f, "{}", self.value),
        }
    }
}

impl FromStr for Accel {
    type Err = String;

    /// Parses `5g`, `5 g`, `2.5G` or a plain number in m/s² (`49.05`); the value must be a
    /// finite number ≥ 0.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim();
        let (num, in_g) = match t.strip_suffix(['g', 'G']) {
            Some(n) => (n.trim_end(), true),
            // The unit as --help writes it (m/s²), or typed without the superscript.
            None => (
                ["m/s²", "m/s^2", "m/s2"]
                    .iter()
                    .find_map(|u| t.strip_suffix(u))
                    .unwrap_or(t)
                    .trim_end(),
                false,
            ),
        };
        let n: f64 = num.parse().map_err(|_| {
            format!("`{s}` is not an acceleration (write e.g. `5g` or `49.05` in m/s²)")
        })?;
        if !n.is_finite() || n < 0.0 {
            return Err(format!(
                "`{s}` is not an acceleration magnitude (must be finite and ≥ 0)"
            ));
        }
        Ok(if in_g {
            Accel::from_g(n)
        } else {
            Accel::from_mps2(n)
        })
    }
}

impl Serialize for Accel {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.in_g {
            Some(_) => s.serialize_str(&self.to_string()),
            None => s.serialize_f64(self.value),
        }
    }
}

impl<'de> Deserialize<'de> for Accel {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Num(f64),
            Text(String),
        }
        match Raw::deserialize(d)? {
            Raw::Num(v) => format!("{v}").parse(),
            Raw::Text(t) => t.parse(),
        }
        .map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_multiples_of_g_and_plain_numbers() {
        assert_eq!("5g".parse::<Accel>().unwrap().value, 5.0 * 9.81);
        assert_eq!("2.5 G".parse::<Accel>().unwrap().value, 2.5 * 9.81);
        assert_eq!("49.05".parse::<Accel>().unwrap().value, 49.05);
        assert_eq!("0".parse::<Accel>().unwrap().value, 0.0);
        assert!("g".parse::<Accel>().is_err());
        for s in ["5m/s²", "5 m/s^2", "5m/s2"] {
            assert_eq!(s.parse::<Accel>().unwrap().value, 5.0, "{s}");
        }
        assert!("-1g".parse::<Accel>().is_err());
        assert!("NaN".parse::<Accel>().is_err());
        assert!("fast".parse::<Accel>().is_err());
    }

    #[test]
    fn display_round_trips() {
        for s in ["5g", "0.5g", "12.5"] {
            let a: Accel = s.parse().unwrap();
            assert_eq!(a.to_string().parse::<Accel>().unwrap(), a);
        }
    }
}
