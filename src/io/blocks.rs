//! Writing large files fast, while they are still being computed: a [`StreamWriter`] takes a
//! file's bytes in pieces at their offsets, in any order ([`StreamWriter::put`]), gathers them
//! into aligned 4 MiB blocks and hands each block, as soon as it is complete, to writer
//! threads of its own; [`StreamWriter::finish`] waits for the last one.
//!
//! Files of at least [`DIRECT_MIN`] bytes are written with `O_DIRECT` where the file system
//! takes it: the blocks go to the device without passing through the page cache. On this kind
//! of machine (ext4 on a virtual disk) that is the difference between 0.9 GB in 1.6–2.9 s of
//! kernel time (buffered: page-cache allocation and copy) and in 0.6–0.8 s with almost no CPU
//! (see BENCHMARKS.md), so the cores stay with the computation meanwhile. Where `O_DIRECT` is
//! refused (tmpfs on older kernels, some network and FUSE file systems), at open or at the
//! first write, the file is written buffered instead: the same bytes either way. Smaller files
//! are written buffered at once by `put`, and their writeback started by `finish`, so the
//! commit's sync finds little left to do.

use crate::error::{Error, Result};
use std::borrow::Cow;
use std::collections::HashMap;
use std::fs::File;
use std::os::unix::fs::FileExt;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, SyncSender};
use std::sync::{Arc, Mutex};

/// Bytes per block (a multiple of [`ALIGN`]). Direct writes of 2–16 MiB run at the same
/// speed here; 4 MiB keeps the blocks in memory small.
const BLOCK: usize = 1 << 20;
/// Alignment of a direct write's buffer, offset and length: 4 KiB covers every logical block
/// size in use (512 B and 4 KiB sectors).
const ALIGN: usize = 4096;
/// Threads writing blocks at the same time.
const IO_THREADS: usize = 3;
/// Complete blocks waiting for a writer thread before `put` waits (bounds the memory when
/// the device is slower than the computation: about 16 × 4 MiB).
const QUEUE: usize = 64;
/// Files at least this large are written with `O_DIRECT`.
pub const DIRECT_MIN: u64 = 8 << 20;

/// Writes files whose bytes arrive in pieces (see the module note).
pub struct StreamWriter {
    shared: Arc<Shared>,
    queue: Option<SyncSender<Job>>,
    threads: Vec<std::thread::JoinHandle<()>>,
}

struct Shared {
    files: Vec<Target>,
    pool: Mutex<Vec<Buffer>>,
    /// The first failed write (the writer threads then drop what is left).
    error: Mutex<Option<Error>>,
}

/// One file being written.
struct Target {
    path: PathBuf,
    file: File,
    len: u64,
    direct: bool,
    /// Bytes put so far (checked against `len` by `finish`).
    put: AtomicU64,
    /// Blocks of a direct file that have some of their bytes, by block index (each its own
    /// lock: threads copy into different blocks of one file at once).
    open: Mutex<HashMap<u64, Arc<Mutex<Partial>>>>,
}

/// A block being filled: its buffer (taken with the first bytes) and how many it has.
#[derive(Default)]
struct Partial {
    buf: Option<Buffer>,
    filled: usize,
}

/// A complete block of file `file` at `offset`, `len` bytes of `buf`.
struct Job {
    file: usize,
    offset: u64,
    len: usize,
    buf: Buffer,
}

/// A block-sized window, aligned to [`ALIGN`], of an owned allocation.
struct Buffer {
    v: Vec<u8>,
    at: usize,
}

impl Buffer {
    fn new() -> Buffer {
        let v = vec![0u8; BLOCK + ALIGN];
        let at = v.as_ptr().align_offset(ALIGN);
        Buffer { v, at }
    }
    fn bytes(&mut self) -> &mut [u8] {
        &mut self.v[self.at..self.at + BLOCK]
    }
}

