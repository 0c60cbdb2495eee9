//! Trajectories, inverse and forward dynamics (MODEL.md §8–9, paper eq. 28–44).

pub mod path;
