//! wsmap: workspace maps and spring design for the 3-DOF translational cable-driven parallel
//! robot of ZHU et al. 2021 (see `docs/MODEL.md` for the model).
//!
//! - [`model`]: mechanism parameters, designs, requirements, the TOML configuration;
//! - [`physics`]: the f64 reference equations (the single source of truth);
//! - [`workspace`]: direction sets, grids, the task workspace, paths and the "why" diagnosis;
//! - [`backend`]: CPU (rayon) and GPU (wgpu) batch evaluation;
//! - [`map`], [`sweep`], [`traj`], [`eval`]: the commands, each plan → compute → write; [`paper`]
//!   composes them;
//! - [`cli`]: flags (the only module that sees clap), [`ui`]: messages and the shared output tail.
//!
//! See `docs/ARCHITECTURE.md`.

pub mod backend;
pub mod bench;
pub mod cli;
pub mod error;
pub mod eval;
pub mod io;
pub mod map;
pub mod mesh;
pub mod model;
pub mod num;
pub mod paper;
pub mod physics;
pub mod progress;
pub mod render;
pub mod request;
pub mod schema;
mod simd;
pub mod sweep;
#[cfg(test)]
mod testing;
pub mod threads;
pub mod traj;
pub mod ui;
pub mod vec3;
pub mod why;
pub mod workspace;

pub use error::{Error, Result};
