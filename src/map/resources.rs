//! What a map needs before it starts: memory and disk space, checked against what the machine
//! has ([`check_resources`]).

use crate::error::{Error, Result};

/// Bytes of the data files per grid point: three flags and three f64 values, each in its
/// `.npy` and again in the `.vti`.
const FILE_BYTES_PER_POINT: u64 = 2 * (3 + 3 * 8);
/// A general robot's data files per grid point (two flags and one f64, twice).
const GENERAL_FILE_BYTES_PER_POINT: u64 = 2 * (2 + 8);
/// Bytes of `slices.csv` per slice sample: its name and three coordinates and three values in
/// full precision and three flags (about 140 bytes; generously 160).
const SLICE_CSV_BYTES_PER_SAMPLE: u64 = 160;
/// Slices of a map: the seed's eight (x–z, y–z and six depths); a general robot's three.
const SEED_SLICES: u64 = 8;
const GENERAL_SLICES: u64 = 3;
/// The PNGs of a slice (four images at most, with the contact sheet's share), generously.
const SLICE_PNG_BYTES: u64 = 4 << 20;
/// Working memory besides: a slab's evaluations on a GPU and their staging (generously 512 B
/// a point), and the data files' blocks in flight (about 100 MiB, see [`crate::io::blocks`]).
const WORKING_BYTES: u64 = super::fields::SLAB_POINTS as u64 * 512 + (128 << 20);

/// The memory (bytes) the map of an n³ grid needs; refuses grids whose evaluation does not
/// fit in the memory available or whose files (with `solids` bytes of meshes and views, see
/// [`solid::file_bytes`]) do not fit on the file system that is to hold `target`.
pub fn check_resources(
    n: usize,
    general: bool,
    slice_res: usize,
    solids: u64,
    target: &std::path::Path,
) -> Result<u64> {
    let points = (n as u64)
        .checked_pow(3)
        .ok_or_else(|| Error::input(format!("--grid {n}: too large")))?;
    if points >= u64::from(u32::MAX) {
        return Err(Error::input(format!(
            "--grid {n}: {points} positions exceed the {} a map supports",
            u32::MAX - 1
        )));
    }
    let threads = rayon::current_num_threads() as u64;
    // Both maps stream (nothing per grid point is kept): each thread's plane of the fields
    // and its margins on the CPU, and a slab at a time besides.
    let planes = threads * (n as u64).pow(2) * (3 + 5 * 8);
    let need = planes + WORKING_BYTES;
    if let Some(avail) = available_memory() {
        if need > avail / 10 * 8 {
            return Err(Error::input(format!(
                "--grid {n}: the map needs about {} of memory and only {} is available",
                crate::io::size(need as f64),
                crate::io::size(avail as f64)
            )));
        }
    }
    let (per_point, n_slices) = if general {
        (GENERAL_FILE_BYTES_PER_POINT, GENERAL_SLICES)
    } else {
        (FILE_BYTES_PER_POINT, SEED_SLICES)
    };
    // The fields' files, and the slices' images and (seed) slices.csv.
    let slice_csv = if general {
        0
    } else {
        n_slices * (slice_res as u64).pow(2) * SLICE_CSV_BYTES_PER_SAMPLE
    };
    let files = points * per_point + slice_csv + n_slices * SLICE_PNG_BYTES + solids;
    let dir = target
        .ancestors()
        .map(|a| {
            if a.as_os_str().is_empty() {
                std::path::Path::new(".")
            } else {
                a
            }
        })
        .find(|a| a.is_dir());
    if let Some((dir, free)) = dir.and_then(|d| free_space(d).map(|f| (d, f))) {
        if files > free {
            return Err(Error::input(format!(
                "--grid {n}: the map's files need about {} (the meshes and 3-D \
                    views {} of it; \
                    --mesh none leaves the meshes out) and only {} is free on the \
                    file system of {}",
                crate::io::size(files as f64),
                crate::io::size(solids as f64),
                crate::io::size(free as f64),
                std::fs::canonicalize(dir)
                    .unwrap_or(dir.to_path_buf())
                    .display()
            )));
        }
    }
    Ok(need)
}

/// Bytes free to an unprivileged writer on the file system holding `dir`.
fn free_space(dir: &std::path::Path) -> Option<u64> {
    use std::os::unix::ffi::OsStrExt;
    let c = std::ffi::CString::new(dir.as_os_str().as_bytes()).ok()?;
    // SAFETY: statvfs is a plain C struct, valid all zeros; the call gets a NUL-terminated
    // path and the struct to fill in.
    let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
    if unsafe { libc::statvfs(c.as_ptr(), &mut st) } != 0 {
        return None;
    }
    Some(st.f_bavail as u64 * st.f_frsize as u64)
}

fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}
