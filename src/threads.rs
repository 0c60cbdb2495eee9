//! How many worker threads the CPU work runs on: `RAYON_NUM_THREADS`, else the CPUs Slurm
//! gave the task (`SLURM_CPUS_PER_TASK`; Slurm's `task/none` plugin does not pin a task, so
//! its affinity mask still shows every core), else the CPUs this process may run on (the
//! affinity mask and cgroup quota, via `std::thread::available_parallelism`).

use crate::error::{Error, Result};

/// The thread count and where it came from.
pub fn choose(env: &dyn Fn(&str) -> Option<String>) -> Result<(usize, &'static str)> {
    for (var, what) in [
        ("RAYON_NUM_THREADS", "RAYON_NUM_THREADS"),
        ("SLURM_CPUS_PER_TASK", "SLURM_CPUS_PER_TASK"),
    ] {
        if let Some(v) = env(var) {
            return match v.trim().parse::<usize>() {
                Ok(n) if n >= 1 => Ok((n, what)),
                _ => Err(Error::input(format!("{var}={v}: not a whole number ≥ 1"))),
            };
        }
    }
    let n = std::thread::available_parallelism().map_or(1, |n| n.get());
    Ok((n, "affinity mask"))
}

/// Sets up rayon's global pool once, before any work.
pub fn configure() -> Result<usize> {
    let (n, _) = choose(&|k| std::env::var(k).ok())?;
    // A second call (tests, the Python module) finds the pool built; that is fine.
    let _ = rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build_global();
    Ok(rayon::current_num_threads())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slurm_cpus_are_respected_and_bad_values_refused() {
        let env = |k: &str| (k == "SLURM_CPUS_PER_TASK").then(|| "3".to_string());
        assert_eq!(choose(&env).unwrap(), (3, "SLURM_CPUS_PER_TASK"));
        let env = |k: &str| (k == "SLURM_CPUS_PER_TASK").then(|| "zero".to_string());
        assert!(choose(&env).is_err());
        let env = |k: &str| (k == "RAYON_NUM_THREADS").then(|| "0".to_string());
        assert!(choose(&env).is_err());
        assert!(choose(&|_| None).unwrap().0 >= 1);
    }
}