impl StreamWriter {
    /// Creates (truncating) every file of `files` — (path, length in bytes) — and starts the
    /// writer threads.
    pub fn create(files: &[(PathBuf, u64)]) -> Result<StreamWriter> {
        let mut targets = Vec::with_capacity(files.len());
        for (path, len) in files {
            let (file, direct) = open(path, *len >= DIRECT_MIN).map_err(|e| Error::io(path, e))?;
            targets.push(Target {
                path: path.clone(),
                file,
                len: *len,
                direct,
                put: AtomicU64::new(0),
                open: Mutex::new(HashMap::new()),
            });
        }
        let shared = Arc::new(Shared {
            files: targets,
            pool: Mutex::new(Vec::new()),
            error: Mutex::new(None),
        });
        let (queue, jobs) = std::sync::mpsc::sync_channel::<Job>(QUEUE);
        let jobs = Arc::new(Mutex::new(jobs));
        let threads = (0..IO_THREADS)
            .map(|_| {
                let (shared, jobs) = (Arc::clone(&shared), Arc::clone(&jobs));
                std::thread::spawn(move || shared.write_jobs(&jobs))
            })
            .collect();
        Ok(StreamWriter {
            shared,
            queue: Some(queue),
            threads,
        })
    }

    /// Puts `bytes` at `offset` of file `file` (its index in `create`'s list). Every byte of
    /// every file must be put exactly once before [`finish`](Self::finish). Returns at once
    /// the error of an earlier failed write, if there was one.
    pub fn put(&self, file: usize, offset: u64, bytes: &[u8]) -> Result<()> {
        self.shared.check()?;
        let t = &self.shared.files[file];
        let end = offset + bytes.len() as u64;
        if end > t.len {
            return Err(Error::input(format!(
                "internal: {} bytes at {offset} of {}, which has {} bytes",
                bytes.len(),
                t.path.display(),
                t.len
            )));
        }
        t.put.fetch_add(bytes.len() as u64, Ordering::Relaxed);
        if !t.direct {
            return t
                .file
                .write_all_at(bytes, offset)
                .map_err(|e| Error::io(&t.path, e));
        }
        let mut at = offset;
        while at < end {
            let b = at / BLOCK as u64;
            let start = b * BLOCK as u64;
            let size = (t.len - start).min(BLOCK as u64) as usize;
            let (from, to) = (
                (at - start) as usize,
                (end - start).min(size as u64) as usize,
            );
            let src = &bytes[(at - offset) as usize..(at - offset) as usize + (to - from)];
            let part = {
                let mut open = t.open.lock().expect("no writer panics holding the lock");
                Arc::clone(open.entry(b).or_default())
            };
            let complete = {
                let mut p = part.lock().expect("no writer panics holding the lock");
                let buf = p.buf.get_or_insert_with(|| self.shared.take_buffer());
                buf.bytes()[from..to].copy_from_slice(src);
                p.filled += to - from;
                if p.filled == size {
                    p.buf.take()
                } else {
                    None
                }
            };
            if let Some(buf) = complete {
                if let Ok(mut open) = t.open.lock() {
                    open.remove(&b);
                }
                let job = Job {
                    file,
                    offset: start,
                    len: size,
                    buf,
                };
                let queue = self.queue.as_ref().expect("the queue lives until finish");
                if queue.send(job).is_err() {
                    self.shared.check()?;
                    return Err(Error::input(format!(
                        "internal: the writer threads of {} stopped",
                        t.path.display()
                    )));
                }
            }
            at = start + to as u64;
        }
        Ok(())
    }

    /// Waits for every block to be written, cuts the direct files to their lengths (their
    /// last block was padded to the alignment) and starts the writeback of the buffered ones.
    /// Fails if a write failed, or if some file did not receive all its bytes.
    pub fn finish(mut self) -> Result<()> {
        self.join();
        self.shared.check()?;
        for t in &self.shared.files {
            let incomplete = t.open.lock().map(|o| o.len()).unwrap_or(0);
            let put = t.put.load(Ordering::Relaxed);
            if put != t.len || incomplete > 0 {
                return Err(Error::input(format!(
                    "internal: {} was given {put} of its {} bytes ({incomplete} blocks incomplete)",
                    t.path.display(),
                    t.len
                )));
            }
            if t.direct {
                t.file.set_len(t.len).map_err(|e| Error::io(&t.path, e))?;
            } else {
                crate::io::outdir::start_writeback(&t.file);
            }
        }
        Ok(())
    }

    fn join(&mut self) {
        self.queue = None;
        for h in self.threads.drain(..) {
            if h.join().is_err() {
                self.shared
                    .fail(Error::input("internal: a writer thread panicked"));
            }
        }
    }
}

impl Drop for StreamWriter {
    /// Without `finish` (the computation failed): stops the writer threads, dropping what
    /// is still queued (the caller's staging folder goes with the files).
    fn drop(&mut self) {
        if !self.threads.is_empty() {
            self.shared.fail(Error::input("the output was abandoned"));
            self.join();
        }
    }
}

