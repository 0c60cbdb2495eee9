//! NumPy `.npy` (format 1.0) writer for little-endian f64 and u8 arrays in C order.

use std::io::Write;

/// Element types written to `.npy` (and to the `.vti`'s appended data).
pub trait NpyElem: Copy + bytemuck::Pod {
    /// NumPy dtype descriptor, e.g. `<f8`.
    const DESCR: &'static str;
}

impl NpyElem for f64 {
    const DESCR: &'static str = "<f8";
}

impl NpyElem for u8 {
    const DESCR: &'static str = "|u1";
}

/// The little-endian bytes of `data`: a view of the array itself on a little-endian machine
/// (no copy of hundreds of megabytes), a converted copy elsewhere.
pub fn le_bytes<T: NpyElem>(data: &[T]) -> std::borrow::Cow<'_, [u8]> {
    if cfg!(target_endian = "little") {
        std::borrow::Cow::Borrowed(bytemuck::cast_slice(data))
    } else {
        let size = std::mem::size_of::<T>();
        let mut out: Vec<u8> = bytemuck::cast_slice(data).to_vec();
        out.chunks_exact_mut(size).for_each(|c| c.reverse());
        std::borrow::Cow::Owned(out)
    }
}

/// The header of a `.npy` file holding `shape` elements of `T` (C order), padded so the data
/// starts on a 64-byte boundary.
pub fn npy_header<T: NpyElem>(shape: &[usize]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape_txt = if dims.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    };
    let mut header = format!(
        "{{'descr': '{}', 'fortran_order': False, 'shape': {}, }}",
        T::DESCR,
        shape_txt
    );
    // Magic (6) + version (2) + header length (2) + header + '\n' is a multiple of 64.
    let total = 10 + header.len() + 1;
    header.push_str(&" ".repeat(total.div_ceil(64) * 64 - total));
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out
}

/// Writes `data` with `shape` (C order: the last index varies fastest).
pub fn write_npy<T: NpyElem>(
    w: &mut impl Write,
    shape: &[usize],
    data: &[T],
) -> std::io::Result<()> {
    debug_assert_eq!(shape.iter().product::<usize>(), data.len());
    w.write_all(&npy_header::<T>(shape))?;
    w.write_all(&le_bytes(data))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_is_aligned_and_data_follows() {
        let mut out = Vec::new();
        write_npy(&mut out, &[2, 3], &[1.0f64, 2.0, 3.0, 4.0, 5.0, 6.0]).unwrap();
        let hlen = u16::from_le_bytes([out[8], out[9]]) as usize;
        assert_eq!((10 + hlen) % 64, 0);
        let header = std::str::from_utf8(&out[10..10 + hlen]).unwrap();
        assert!(header.contains("'shape': (2, 3)") && header.ends_with('\n'));
        assert_eq!(out.len(), 10 + hlen + 48);
        assert_eq!(
            f64::from_le_bytes(out[10 + hlen + 40..].try_into().unwrap()),
            6.0
        );
    }
}
