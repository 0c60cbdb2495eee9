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
    fn name(&self) -> &str {
        match self {
            VtiArray::F64(n, _) | VtiArray::U8(n, _) => n,
        }
    }
    fn bytes(&self) -> u64 {
        match self {
            VtiArray::F64(_, d) => 8 * d.len() as u64,
            VtiArray::U8(_, d) => d.len() as u64,
        }
    }
}

/// The bytes of a `.vti` file of `arrays` on a `dims` grid, in order: the XML head, then per
/// array its 8-byte length and its data (a view of the array itself on a little-endian
/// machine), then the XML tail. Written one after another they are the file; with their
/// offsets they can also be written in parallel.
pub fn vti_pieces<'a>(
    dims: [usize; 3],
    origin: [f64; 3],
    spacing: [f64; 3],
    arrays: &[VtiArray<'a>],
) -> Vec<std::borrow::Cow<'a, [u8]>> {
    use std::borrow::Cow;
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
        let ty = match a {
            VtiArray::F64(..) => "Float64",
            VtiArray::U8(..) => "UInt8",
        };
        let _ = writeln!(
            head,
            r#"        <DataArray type="{ty}" Name="{}" format="appended" offset="{offset}"/>"#,
            a.name()
        );
        offset += 8 + a.bytes();
    }
    let _ = writeln!(head, r#"      </PointData>"#);
    let _ = writeln!(head, r#"    </Piece>"#);
    let _ = writeln!(head, r#"  </ImageData>"#);
    let _ = write!(head, r#"  <AppendedData encoding="raw">"#);
    head.push('_');
    let mut pieces: Vec<Cow<'a, [u8]>> = vec![Cow::Owned(head.into_bytes())];
    for a in arrays {
        pieces.push(Cow::Owned(a.bytes().to_le_bytes().to_vec()));
        pieces.push(match *a {
            VtiArray::U8(_, d) => Cow::Borrowed(d),
            VtiArray::F64(_, d) => crate::io::npy::le_bytes(d),
        });
    }
    pieces.push(Cow::Borrowed(
        b"\n  </AppendedData>\n</VTKFile>\n".as_slice(),
    ));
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
