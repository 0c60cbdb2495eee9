//! Reading platform positions from CSV (`x,y,z` header, metres, z down).

use crate::error::{Error, Result};
use crate::physics::Vec3;
use std::io::Read;
use std::path::Path;

/// Reads positions from `path` (`-` is standard input). The header must name the columns
/// `x`, `y` and `z` (in any order; other columns are ignored). Every value must be a finite
/// number; the error names the file, line and column.
pub fn read_points(path: &Path) -> Result<Vec<Vec3>> {
    let (name, reader) = open(path)?;
    parse_points(reader, &name)
}

/// The reader of `path` (`-` is standard input) and the name its messages use.
fn open(path: &Path) -> Result<(String, Box<dyn Read>)> {
    if path.as_os_str() == "-" {
        return Ok(("<stdin>".into(), Box::new(std::io::stdin().lock())));
    }
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    Ok((path.display().to_string(), Box::new(file)))
}

/// Positions and, where the file has `roll,pitch,yaw` columns (all three: degrees), the
/// platform's orientation at each.
pub type Poses = (Vec<Vec3>, Option<Vec<[f64; 3]>>);

/// The most an angle may be, degrees (far beyond any turn; keeps sin and cos accurate).
pub const MAX_ANGLE_DEG: f64 = 1e4;

/// [`read_points`] with optional `roll,pitch,yaw` columns (all three or none).
pub fn read_poses(path: &Path) -> Result<Poses> {
    let (name, text) = read_text(path)?;
    let points = parse_points(text.as_slice(), &name)?;
    Ok((points, angles_of(&text, &name)?))
}

/// The `roll,pitch,yaw` columns (degrees) of the CSV file at `path`, if its header names them
/// (all three or none), checked as [`read_poses`] checks them.
pub fn read_angles(path: &Path) -> Result<Option<Vec<[f64; 3]>>> {
    let (name, text) = read_text(path)?;
    angles_of(&text, &name)
}

/// The whole text of `path` (`-` is standard input) with its name for messages, its lines
/// bounded as every CSV reader here bounds them.
pub fn read_text(path: &Path) -> Result<(String, Vec<u8>)> {
    let (name, reader) = open(path)?;
    let mut text = Vec::new();
    BoundedLines {
        inner: reader,
        since_newline: 0,
    }
    .read_to_end(&mut text)
    .map_err(|e| Error::input(format!("{name}: {e}")))?;
    Ok((name, text))
}

/// The `roll,pitch,yaw` columns of CSV `text`: `None` where the header names none of them,
/// refused where it names some but not all, or an angle is beyond [`MAX_ANGLE_DEG`].
pub fn angles_of(text: &[u8], name: &str) -> Result<Option<Vec<[f64; 3]>>> {
    let first = text.split(|&b| b == b'\n').next().unwrap_or_default();
    let header: Vec<String> = String::from_utf8_lossy(first)
        .split(',')
        .map(|h| h.trim().to_ascii_lowercase())
        .collect();
    let angles = ["roll", "pitch", "yaw"];
    let present: Vec<&str> = angles
        .into_iter()
        .filter(|a| header.iter().any(|h| h == a))
        .collect();
    match present.len() {
        0 => Ok(None),
        3 => {
            let rpy = parse_columns(text, name, angles)?;
            if let Some(i) = rpy
                .iter()
                .position(|r| r.iter().any(|v| v.abs() > MAX_ANGLE_DEG))
            {
                return Err(Error::input(format!(
                    "{name}: line {}: an angle beyond {MAX_ANGLE_DEG} degrees",
                    i + 2
                )));
            }
            Ok(Some(rpy))
        }
        _ => Err(Error::input(format!(
            "{name}: the header names {} but not {}: an orientation is all of roll,pitch,yaw \
                (degrees), or none of them",
            present.join(","),
            angles
                .iter()
                .filter(|a| !present.contains(a))
                .copied()
                .collect::<Vec<_>>()
                .join(",")
        ))),
    }
}

/// Parses position CSV from any reader; `name` is used in error messages.
pub fn parse_points(reader: impl Read, name: &str) -> Result<Vec<Vec3>> {
    let rows = parse_columns(reader, name, ["x", "y", "z"])?;
    // Positions are metres: one beyond 1e9 m would overflow the squares in the tensions.
    let limit = crate::model::config::MAGNITUDE_LIMIT;
    if let Some(i) = rows.iter().position(|r| r.iter().any(|v| v.abs() > limit)) {
        return Err(Error::input(format!(
            "{name}: line {}: a coordinate beyond 1e9 m; results would overflow",
            i + 2
        )));
    }
    Ok(rows.into_iter().map(Vec3::from).collect())
}