impl Shared {
    /// The first failed write's error (a copy: `put` keeps returning it), if any.
    fn check(&self) -> Result<()> {
        match &*self
            .error
            .lock()
            .expect("no writer panics holding the lock")
        {
            Some(Error::Io { path, source }) => {
                let again = match source.raw_os_error() {
                    Some(code) => std::io::Error::from_raw_os_error(code),
                    None => std::io::Error::new(source.kind(), source.to_string()),
                };
                Err(Error::io(path, again))
            }
            Some(e) => Err(Error::input(e.to_string())),
            None => Ok(()),
        }
    }

    fn fail(&self, e: Error) {
        let mut slot = self
            .error
            .lock()
            .expect("no writer panics holding the lock");
        slot.get_or_insert(e);
    }

    fn take_buffer(&self) -> Buffer {
        let pooled = self.pool.lock().ok().and_then(|mut p| p.pop());
        pooled.unwrap_or_else(Buffer::new)
    }

    /// A writer thread: writes the queued blocks until the queue closes.
    fn write_jobs(&self, jobs: &Mutex<Receiver<Job>>) {
        loop {
            let job = match jobs.lock() {
                Ok(rx) => rx.recv(),
                Err(_) => return,
            };
            let Ok(mut job) = job else { return };
            if self.check().is_ok() {
                let t = &self.files[job.file];
                if let Err(e) = write_direct(&t.file, job.offset, &mut job.buf, job.len) {
                    self.fail(Error::io(&t.path, e));
                }
            }
            if let Ok(mut p) = self.pool.lock() {
                p.push(job.buf);
            }
        }
    }
}

/// Creates `path` for writing, with `O_DIRECT` when `direct` and the file system takes it;
/// returns whether it did.
fn open(path: &Path, direct: bool) -> std::io::Result<(File, bool)> {
    use std::os::unix::fs::OpenOptionsExt;
    let mut o = std::fs::OpenOptions::new();
    o.write(true).create(true).truncate(true);
    if direct {
        match o.clone().custom_flags(libc::O_DIRECT).open(path) {
            Ok(f) => return Ok((f, true)),
            Err(e) if e.raw_os_error() == Some(libc::EINVAL) => {}
            Err(e) => return Err(e),
        }
    }
    Ok((o.open(path)?, false))
}

/// Writes the first `n` bytes of `buf` at `offset`, padded with zeros to the alignment. If
/// the file system refuses the direct write, the descriptor's `O_DIRECT` is cleared and the
/// `n` bytes are written buffered (later blocks of the file then are too).
fn write_direct(file: &File, offset: u64, buf: &mut Buffer, n: usize) -> std::io::Result<()> {
    let padded = n.next_multiple_of(ALIGN);
    let bytes = buf.bytes();
    bytes[n..padded].fill(0);
    match file.write_all_at(&bytes[..padded], offset) {
        Err(e) if e.raw_os_error() == Some(libc::EINVAL) => {
            clear_direct(file)?;
            file.write_all_at(&bytes[..n], offset)
        }
        r => r,
    }
}

/// Clears `O_DIRECT` on `file`'s descriptor.
fn clear_direct(file: &File) -> std::io::Result<()> {
    use std::os::fd::AsRawFd;
    let fd = file.as_raw_fd();
    // SAFETY: fcntl on a descriptor this process holds open, reading and setting its flags.
    let rc = unsafe {
        let flags = libc::fcntl(fd, libc::F_GETFL);
        if flags < 0 {
            flags
        } else {
            libc::fcntl(fd, libc::F_SETFL, flags & !libc::O_DIRECT)
        }
    };
    if rc < 0 {
        Err(std::io::Error::last_os_error())
    } else {
        Ok(())
    }
}

