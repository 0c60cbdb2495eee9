//! Shared helpers for the integration tests: a small deterministic PRNG and position samplers.
#![allow(dead_code)]

pub mod program;

use wsmap::model::{Design, Mechanism};
use wsmap::physics::Vec3;

/// SplitMix64: deterministic, dependency-free random numbers for reproducible tests.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform on the unit sphere.
    pub fn unit(&mut self) -> Vec3 {
        loop {
            let v = Vec3::new(
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
            );
            let n = v.norm();
            if n > 1e-3 && n <= 1.0 {
                return v / n;
            }
        }
    }
}

/// A random position inside the spring range and the swing limit of `design` (the set where
/// the reachable workspace lies), uniform in leg length and direction within the cone.
pub fn in_range_position(rng: &mut Rng, mech: &Mechanism, design: &Design) -> Vec3 {
    let leg = rng.uniform(design.leg_min(mech), design.leg_max(mech));
    let cos_min = mech.swing_cos();
    let c = rng.uniform(cos_min, 1.0);
    let s = (1.0 - c * c).sqrt();
    let phi = rng.uniform(0.0, std::f64::consts::TAU);
    Vec3::new(leg * s * phi.cos(), leg * s * phi.sin(), leg * c)
}

// ---- The real binary -------------------------------------------------------------------

