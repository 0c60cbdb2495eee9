//! Compute backends: the CPU (rayon over the f64 reference) and the GPU (wgpu, WGSL f32).
//!
//! Both split the work the same way: design-independent pose terms once per position, then a
//! few multiply-adds per (position, candidate) pair.

pub mod cpu;

use crate::error::Result;
use crate::model::{Design, Mechanism, Requirements};
use crate::physics::{Directions, PoseEval, Vec3};
use serde::Serialize;

/// `--backend auto|gpu|cpu`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BackendChoice {
    /// The GPU when an adapter and device can be had, else the CPU (says which on stderr).
    Auto,
    /// wgpu compute shaders (f32); fails when no adapter or device can be had.
    Gpu,
    /// The f64 reference on all cores (rayon); never touches wgpu.
    Cpu,
}

/// What ran a computation, recorded in every output manifest.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BackendInfo {
    /// `cpu` or `gpu`.
    pub kind: &'static str,
    /// Human description: thread count for the CPU, adapter name for the GPU.
    pub name: String,
    /// Floating-point precision of the arithmetic (`f64` or `f32`).
    pub precision: &'static str,
    /// Adapter details (backend, device type, driver) for the GPU.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub adapter: Option<serde_json::Value>,
}

/// One batch: every design at every position.
#[derive(Clone, Copy, Debug)]
pub struct EvalJob<'a> {
    pub mech: &'a Mechanism,
    pub req: &'a Requirements,
    pub dirs: &'a Directions,
    pub designs: &'a [Design],
    pub points: &'a [Vec3],
}

/// A compute backend.
pub trait Backend {
    fn info(&self) -> BackendInfo;

    /// Evaluates every design at every position; the result is candidate-major:
    /// index `c * points.len() + j` holds design `c` at position `j`.
    fn evaluate(&mut self, job: &EvalJob) -> Result<Vec<PoseEval>>;
}

/// Chooses the backend for `choice`; with `auto`, says on stderr (unless `quiet`) which one it
/// chose and why.
pub fn select(choice: BackendChoice, quiet: bool) -> Result<Box<dyn Backend>> {
    match choice {
        BackendChoice::Cpu => Ok(Box::new(cpu::CpuBackend::new())),
        BackendChoice::Gpu => Err(crate::error::Error::gpu(
            "this build has no GPU backend yet; use --backend cpu",
        )),
        BackendChoice::Auto => {
            let b = cpu::CpuBackend::new();
            if !quiet {
                eprintln!(
                    "wsmap: backend auto: using {} (no GPU backend in this build)",
                    b.info().name
                );
            }
            Ok(Box::new(b))
        }
    }
}