/// Writes every file of `files` — (path, its byte pieces in order) — in full: the pieces put
/// one after another into a [`StreamWriter`].
pub fn write_files(files: &[(PathBuf, &[Cow<[u8]>])]) -> Result<()> {
    let lens: Vec<(PathBuf, u64)> = files
        .iter()
        .map(|(p, pieces)| (p.clone(), pieces.iter().map(|b| b.len() as u64).sum()))
        .collect();
    let w = StreamWriter::create(&lens)?;
    for (i, (_, pieces)) in files.iter().enumerate() {
        let mut offset = 0u64;
        for p in pieces.iter() {
            w.put(i, offset, p)?;
            offset += p.len() as u64;
        }
    }
    w.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pattern(n: usize) -> Vec<u8> {
        (0..n).map(|i| (i * 7 % 251) as u8).collect()
    }

    /// Files of odd lengths, pieces crossing block boundaries, direct and buffered: the bytes
    /// on disk are the pieces concatenated; a rewrite into a longer file truncates it.
    #[test]
    fn files_hold_their_pieces_concatenated() {
        let dir = tempfile::tempdir().unwrap();
        let big = pattern(BLOCK * 3 + 12_345);
        let small = b"header of 17 byte".to_vec();
        let cases: Vec<(PathBuf, Vec<Cow<[u8]>>)> = vec![
            (
                dir.path().join("a"),
                vec![
                    Cow::Borrowed(&small[..]),
                    Cow::Borrowed(&big[..]),
                    Cow::Borrowed(b"!"),
                ],
            ),
            (dir.path().join("b"), vec![Cow::Borrowed(&small[..])]),
            (dir.path().join("c"), vec![Cow::Borrowed(&big[..BLOCK * 3])]),
            (dir.path().join("d"), vec![]),
        ];
        for _ in 0..2 {
            let files: Vec<(PathBuf, &[Cow<[u8]>])> =
                cases.iter().map(|(p, v)| (p.clone(), &v[..])).collect();
            write_files(&files).unwrap();
            for (p, pieces) in &cases {
                let want: Vec<u8> = pieces.concat();
                assert!(std::fs::read(p).unwrap() == want, "{}", p.display());
            }
        }
        let short = [(dir.path().join("a"), &[Cow::Borrowed(&small[..])][..])];
        write_files(&short).unwrap();
        assert_eq!(std::fs::read(dir.path().join("a")).unwrap(), small);
    }

    /// Pieces put out of order, from several threads, into two large files (as the map's
    /// slabs reach a `.npy` and the `.vti` at once): the files are exact.
    #[test]
    fn pieces_in_any_order_from_any_thread() {
        let dir = tempfile::tempdir().unwrap();
        let data = [pattern(DIRECT_MIN as usize + 777), pattern(BLOCK * 5 + 3)];
        let paths = [dir.path().join("x"), dir.path().join("y")];
        let w = StreamWriter::create(&[
            (paths[0].clone(), data[0].len() as u64),
            (paths[1].clone(), data[1].len() as u64),
        ])
        .unwrap();
        // Chunks of 1 MiB + 1 byte, interleaved between the files and taken backwards.
        let chunk = (1 << 20) + 1;
        let mut pieces: Vec<(usize, usize)> = (0..2)
            .flat_map(|f| (0..data[f].len()).step_by(chunk).map(move |o| (f, o)))
            .collect();
        pieces.reverse();
        std::thread::scope(|s| {
            for part in pieces.chunks(pieces.len().div_ceil(3)) {
                let (w, data) = (&w, &data);
                s.spawn(move || {
                    for &(f, o) in part {
                        let end = (o + chunk).min(data[f].len());
                        w.put(f, o as u64, &data[f][o..end]).unwrap();
                    }
                });
            }
        });
        w.finish().unwrap();
        for (p, d) in paths.iter().zip(&data) {
            assert!(std::fs::read(p).unwrap() == *d, "{}", p.display());
        }
    }

    /// A file not given all its bytes is an error at `finish` (direct or buffered), and
    /// bytes past its end at `put`.
    #[test]
    fn missing_or_excess_bytes_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("z");
        let w = StreamWriter::create(&[(p.clone(), DIRECT_MIN)]).unwrap();
        w.put(0, 0, &pattern(100)).unwrap();
        assert!(w.put(0, DIRECT_MIN - 1, b"ab").is_err());
        let e = w.finish().unwrap_err().to_string();
        assert!(e.contains("was given 100 of its"), "{e}");
        // The same for a small (buffered) file.
        let w = StreamWriter::create(&[(p.clone(), 10)]).unwrap();
        w.put(0, 0, b"abc").unwrap();
        let e = w.finish().unwrap_err().to_string();
        assert!(e.contains("was given 3 of its 10 bytes"), "{e}");
    }

    /// A descriptor whose `O_DIRECT` is cleared writes unaligned bytes (the fallback path).
    #[test]
    fn cleared_direct_takes_unaligned_writes() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("f");
        let (f, _) = open(&p, true).unwrap();
        clear_direct(&f).unwrap();
        f.write_all_at(b"xyz", 3).unwrap();
        drop(f);
        assert_eq!(std::fs::read(&p).unwrap(), b"\0\0\0xyz");
    }
}