use std::ffi::OsStr;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The Slurm and Kubernetes array variables (and a Slurm step's tasks and GPUs) a test must
/// not inherit from the machine.
pub const ARRAY_VARS: [&str; 12] = [
    "SLURM_STEP_NUM_TASKS",
    "SLURM_PROCID",
    "SLURM_JOB_GPUS",
    "SLURM_STEP_GPUS",
    "CUDA_VISIBLE_DEVICES",
    "ROCR_VISIBLE_DEVICES",
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_MAX",
    "SLURM_ARRAY_TASK_STEP",
    "SLURM_ARRAY_TASK_COUNT",
    "JOB_COMPLETION_INDEX",
];

/// `wsmap ARGS` in `dir`, with stdout and stderr captured and no array variables inherited.
pub fn command<S: AsRef<OsStr>>(args: &[S], dir: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_wsmap"));
    c.args(args)
        .current_dir(dir)
        .env("XDG_RUNTIME_DIR", "/tmp")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    for k in ARRAY_VARS {
        c.env_remove(k);
    }
    c
}

/// Runs `wsmap ARGS` in `dir` to the end.
pub fn wsmap<S: AsRef<OsStr>>(args: &[S], dir: &Path) -> Output {
    command(args, dir).output().unwrap()
}

/// Runs `wsmap ARGS` in `dir` with extra environment variables.
pub fn wsmap_env<S: AsRef<OsStr>, V: AsRef<OsStr>>(
    args: &[S],
    dir: &Path,
    env: &[(&str, V)],
) -> Output {
    let mut c = command(args, dir);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}

/// Runs `wsmap ARGS` in `dir` with `input` on its stdin (a binary that exits before reading
/// it, on bad input, is not an error).
pub fn wsmap_stdin<S: AsRef<OsStr>>(args: &[S], input: &str, dir: &Path) -> Output {
    use std::io::Write;
    let mut child = command(args, dir).stdin(Stdio::piped()).spawn().unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let _ = stdin.write_all(input.as_bytes());
    drop(stdin);
    child.wait_with_output().unwrap()
}

/// Runs with a wall-clock limit; a process still running then is killed and the test fails.
pub fn wsmap_limited<S: AsRef<OsStr> + std::fmt::Debug>(
    args: &[S],
    dir: &Path,
    limit: Duration,
) -> Output {
    let mut child = command(args, dir).spawn().unwrap();
    let start = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return child.wait_with_output().unwrap();
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("wsmap {args:?} still running after {limit:?} (a hang)");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Bytes as text (lossy).
pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// The run succeeded (else its stderr is the failure message).
pub fn ok(o: &Output) {
    assert!(o.status.success(), "{}", text(&o.stderr));
}

/// The run was refused as the brief requires: exit status 2 and one stderr line containing
/// `needle`; returns that line.
pub fn refused(o: &Output, needle: &str) -> String {
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    assert!(err.contains(needle), "`{needle}` not in: {err}");
    err
}

/// The names in a folder, sorted.
pub fn entries(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// A `.npy` file read by `npyz` (not by wsmap's writer's twin): dtype, shape, the values.
pub fn read_npy<T: npyz::Deserialize>(path: &Path) -> (String, Vec<usize>, Vec<T>) {
    let bytes = std::fs::read(path).unwrap();
    let f = npyz::NpyFile::new(&bytes[..]).unwrap();
    let descr = match f.dtype() {
        npyz::DType::Plain(t) => t.to_string(),
        other => panic!("{}: not a plain array: {other:?}", path.display()),
    };
    let shape = f.shape().iter().map(|&d| d as usize).collect();
    (descr, shape, f.into_vec::<T>().unwrap())
}

// ---- Backends ----------------------------------------------------------------------------

/// The GPU backend; without one, a failure under `WSMAP_REQUIRE_GPU` (set by `.ci/run`, so GPU
/// tests never skip silently in CI), else None with a loud "GPU … SKIPPED" line naming `what`.
pub fn gpu_or_skip(what: &str) -> Option<wsmap::backend::gpu::GpuBackend> {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        std::env::set_var("XDG_RUNTIME_DIR", "/tmp");
    }
    match wsmap::backend::gpu::GpuBackend::new() {
        Ok(g) => Some(g),
        Err(e) if std::env::var_os("WSMAP_REQUIRE_GPU").is_some() => {
            panic!("WSMAP_REQUIRE_GPU is set but no GPU ({what}): {e}")
        }
        Err(e) => {
            eprintln!(
                "GPU PART SKIPPED ({what}; set WSMAP_REQUIRE_GPU=1 to make this a failure): {e}"
            );
            None
        }
    }
}

/// Every backend a behaviour test runs its one body over, named: the CPU (f64 reference), and
/// the GPU (f32) where there is one ([`gpu_or_skip`]).
pub fn backends(what: &str) -> Vec<(&'static str, Box<dyn wsmap::backend::Backend>)> {
    let mut v: Vec<(&'static str, Box<dyn wsmap::backend::Backend>)> =
        vec![("cpu", Box::new(wsmap::backend::cpu::CpuBackend::new()))];
    if let Some(g) = gpu_or_skip(what) {
        v.push(("gpu", Box::new(g)));
    }
    v
}

/// Runs every `wsmap …` line of the README's code blocks under `heading` (up to the next
/// `## `) in `dir`, where `examples` links to the project's examples, as a user would type them
/// (a trailing ` # comment` dropped); each must succeed. Returns how many ran.
pub fn run_readme_section(heading: &str, dir: &Path) -> usize {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let start = readme.find(heading).expect("README section");
    let section = &readme[start..];
    let section = &section[..section[3..].find("\n## ").map_or(section.len(), |i| i + 3)];
    std::os::unix::fs::symlink(
        concat!(env!("CARGO_MANIFEST_DIR"), "/examples"),
        dir.join("examples"),
    )
    .unwrap();
    let mut ran = 0;
    let mut in_block = false;
    for line in section.lines() {
        if line.starts_with("```") {
            in_block = !in_block;
            continue;
        }
        let Some(cmd) = line.strip_prefix("wsmap ").filter(|_| in_block) else {
            continue;
        };
        let cmd = cmd.split(" #").next().unwrap();
        let args: Vec<&str> = cmd.split_whitespace().collect();
        let o = wsmap(&args, dir);
        assert!(o.status.success(), "wsmap {cmd}: {}", text(&o.stderr));
        ran += 1;
    }
    ran
}
