//! How many worker threads the CPU work runs on: `RAYON_NUM_THREADS`, else the CPUs Slurm
//! gave the task (`SLURM_CPUS_PER_TASK`; Slurm's `task/none` plugin does not pin a task, so
//! its affinity mask still shows every core), else the CPUs this process may run on (the
//! affinity mask and cgroup quota, via `std::thread::available_parallelism`).

use crate::error::{Error, Result};

/// The thread count, where it came from, and the count asked for when that was more than
/// the `cpus` this process may run on (capped to them: more threads than CPUs only contend —
/// `SLURM_CPUS_PER_TASK=100000` once hung a tiny sweep, `RAYON_NUM_THREADS=5000` took 48 s).
pub fn choose(
    env: &dyn Fn(&str) -> Option<String>,
    cpus: usize,
) -> Result<(usize, &'static str, Option<usize>)> {
    for (var, what) in [
        ("RAYON_NUM_THREADS", "RAYON_NUM_THREADS"),
        ("SLURM_CPUS_PER_TASK", "SLURM_CPUS_PER_TASK"),
    ] {
        if let Some(v) = env(var) {
            return match v.trim().parse::<usize>() {
                Ok(n) if n > cpus => Ok((cpus, what, Some(n))),
                Ok(n) if n >= 1 => Ok((n, what, None)),
                _ => Err(Error::input(format!("{var}={v}: not a whole number ≥ 1"))),
            };
        }
    }
    Ok((cpus, "affinity mask", None))
}

/// The CPUs this process may run on (affinity mask and cgroup quota).
pub fn cpus() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Sets up rayon's global pool once, before any work; says so when a thread count asked for
/// is capped at the CPUs.
pub fn configure() -> Result<usize> {
    let cpus = cpus();
    let (n, what, asked) = choose(&|k| std::env::var(k).ok(), cpus)?;
    if let Some(asked) = asked {
        eprintln!(
            "wsmap: warning: {what}={asked} is more than the {cpus} CPUs this process may run \
                on; using {n} threads"
        );
    }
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
        assert_eq!(choose(&env, 8).unwrap(), (3, "SLURM_CPUS_PER_TASK", None));
        let env = |k: &str| (k == "SLURM_CPUS_PER_TASK").then(|| "zero".to_string());
        assert!(choose(&env, 8).is_err());
        let env = |k: &str| (k == "RAYON_NUM_THREADS").then(|| "0".to_string());
        assert!(choose(&env, 8).is_err());
        assert_eq!(choose(&|_| None, 4).unwrap().0, 4);
        // More than the CPUs: capped, and the count asked for kept for the warning.
        let env = |k: &str| (k == "SLURM_CPUS_PER_TASK").then(|| "100000".to_string());
        assert_eq!(
            choose(&env, 2).unwrap(),
            (2, "SLURM_CPUS_PER_TASK", Some(100000))
        );
        let env = |k: &str| (k == "RAYON_NUM_THREADS").then(|| "5000".to_string());
        assert_eq!(
            choose(&env, 16).unwrap(),
            (16, "RAYON_NUM_THREADS", Some(5000))
        );
    }
}
