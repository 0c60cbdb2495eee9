//! Tension programs solved by clarabel, here in the tests: an independent reference for
//! hyperplane shifting and the least-norm distribution, in any wrench dimension.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};

/// What the program asks of the tensions t ∈ [f_min, f_max]ⁿ.
pub enum Goal<'a> {
    /// Any t with W t = rhs.
    Feasible,
    /// The largest s with W t − s · `extra` = rhs (s appended to the answer).
    Maximise(&'a [f64]),
    /// The least 2-norm t with W t = rhs.
    LeastNorm,
}

/// Solves `goal` for the cables' wrenches `w` (the columns of W, each of rhs's dimension) in
/// the box [`fmin`, `fmax`]: the tensions (and s for [`Goal::Maximise`]), `None` when
/// infeasible.
pub fn tension_program(
    w: &[Vec<f64>],
    rhs: &[f64],
    fmin: f64,
    fmax: f64,
    goal: Goal,
) -> Option<Vec<f64>> {
    let (n, dim) = (w.len(), rhs.len());
    let vars = n + usize::from(matches!(goal, Goal::Maximise(_)));
    let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
    for r in 0..dim {
        for (k, wk) in w.iter().enumerate() {
            rows.push(r);
            cols.push(k);
            vals.push(wk[r]);
        }
        if let Goal::Maximise(extra) = goal {
            rows.push(r);
            cols.push(n);
            vals.push(-extra[r]);
        }
    }
    let mut b = rhs.to_vec();
    for k in 0..n {
        // t_k ≤ f_max and −t_k ≤ −f_min.
        rows.extend([dim + 2 * k, dim + 1 + 2 * k]);
        cols.extend([k, k]);
        vals.extend([1.0, -1.0]);
        b.extend([fmax, -fmin]);
    }
    let a = CscMatrix::new_from_triplets(dim + 2 * n, vars, rows, cols, vals);
    let (p, mut q) = match goal {
        Goal::LeastNorm => (
            CscMatrix::new_from_triplets(n, n, (0..n).collect(), (0..n).collect(), vec![1.0; n]),
            vec![0.0; n],
        ),
        _ => (CscMatrix::zeros((vars, vars)), vec![0.0; vars]),
    };
    if matches!(goal, Goal::Maximise(_)) {
        q[n] = -1.0;
    }
    let cones = [ZeroConeT(dim), NonnegativeConeT(2 * n)];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .build()
        .unwrap();
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).unwrap();
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Some(solver.solution.x.clone()),
        _ => None,
    }
}
