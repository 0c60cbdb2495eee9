//! VTK XML ImageData (`.vti`) writer for ParaView: point data arrays on a regular grid, as
//! appended raw binary (`<AppendedData encoding="raw">`, a UInt64 byte count before each
//! array), written straight from the field slices: no base64 (a third smaller and no
//! encoding pass), and no 4 GiB limit per array.

use std::io::Write;

/// One named point-data array.
pub enum VtiArray<'a> {
    F64(&'a str, &'a [f64]),
    U8(&'a str, &'a [u8]),
}

impl VtiArray<'_> {
    /// What the layout needs of it: name, VTK type and byte count.
    pub fn spec(&self) -> VtiSpec<'_> {
        match self {
            VtiArray::F64(n, d) => VtiSpec::new(n, "Float64", 8 * d.len() as u64),
            VtiArray::U8(n, d) => VtiSpec::new(n, "UInt8", d.len() as u64),
        }
    }
}

/// An array of a `.vti` file before its data exists: name, VTK type and byte count.
#[derive(Clone, Copy, Debug)]
pub struct VtiSpec<'a> {
    pub name: &'a str,
    pub ty: &'static str,
    pub bytes: u64,
}

impl<'a> VtiSpec<'a> {
    pub fn new(name: &'a str, ty: &'static str, bytes: u64) -> VtiSpec<'a> {
        VtiSpec { name, ty, bytes }
    }
    /// A `Float64` array of `n` values.
    pub fn f64(name: &'a str, n: usize) -> VtiSpec<'a> {
        VtiSpec::new(name, "Float64", 8 * n as u64)
    }
    /// A `UInt8` array of `n` values.
    pub fn u8(name: &'a str, n: usize) -> VtiSpec<'a> {
        VtiSpec::new(name, "UInt8", n as u64)
    }
}

/// Where everything of a `.vti` file lies: the XML head (up to and including the `_` that
/// opens the appended data), then per array its 8-byte length and its data, then
/// [`VTI_TAIL`].
pub struct VtiLayout {
    pub head: Vec<u8>,
    /// Per array: the file offset of its 8-byte length (its data follows), and its bytes.
    pub arrays: Vec<(u64, u64)>,
    /// The file's length.
    pub len: u64,
}

/// The XML after the appended data.
pub const VTI_TAIL: &[u8] = b"\n  </AppendedData>\n</VTKFile>\n";

/// The layout of a `.vti` file of `arrays` on a `dims` grid (see [`VtiLayout`]).
pub fn vti_layout(
    dims: [usize; 3],
    origin: [f64; 3],
    spacing: [f64; 3],
    arrays: &[VtiSpec],
) -> VtiLayout {
    use std::fmt::Write as _;
    let ext = format!("0 {} 0 {} 0 {}", dims[0] - 1, dims[1] - 1, dims[2] - 1);
    let mut head = String::new();
    let _ = writeln!(head, r#"<?xml version="1.0"?>"#);
    let _ = writeln!(
        head,
        r#"<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian" header_type="UInt64">"#
    );
    let _ = writeln!(
        head,
        r#"  <ImageData WholeExtent="{ext}" Origin="{} {} {}" Spacing="{} {} {}">"#,
        origin[0], origin[1], origin[2], spacing[0], spacing[1], spacing[2]
    );
    let _ = writeln!(head, r#"    <Piece Extent="{ext}">"#);
    let _ = writeln!(head, r#"      <PointData>"#);
    let mut offset = 0u64;
    for a in arrays {
        let _ = writeln!(
            head,
            r#"        <DataArray type="{}" Name="{}" format="appended" offset="{offset}"/>"#,
            a.ty, a.name
        );
        offset += 8 + a.bytes;
    }
    let _ = writeln!(head, r#"      </PointData>"#);
    let _ = writeln!(head, r#"    </Piece>"#);
    let _ = writeln!(head, r#"  </ImageData>"#);
    let _ = write!(head, r#"  <AppendedData encoding="raw">"#);
    head.push('_');
    let mut at = head.len() as u64;
    let arrays = arrays
        .iter()
        .map(|a| {
            let this = (at, a.bytes);
            at += 8 + a.bytes;
            this
        })
        .collect();
    VtiLayout {
        head: head.into_bytes(),
        arrays,
        len: at + VTI_TAIL.len() as u64,
    }
}

/// The bytes of a `.vti` file of `arrays` on a `dims` grid, in order (see [`VtiLayout`]),
/// the data as views of the arrays themselves on a little-endian machine. Written one after
/// another they are the file; with their offsets they can also be written in parallel.
pub fn vti_pieces<'a>(
    dims: [usize; 3],
    origin: [f64; 3],
    spacing: [f64; 3],
    arrays: &[VtiArray<'a>],
) -> Vec<std::borrow::Cow<'a, [u8]>> {
    use std::borrow::Cow;
    let specs: Vec<VtiSpec> = arrays.iter().map(|a| a.spec()).collect();
    let layout = vti_layout(dims, origin, spacing, &specs);
    let mut pieces: Vec<Cow<'a, [u8]>> = vec![Cow::Owned(layout.head)];
    for a in arrays {
        pieces.push(Cow::Owned(a.spec().bytes.to_le_bytes().to_vec()));
        pieces.push(match *a {
            VtiArray::U8(_, d) => Cow::Borrowed(d),
            VtiArray::F64(_, d) => crate::io::npy::le_bytes(d),
        });
    }
    pieces.push(Cow::Borrowed(VTI_TAIL));
    pieces
}

/// Writes a `.vti` file (see [`vti_pieces`]).
pub fn write_vti(
    w: &mut impl Write,
    dims: [usize; 3],
    origin: [f64; 3],
    spacing: [f64; 3],
    arrays: &[VtiArray],
) -> std::io::Result<()> {
    for p in vti_pieces(dims, origin, spacing, arrays) {
        w.write_all(&p)?;
    }
    Ok(())
}

/// Reads back array `name` of a file written by [`write_vti`]: its raw bytes (for tests and
/// tools; checks the header and the byte count).
pub fn read_appended(file: &[u8], name: &str) -> Option<Vec<u8>> {
    const MARK: &[u8] = br#"<AppendedData encoding="raw">"#;
    let text_end = file.windows(MARK.len()).position(|w| w == MARK)?;
    let head = std::str::from_utf8(&file[..text_end]).ok()?;
    let tag = format!(r#"Name="{name}" format="appended" offset=""#);
    let off: usize = head.split(&tag).nth(1)?.split('"').next()?.parse().ok()?;
    let data = text_end + MARK.len() + 1 + off;
    let n = u64::from_le_bytes(file.get(data..data + 8)?.try_into().ok()?) as usize;
    Some(file.get(data + 8..data + 8 + n)?.to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arrays_read_back_at_their_offsets() {
        let f = [1.5, -2.0, f64::NAN, 1e300];
        let u = [0u8, 1, 1, 0];
        let mut out = Vec::new();
        write_vti(
            &mut out,
            [2, 2, 1],
            [0.0; 3],
            [1.0; 3],
            &[VtiArray::U8("flags", &u), VtiArray::F64("t", &f)],
        )
        .unwrap();
        assert_eq!(read_appended(&out, "flags").unwrap(), u);
        let t = read_appended(&out, "t").unwrap();
        let back: Vec<f64> = t
            .chunks(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(back[0], 1.5);
        assert!(back[2].is_nan() && back[3] == 1e300);
        assert!(out.ends_with(b"</VTKFile>\n"));
    }
}