/// The longest line a CSV input may have, bytes: far beyond any row of numbers, short of what
/// `/dev/zero` or a binary file would make the reader allocate.
pub const MAX_LINE_BYTES: usize = 1 << 20;
/// The most columns a CSV input's header may name.
pub const MAX_COLUMNS: usize = 10_000;

/// A reader that fails (InvalidData) on a line longer than [`MAX_LINE_BYTES`].
struct BoundedLines<R> {
    inner: R,
    since_newline: usize,
}

impl<R: Read> Read for BoundedLines<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        for &b in &buf[..n] {
            if b == b'\n' {
                self.since_newline = 0;
            } else {
                self.since_newline += 1;
                if self.since_newline > MAX_LINE_BYTES {
                    return Err(std::io::Error::new(
                        std::io::ErrorKind::InvalidData,
                        format!(
                            "a line longer than {} MiB: not a CSV of numbers",
                            MAX_LINE_BYTES >> 20
                        ),
                    ));
                }
            }
        }
        Ok(n)
    }
}

/// Parses the named columns (any order, other columns ignored, case-insensitive header) of
/// CSV from any reader. Every value must be a finite number; errors name `name`, the line
/// and the column.
pub fn parse_columns<const N: usize>(
    reader: impl Read,
    name: &str,
    cols: [&str; N],
) -> Result<Vec<[f64; N]>> {
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(BoundedLines {
            inner: reader,
            since_newline: 0,
        });
    let header = rdr
        .headers()
        .map_err(|e| Error::input(format!("{name}: cannot read the CSV header: {e}")))?
        .clone();
    if header.len() > MAX_COLUMNS {
        return Err(Error::input(format!(
            "{name}: the header has {} columns, more than {MAX_COLUMNS}: not a CSV of positions",
            header.len()
        )));
    }
    if !header.is_empty() && header.iter().all(|h| h.parse::<f64>().is_ok()) {
        return Err(Error::input(format!(
            "{name}: the first line is numbers, not a header: it must name the columns ({})",
            cols.join(",")
        )));
    }
    let mut seen = std::collections::HashSet::new();
    for h in header.iter() {
        if !seen.insert(h.to_ascii_lowercase()) {
            return Err(Error::input(format!(
                "{name}: the header names column `{h}` twice"
            )));
        }
    }
    let mut idx = [0usize; N];
    for (k, c) in cols.iter().enumerate() {
        idx[k] = header
            .iter()
            .position(|h| h.eq_ignore_ascii_case(c))
            .ok_or_else(|| {
                Error::input(format!(
                    "{name}: missing column `{c}` (the header must name {}; found `{}`)",
                    cols.join(","),
                    header.iter().collect::<Vec<_>>().join(",")
                ))
            })?;
    }
    let mut out = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| Error::input(format!("{name}: {e}")))?;
        let line = rec.position().map_or(0, |p| p.line());
        let mut v = [0.0; N];
        for (k, &i) in idx.iter().enumerate() {
            let field = rec.get(i).unwrap_or("");
            let c = cols[k];
            let x: f64 = field.parse().map_err(|_| {
                Error::input(format!(
                    "{name}:{line}: column `{c}`: `{field}` is not a number"
                ))
            })?;
            if !x.is_finite() {
                return Err(Error::input(format!(
                    "{name}:{line}: column `{c}`: `{field}` is not a finite number"
                )));
            }
            v[k] = x;
        }
        out.push(v);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_columns_in_any_order_and_names_bad_fields() {
        let p = parse_points("z, x ,y,note\n0.9,0.1,-0.2,a\n".as_bytes(), "f").unwrap();
        assert_eq!(p, vec![Vec3::new(0.1, -0.2, 0.9)]);
        let e = parse_points("x,y\n1,2\n".as_bytes(), "f")
            .unwrap_err()
            .to_string();
        assert!(e.contains("missing column `z`"), "{e}");
        let e = parse_points("x,y,z\n1,2,3\n1,abc,3\n".as_bytes(), "f")
            .unwrap_err()
            .to_string();
        assert!(e.contains("f:3: column `y`: `abc`"), "{e}");
        let e = parse_points("x,y,z\n1,NaN,3\n".as_bytes(), "f")
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a finite number"), "{e}");
        assert!(parse_points("x,y,z\n1,2\n".as_bytes(), "f").is_err());
        assert!(parse_points("".as_bytes(), "f").is_err());
    }
}
