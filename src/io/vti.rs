//! VTK XML ImageData (`.vti`) writer for ParaView: point data arrays on a regular grid,
//! inline binary (base64 with a UInt64 byte-count header per array, so fields above 4 GiB are
//! not truncated).

use base64::Engine;
use std::io::Write;

/// One named point-data array.
pub enum VtiArray<'a> {
    F64(&'a str, &'a [f64]),
    U8(&'a str, &'a [u8]),
}

/// Writes the grid `dims` (points per axis) with `origin` and `spacing` (m) and the arrays
/// (x index fastest, as VTK expects).
pub fn write_vti(
    w: &mut impl Write,
    dims: [usize; 3],
    origin: [f64; 3],
    spacing: [f64; 3],
    arrays: &[VtiArray],
) -> std::io::Result<()> {
    let ext = format!("0 {} 0 {} 0 {}", dims[0] - 1, dims[1] - 1, dims[2] - 1);
    writeln!(w, r#"<?xml version="1.0"?>"#)?;
    writeln!(
        w,
        r#"<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian" header_type="UInt64">"#
    )?;
    writeln!(
        w,
        r#"  <ImageData WholeExtent="{ext}" Origin="{} {} {}" Spacing="{} {} {}">"#,
        origin[0], origin[1], origin[2], spacing[0], spacing[1], spacing[2]
    )?;
    writeln!(w, r#"    <Piece Extent="{ext}">"#)?;
    writeln!(w, r#"      <PointData>"#)?;
    for a in arrays {
        let (name, ty, bytes): (&str, &str, Vec<u8>) = match a {
            VtiArray::F64(n, d) => (
                n,
                "Float64",
                d.iter().flat_map(|v| v.to_le_bytes()).collect(),
            ),
            VtiArray::U8(n, d) => (n, "UInt8", d.to_vec()),
        };
        let mut blob = (bytes.len() as u64).to_le_bytes().to_vec();
        blob.extend_from_slice(&bytes);
        writeln!(
            w,
            r#"        <DataArray type="{ty}" Name="{name}" format="binary">"#
        )?;
        writeln!(
            w,
            "{}",
            base64::engine::general_purpose::STANDARD.encode(&blob)
        )?;
        writeln!(w, r#"        </DataArray>"#)?;
    }
    writeln!(w, r#"      </PointData>"#)?;
    writeln!(w, r#"    </Piece>"#)?;
    writeln!(w, r#"  </ImageData>"#)?;
    writeln!(w, r#"</VTKFile>"#)
}
