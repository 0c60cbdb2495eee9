//! The grid's data files: `.npy` per field, the axes, `workspace.vti`, written block by block
//! as the grid is computed.

use super::fields::{FieldSlab, FLAG_FIELDS, VALUE_FIELDS};
use crate::error::Result;
use crate::io::outdir::OutputDir;
use crate::workspace::grid::Grid;
use std::path::PathBuf;

/// The grid's data files — the six fields as `.npy`, the axes, and `workspace.vti` (the same
/// arrays) — written while the grid is computed: [`DataFiles::start`] creates them and puts
/// what is known before (headers, axes, the `.vti`'s XML), [`DataFiles::put`] each finished
/// slab at its offsets in the `.npy` and the `.vti`, [`DataFiles::finish`] waits for the last
/// block (see [`crate::io::blocks`]).
pub struct DataFiles {
    writer: crate::io::blocks::StreamWriter,
    /// Header bytes of the flag and of the value `.npy` files.
    npy_head: [u64; 2],
    vti: crate::io::vti::VtiLayout,
    /// How many flag and value fields (the file indices: the flag `.npy`s, the value `.npy`s,
    /// the three axes, the `.vti`).
    n_flags: usize,
    n_values: usize,
}

impl DataFiles {
    /// The seed robot's six fields ([`FLAG_FIELDS`], [`VALUE_FIELDS`]).
    pub fn start(out: &OutputDir, grid: &Grid) -> Result<DataFiles> {
        DataFiles::start_fields(out, grid, &FLAG_FIELDS, &VALUE_FIELDS)
    }

    /// Fields named `flags` (u8) and `values` (f64): `<name>.npy` each, and the `.vti`'s
    /// arrays in that order.
    pub fn start_fields(
        out: &OutputDir,
        grid: &Grid,
        flags: &[&str],
        values: &[&str],
    ) -> Result<DataFiles> {
        use crate::io::npy::npy_header;
        use crate::io::vti::{vti_layout, VtiSpec, VTI_TAIL};
        let (nf, nv) = (flags.len(), values.len());
        let n = grid.len();
        let shape = [grid.dims[2], grid.dims[1], grid.dims[0]];
        let (head_u8, head_f64) = (npy_header::<u8>(&shape), npy_header::<f64>(&shape));
        let specs: Vec<VtiSpec> = flags
            .iter()
            .map(|name| VtiSpec::u8(name, n))
            .chain(values.iter().map(|name| VtiSpec::f64(name, n)))
            .collect();
        let vti = vti_layout(grid.dims, grid.origin, grid.step, &specs);
        let axes = axis_files(grid);
        let axis_pieces: Vec<_> = axes
            .iter()
            .map(|(_, axis)| npy_pieces(&[axis.len()], axis))
            .collect();
        let mut files: Vec<(PathBuf, u64)> = Vec::new();
        for name in flags {
            files.push((out.file(&format!("{name}.npy")), (head_u8.len() + n) as u64));
        }
        for name in values {
            files.push((
                out.file(&format!("{name}.npy")),
                (head_f64.len() + 8 * n) as u64,
            ));
        }
        for ((name, _), pieces) in axes.iter().zip(&axis_pieces) {
            files.push((out.file(name), pieces.iter().map(|p| p.len() as u64).sum()));
        }
        files.push((out.file("workspace.vti"), vti.len));
        let (axis_files, vti_file) = (nf + nv, nf + nv + 3);
        debug_assert_eq!(files.len(), vti_file + 1);
        let writer = crate::io::blocks::StreamWriter::create(&files)?;
        for i in 0..nf {
            writer.put(i, 0, &head_u8)?;
        }
        for i in 0..nv {
            writer.put(nf + i, 0, &head_f64)?;
        }
        for (i, pieces) in axis_pieces.iter().enumerate() {
            let mut at = 0;
            for p in pieces {
                writer.put(axis_files + i, at, p)?;
                at += p.len() as u64;
            }
        }
        writer.put(vti_file, 0, &vti.head)?;
        for &(at, bytes) in &vti.arrays {
            writer.put(vti_file, at, &bytes.to_le_bytes())?;
        }
        writer.put(vti_file, vti.len - VTI_TAIL.len() as u64, VTI_TAIL)?;
        Ok(DataFiles {
            writer,
            npy_head: [head_u8.len() as u64, head_f64.len() as u64],
            vti,
            n_flags: nf,
            n_values: nv,
        })
    }

    /// Puts a finished slab of the seed robot's fields into the `.npy` files and the `.vti`.
    pub fn put(&self, slab: &FieldSlab) -> Result<()> {
        self.put_fields(slab.start, &slab.flags, &slab.values)
    }

    /// Points `start..` of every flag and value field (in the order given to
    /// [`DataFiles::start_fields`]).
    pub fn put_fields(&self, start: usize, flags: &[&[u8]], values: &[&[f64]]) -> Result<()> {
        use crate::io::npy::le_bytes;
        debug_assert_eq!((flags.len(), values.len()), (self.n_flags, self.n_values));
        let w = &self.writer;
        let vti_file = self.n_flags + self.n_values + 3;
        let start = start as u64;
        // In the `.vti` the flags come first, then the values; each array after its length.
        for (j, d) in flags.iter().enumerate() {
            w.put(j, self.npy_head[0] + start, d)?;
            w.put(vti_file, self.vti.arrays[j].0 + 8 + start, d)?;
        }
        for (j, d) in values.iter().enumerate() {
            let bytes = le_bytes(d);
            w.put(self.n_flags + j, self.npy_head[1] + 8 * start, &bytes)?;
            w.put(
                vti_file,
                self.vti.arrays[self.n_flags + j].0 + 8 + 8 * start,
                &bytes,
            )?;
        }
        Ok(())
    }

    /// Waits until every file is written in full.
    pub fn finish(self) -> Result<()> {
        self.writer.finish()
    }
}

/// A `.npy` file of `d` with `shape` as byte pieces: its header and a view of the data.
pub fn npy_pieces<'a, T: crate::io::npy::NpyElem>(
    shape: &[usize],
    d: &'a [T],
) -> Vec<std::borrow::Cow<'a, [u8]>> {
    use crate::io::npy::{le_bytes, npy_header};
    vec![std::borrow::Cow::Owned(npy_header::<T>(shape)), le_bytes(d)]
}

/// The grid's axes as (`x.npy`, values), (`y.npy`, …), (`z.npy`, …).
pub fn axis_files(grid: &Grid) -> Vec<(String, Vec<f64>)> {
    ["x", "y", "z"]
        .iter()
        .enumerate()
        .map(|(a, name)| (format!("{name}.npy"), grid.axis(a)))
        .collect()
}

/// Writes files given as byte pieces into `out` (see [`crate::io::blocks`]).
pub fn write_pieces(
    out: &OutputDir,
    files: &[(String, Vec<std::borrow::Cow<[u8]>>)],
) -> Result<()> {
    let files: Vec<_> = files
        .iter()
        .map(|(name, pieces)| (out.file(name), &pieces[..]))
        .collect();
    crate::io::blocks::write_files(&files)
}
