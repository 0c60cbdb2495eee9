//! `wsmap._native`: the wsmap library's commands for Python, over the same plans, validation
//! and backends as the CLI (no physics here). The public API, with its defaults and
//! docstrings, is `pysrc/wsmap/__init__.py`; these functions take every argument explicitly.
//!
//! Every computation runs with the GIL released; arrays are handed to numpy without a copy
//! (`into_pyarray` takes the Vec); an error raises `ValueError` with the CLI's one-line
//! message, and a panic is caught and raised as `ValueError` too, never unwinding into Python.

use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::panic::AssertUnwindSafe;
use std::path::PathBuf;
use wsmap::backend::{self, BackendChoice};
use wsmap::physics::spatial::Orientation;
use wsmap::physics::Vec3;
use wsmap::request::{
    ConfigSource, DirectionsRequest, MapRequest, ModelRequest, SweepRequest, TrajRequest,
};
use wsmap::ui::RunOptions;

/// Runs `f` without the GIL; its error or panic becomes `ValueError`.
fn compute<T: Send>(py: Python<'_>, f: impl FnOnce() -> wsmap::Result<T> + Send) -> PyResult<T> {
    let r = py.detach(|| std::panic::catch_unwind(AssertUnwindSafe(f)));
    // A Ctrl-C that came while wsmap computed: KeyboardInterrupt, as for any Python call.
    py.check_signals()?;
    match r {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(PyValueError::new_err(e.to_string())),
        Err(p) => {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown".into());
            Err(PyValueError::new_err(format!(
                "internal error (please report): {msg}"
            )))
        }
    }
}

/// One column of `items` as a 1-D numpy array (the Vec is handed over, not copied).
fn column<'py, T, E: numpy::Element>(
    py: Python<'py>,
    items: &[T],
    f: impl Fn(&T) -> E,
) -> Bound<'py, numpy::PyArray1<E>> {
    items.iter().map(f).collect::<Vec<E>>().into_pyarray(py)
}

fn backend_choice(name: &str) -> PyResult<BackendChoice> {
    match name.to_ascii_lowercase().as_str() {
        "auto" => Ok(BackendChoice::Auto),
        "gpu" => Ok(BackendChoice::Gpu),
        "cpu" => Ok(BackendChoice::Cpu),
        _ => Err(PyValueError::new_err(format!(
            "invalid value '{name}' for 'backend' [possible values: auto, gpu, cpu]"
        ))),
    }
}

/// How deep a config dict may nest (the file's tables are two deep): a dict or list that
/// contains itself would otherwise recurse until the stack overflows.
const CONFIG_DEPTH: usize = 16;

/// A Python value of a config dict as TOML.
fn to_toml(v: &Bound<'_, PyAny>, key: &str) -> PyResult<toml::Value> {
    to_toml_at(v, key, 0)
}

fn to_toml_at(v: &Bound<'_, PyAny>, key: &str, depth: usize) -> PyResult<toml::Value> {
    if depth > CONFIG_DEPTH {
        return Err(PyValueError::new_err(format!(
            "config: `{key}` nests more than {CONFIG_DEPTH} levels (a dict or list that contains itself?)"
        )));
    }
    if v.is_instance_of::<PyBool>() {
        Ok(toml::Value::Boolean(v.extract()?))
    } else if v.is_instance_of::<PyInt>() {
        Ok(toml::Value::Integer(v.extract()?))
    } else if v.is_instance_of::<PyFloat>() {
        Ok(toml::Value::Float(v.extract()?))
    } else if v.is_instance_of::<PyString>() {
        Ok(toml::Value::String(v.extract()?))
    } else if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::map::Map::new();
        for (k, x) in d.iter() {
            let k: String = k.extract().map_err(|_| {
                PyValueError::new_err(format!("config: key in `{key}` is not a string"))
            })?;
            let sub = if key.is_empty() {
                k.clone()
            } else {
                format!("{key}.{k}")
            };
            t.insert(k, to_toml_at(&x, &sub, depth + 1)?);
        }
        Ok(toml::Value::Table(t))
    } else if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = v.try_iter()?.collect::<PyResult<_>>()?;
        Ok(toml::Value::Array(
            items
                .iter()
                .map(|x| to_toml_at(x, key, depth + 1))
                .collect::<PyResult<_>>()?,
        ))
    } else {
        Err(PyValueError::new_err(format!(
            "config: `{key}` has a value TOML cannot hold ({})",
            v.get_type().name()?
        )))
    }
}

/// The mechanism parameters Python takes as keyword arguments, by their config-file names.
const MECHANISM_KEYS: [&str; 7] = [
    "base_radius",
    "platform_radius",
    "mass",
    "rod_length",
    "gravity",
    "swing_limit_deg",
    "compression_limit",
];

/// The model flags from the Python arguments (`None` = not given, as an absent CLI flag);
/// `mech`: mechanism parameters by their config-file names (as the CLI's `--mass` …).
fn common(
    accel: Option<String>,
    fmin: Option<f64>,
    fmax: Option<f64>,
    config_path: Option<String>,
    config: Option<&Bound<'_, PyDict>>,
    mech: Option<&Bound<'_, PyDict>>,
) -> PyResult<ModelRequest> {
    let mut m = [None; 7];
    if let Some(d) = mech {
        for (key, value) in d.iter() {
            let key: String = key.extract()?;
            let Some(i) = MECHANISM_KEYS.iter().position(|k| *k == key) else {
                return Err(PyValueError::new_err(format!(
                    "{key}=: not a mechanism parameter (one of {})",
                    MECHANISM_KEYS.join(", ")
                )));
            };
            if !value.is_none() {
                m[i] = Some(value.extract::<f64>().map_err(|_| {
                    PyValueError::new_err(format!("{key}={value}: must be a number"))
                })?);
            }
        }
    }
    let accel = accel
        .map(|a| {
            a.parse().map_err(|e: String| {
                PyValueError::new_err(format!("invalid value '{a}' for 'accel': {e}"))
            })
        })
        .transpose()?;
    let config = match (config_path, config) {
        (Some(p), _) => Some(ConfigSource::File(PathBuf::from(p))),
        (None, Some(d)) => Some(ConfigSource::Toml(
            toml::to_string(&to_toml(d.as_any(), "")?)
                .map_err(|e| PyValueError::new_err(format!("config: {e}")))?,
        )),
        (None, None) => None,
    };
    Ok(ModelRequest {
        config,
        accel,
        fmin,
        fmax,
        base_radius: m[0],
        platform_radius: m[1],
        mass: m[2],
        rod_length: m[3],
        gravity: m[4],
        swing_limit: m[5],
        compression_limit: m[6],
        ..Default::default()
    })
}

/// `None` (exact), a count (Fibonacci directions), or an (M, 3) array of directions.
fn directions(
    n: Option<usize>,
    list: Option<PyReadonlyArray2<'_, f64>>,
) -> PyResult<DirectionsRequest> {
    Ok(match (list, n) {
        (Some(a), _) => DirectionsRequest::List(rows3(&a, "directions")?),
        (None, Some(n)) => DirectionsRequest::Count(n),
        (None, None) => DirectionsRequest::Exact,
    })
}

fn rows3(a: &PyReadonlyArray2<'_, f64>, what: &str) -> PyResult<Vec<Vec3>> {
    let v = a.as_array();
    if v.ncols() != 3 {
        return Err(PyValueError::new_err(format!(
            "{what}: expected an (N, 3) array, got shape ({}, {})",
            v.nrows(),
            v.ncols()
        )));
    }
    Ok(v.rows()
        .into_iter()
        .map(|r| Vec3::new(r[0], r[1], r[2]))
        .collect())
}

/// An (N, 3) array of positions, refused (ValueError naming `what` and the row) where a
/// coordinate is not finite or beyond 1e9 m, as the CLI refuses such a CSV.
fn positions(a: &PyReadonlyArray2<'_, f64>, what: &str) -> PyResult<Vec<Vec3>> {
    let pts = rows3(a, what)?;
    let limit = wsmap::model::config::MAGNITUDE_LIMIT;
    if let Some((i, p)) = pts
        .iter()
        .enumerate()
        .find(|(_, p)| p.iter().any(|v| !v.is_finite() || v.abs() > limit))
    {
        let why = if p.iter().all(|v| v.is_finite()) {
            "a coordinate beyond 1e9 m; results would overflow"
        } else {
            "not a finite number"
        };
        return Err(PyValueError::new_err(format!(
            "{what}[{i}] = ({}, {}, {}): {why}",
            wsmap::num::readable(p.x),
            wsmap::num::readable(p.y),
            wsmap::num::readable(p.z)
        )));
    }
    Ok(pts)
}

fn run_args(backend: BackendChoice) -> RunOptions {
    RunOptions {
        backend,
        quiet: true,
        json: false,
        force: false,
    }
}

/// Candidate values as the CLI's comma list (shortest round-trip text: exact).
fn list_text(v: &PyReadonlyArray1<'_, f64>) -> String {
    v.as_array()
        .iter()
        .map(|&x| wsmap::io::num(x))
        .collect::<Vec<_>>()
        .join(",")
}

/// An (N, 3) array of roll, pitch, yaw (degrees), refused where an angle is not finite or
/// beyond the CLI's bound, as `--orientation` is.
fn angles(a: &PyReadonlyArray2<'_, f64>, what: &str) -> PyResult<Vec<Orientation>> {
    rows3(a, what)?
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let text = format!("{},{},{}", r.x, r.y, r.z);
            wsmap::request::parse_orientation(&text, &format!("{what}[{i}]"))
                .map_err(|e| PyValueError::new_err(e.to_string()))
        })
        .collect()
}

#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn evaluate<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    k: Option<f64>,
    ls: Option<f64>,
    accel: Option<String>,
    fmin: Option<f64>,
    fmax: Option<f64>,
    dirs_n: Option<usize>,
    dirs: Option<PyReadonlyArray2<'py, f64>>,
    config_path: Option<String>,
    config: Option<Bound<'py, PyDict>>,
    mech: Option<Bound<'py, PyDict>>,
    backend: &str,
    orientations: Option<PyReadonlyArray2<'py, f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let pts = positions(&points, "points")?;
    let orientations = orientations
        .map(|o| angles(&o, "orientation"))
        .transpose()?;
    if orientations.as_ref().is_some_and(|o| o.len() != pts.len()) {
        return Err(PyValueError::new_err(
            "orientation: expected one roll, pitch, yaw row per point (or one for all)",
        ));
    }
    let model = common(
        accel,
        fmin,
        fmax,
        config_path,
        config.as_ref(),
        mech.as_ref(),
    )?;
    let dirs = directions(dirs_n, dirs)?;
    let choice = backend_choice(backend)?;
    // `wsmap eval`'s computation: its plan, its checks, its one pipeline (eval::compute).
    let result = compute(py, move || {
        let cfg = model.config(k, ls)?;
        let rigid = cfg.cables.is_spatial();
        if orientations.is_some() {
            cfg.cables.require_spatial("orientation=")?;
        }
        let plan = wsmap::eval::EvalPlan::new(
            cfg,
            dirs.resolve()?,
            "points".into(),
            None,
            None,
            run_args(choice),
        )?;
        let o = match (rigid, orientations) {
            (true, Some(o)) => o,
            (true, None) => vec![Orientation::IDENTITY; pts.len()],
            (false, _) => Vec::new(),
        };
        let mut be = backend::select_for(choice, true, &plan.config)?;
        wsmap::eval::compute(&plan, (pts, o), be.as_mut())
    })?;
    let out = PyDict::new(py);
    if let Some(g) = &result.general {
        // The columns of `wsmap eval` for a cable robot (facet cables 1-based, 0: none).
        out.set_item("accel_max", column(py, g, |e| e.accel_max))?;
        out.set_item("reachable", column(py, g, |e| e.reachable))?;
        out.set_item("feasible", column(py, g, |e| e.feasible))?;
        if result.orientations.is_empty() {
            out.set_item("facet_i", column(py, g, |e| facet_cable(e, 0)))?;
            out.set_item("facet_j", column(py, g, |e| facet_cable(e, 1)))?;
            return Ok(out);
        }
        for n in 0..5 {
            out.set_item(
                format!("facet_{}", n + 1),
                column(py, g, |e| facet_cable(e, n)),
            )?;
        }
        out.set_item(
            "clearance",
            column(py, g, |e| e.clearance.unwrap_or(f64::NAN)),
        )?;
        if !result.tensions.is_empty() {
            for i in 0..6 {
                out.set_item(
                    format!("t{}", i + 1),
                    column(py, &result.tensions, |t| t.map_or(f64::NAN, |t| t[i])),
                )?;
            }
        }
        return Ok(out);
    }
    let e = &result.evals;
    out.set_item("leg_length", column(py, e, |e| e.leg))?;
    out.set_item("spring_force", column(py, e, |e| e.spring_force))?;
    for i in 0..3 {
        out.set_item(format!("rho{}", i + 1), column(py, e, |e| e.len[i]))?;
    }
    for i in 0..3 {
        out.set_item(format!("t{}_min", i + 1), column(py, e, |e| e.t_lo[i]))?;
    }
    for i in 0..3 {
        out.set_item(format!("t{}_max", i + 1), column(py, e, |e| e.t_hi[i]))?;
    }
    out.set_item("t_min", column(py, e, |e| e.t_min))?;
    out.set_item("t_max", column(py, e, |e| e.t_max))?;
    out.set_item("accel_max", column(py, e, |e| e.accel_max))?;
    out.set_item("reachable", column(py, e, |e| e.reachable))?;
    out.set_item("feasible", column(py, e, |e| e.feasible))?;
    Ok(out)
}

#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn sweep<'py>(
    py: Python<'py>,
    k: Option<PyReadonlyArray1<'py, f64>>,
    ls: Option<PyReadonlyArray1<'py, f64>>,
    task: Option<String>,
    grid: Option<usize>,
    min_height: Option<f64>,
    accel: Option<String>,
    fmin: Option<f64>,
    fmax: Option<f64>,
    dirs_n: Option<usize>,
    dirs: Option<PyReadonlyArray2<'py, f64>>,
    config_path: Option<String>,
    config: Option<Bound<'py, PyDict>>,
    mech: Option<Bound<'py, PyDict>>,
    backend: &str,
    axes: Option<Bound<'py, PyDict>>,
) -> PyResult<(Bound<'py, PyDict>, String)> {
    // Parameters given several values (the wrapper writes each array as the CLI's list).
    let mut axis_requests = Vec::new();
    for (key, value) in axes.iter().flat_map(|d| d.iter()) {
        let name: String = key.extract()?;
        let param = wsmap::model::param::Param::named(&name)
            .filter(|p| p.name() == name)
            .ok_or_else(|| PyValueError::new_err(format!("{name}=: not a parameter to sweep")))?;
        axis_requests.push(wsmap::request::AxisRequest {
            param,
            values: Some(wsmap::model::config::ValuesSpec::Text(value.extract()?)),
            num: None,
            step: None,
        });
    }
    let args = SweepRequest {
        axes: axis_requests,
        k: k.as_ref().map(list_text),
        k_num: None,
        k_step: None,
        ls: ls.as_ref().map(list_text),
        ls_num: None,
        ls_step: None,
        task,
        grid,
        min_height,
        refine: false,
        method: wsmap::sweep::Method::Auto,
        shard_index: None,
        shard_count: None,
        merge: None,
        allow_mixed: false,
        output: None,
        model: common(
            accel,
            fmin,
            fmax,
            config_path,
            config.as_ref(),
            mech.as_ref(),
        )?,
        dirs: directions(dirs_n, dirs)?,
        run: run_args(backend_choice(backend)?),
    };
    enum Swept {
        Seed(
            Vec<wsmap::sweep::rows::Row>,
            String,
            Vec<wsmap::sweep::design::CurvePoint>,
            Box<wsmap::sweep::SweepPlan>,
        ),
        General(
            wsmap::sweep::general::GeneralSweep,
            Option<usize>,
            serde_json::Value,
            Box<wsmap::sweep::SweepPlan>,
        ),
    }
    let swept = compute(py, move || {
        let plan = args.plan()?.plan;
        let mut be = backend::select(args.run.backend, true)?;
        if !plan.cfg.cables.is_square() {
            plan.dirs.exact_for_general_robot("directions", "swept")?;
            let s = wsmap::sweep::general::compute_over_space(
                &plan,
                be.as_mut(),
                wsmap::sweep::Method::Auto,
                &wsmap::progress::Silent,
            )?;
            let opt = wsmap::sweep::general::grid_optimum(&s.rows, plan.min_height);
            let r = wsmap::sweep::general::results(&plan, &s.rows, &s.curve);
            let results = serde_json::json!({
                "optimum_exact": r.optimum_exact,
                "no_feasible_design": r.no_feasible_design,
            });
            return Ok(Swept::General(s, opt, results, Box::new(plan)));
        }
        let n = plan.n_candidates();
        let hidden = &wsmap::progress::Silent;
        let method = wsmap::sweep::Method::Auto;
        let rows = wsmap::sweep::rows_over_space(&plan, be.as_mut(), (0, n), hidden, method)?;
        let opt = wsmap::sweep::rows::optimum(&rows, plan.min_height);
        let curve = wsmap::sweep::curve_over_space(&plan, be.as_mut())?;
        let per = plan.per_geometry();
        // A row as a dict, with its geometry's values where the sweep has axes.
        let located = |i: usize| {
            let mut j = row_json(&rows[i]);
            for (a, v) in plan.space.axes.iter().zip(plan.space.point(i / per)) {
                j[a.name.name()] = serde_json::json!(v);
            }
            j
        };
        // What summary.json says of them: the rule's optimum on the grid and with k
        // continuous, the Pareto front, why nothing is feasible.
        let results = serde_json::json!({
            "optimum": opt.map(located),
            "optimum_exact": wsmap::sweep::output::exact_optimum(&plan, &curve),
            "pareto_front": wsmap::sweep::rows::pareto_over_space(&rows, &plan.space, per)
                .into_iter()
                .map(located)
                .collect::<Vec<_>>(),
            "no_feasible_design": opt.is_none().then(|| wsmap::sweep::output::diagnose(&plan, &rows)),
        });
        Ok(Swept::Seed(
            rows,
            serde_json::to_string(&results).unwrap_or_else(|_| "null".into()),
            curve,
            Box::new(plan),
        ))
    })?;
    let (rows, optimum, curve, plan) = match swept {
        Swept::Seed(r, o, c, p) => (r, o, c, p),
        Swept::General(s, opt, exact, plan) => return general_sweep(py, s, opt, exact, &plan),
    };
    let out = PyDict::new(py);
    let dc = PyDict::new(py);
    set_axes(py, &plan, (&out, rows.len()), (&dc, curve.len()))?;
    let r = &rows;
    out.set_item("k", column(py, r, |r| r.k))?;
    out.set_item("ls", column(py, r, |r| r.ls))?;
    out.set_item("task_height", column(py, r, |r| r.task_height))?;
    // NaN where sweep.csv is empty: no task point with defined tensions.
    let usable =
        |v: f64, r: &wsmap::sweep::rows::Row| if r.no_usable_point() { f64::NAN } else { v };
    out.set_item("t_min", column(py, r, |r| usable(r.t_min, r)))?;
    out.set_item("t_max", column(py, r, |r| usable(r.t_max, r)))?;
    out.set_item("accel_min", column(py, r, |r| usable(r.accel_min, r)))?;
    out.set_item("task_reachable", column(py, r, |r| r.task_reachable))?;
    out.set_item("feasible", column(py, r, |r| r.feasible))?;
    out.set_item("n_points", column(py, r, |r| r.n_points))?;
    out.set_item("n_reachable", column(py, r, |r| r.n_reachable))?;
    out.set_item("n_feasible", column(py, r, |r| r.n_feasible))?;
    for (j, name) in ["t_min", "t_max", "accel_min"].iter().enumerate() {
        for (c, axis) in ["x", "y", "z"].iter().enumerate() {
            out.set_item(format!("{name}_{axis}"), column(py, r, |r| r.at[j][c]))?;
        }
    }
    // The exact design curve (design_curve.csv's columns; k_max +inf without f_max, NaN
    // where no k works), and the reasons.
    let c = &curve;
    dc.set_item("ls", column(py, c, |p| p.ls))?;
    dc.set_item("k_min", column(py, c, |p| p.k_min))?;
    dc.set_item("k_max", column(py, c, |p| p.k_max))?;
    dc.set_item("t_min", column(py, c, |p| p.t_min))?;
    dc.set_item("t_max", column(py, c, |p| p.t_max))?;
    dc.set_item("task_height", column(py, c, |p| p.task_height))?;
    dc.set_item("feasible", column(py, c, |p| p.feasible))?;
    dc.set_item("k_min_attained", column(py, c, |p| p.k_min_attained))?;
    dc.set_item("n_points", column(py, c, |p| p.n_points))?;
    dc.set_item("k_min_points", column(py, c, |p| p.k_min_points))?;
    for (name, at) in [("k_min", 0usize), ("k_max", 1), ("t_max", 2)] {
        for (j, axis) in ["x", "y", "z"].iter().enumerate() {
            dc.set_item(
                format!("{name}_{axis}"),
                column(py, c, |p| [p.k_min_at, p.k_max_at, p.t_max_at][at][j]),
            )?;
        }
    }
    dc.set_item(
        "reason",
        c.iter().map(|p| p.reason.clone()).collect::<Vec<String>>(),
    )?;
    out.set_item("design_curve", dc)?;
    Ok((out, optimum))
}

/// The design-space axes of a sweep into its result: `"axes"` (each varied parameter's values)
/// in `out`, and each row's (in `out`, `n_rows` of them) and each curve point's (in `curve`)
/// values of them, as sweep.csv's and design_curve.csv's leading columns.
fn set_axes(
    py: Python<'_>,
    plan: &wsmap::sweep::SweepPlan,
    (out, n_rows): (&Bound<'_, PyDict>, usize),
    (curve, n_curve): (&Bound<'_, PyDict>, usize),
) -> PyResult<()> {
    let space = &plan.space;
    let (per, nl) = (plan.per_geometry(), plan.lss.len());
    let axes = PyDict::new(py);
    for (a, axis) in space.axes.iter().enumerate() {
        let name = axis.name.name();
        axes.set_item(name, numpy::PyArray1::from_slice(py, &axis.values))?;
        let col = |n: usize, per: usize| -> Vec<f64> {
            (0..n).map(|i| space.point(i / per)[a]).collect()
        };
        out.set_item(name, numpy::PyArray1::from_vec(py, col(n_rows, per)))?;
        curve.set_item(name, numpy::PyArray1::from_vec(py, col(n_curve, nl)))?;
    }
    out.set_item("axes", axes)
}

/// A general robot's sweep: its sweep.csv columns, the optimum (a dict of them, JSON) with
/// summary.json's exact optimum and diagnosis (`results`), and the design curve
/// (design_curve.csv's columns, with "reason").
fn general_sweep<'py>(
    py: Python<'py>,
    s: wsmap::sweep::general::GeneralSweep,
    opt: Option<usize>,
    results: serde_json::Value,
    plan: &wsmap::sweep::SweepPlan,
) -> PyResult<(Bound<'py, PyDict>, String)> {
    let out = PyDict::new(py);
    let dc = PyDict::new(py);
    set_axes(py, plan, (&out, s.rows.len()), (&dc, s.curve.len()))?;
    let r = &s.rows;
    out.set_item("k", column(py, r, |r| r.k))?;
    out.set_item("ls", column(py, r, |r| r.ls))?;
    out.set_item("task_height", column(py, r, |r| r.task_height))?;
    out.set_item("accel_min", column(py, r, |r| r.accel_min))?;
    out.set_item("spring_force_max", column(py, r, |r| r.spring_force_max))?;
    out.set_item("n_points", column(py, r, |r| r.n_points as u64))?;
    out.set_item("n_reachable", column(py, r, |r| r.n_reachable as u64))?;
    out.set_item("n_feasible", column(py, r, |r| r.n_feasible as u64))?;
    out.set_item("feasible", column(py, r, |r| r.feasible))?;
    for (c, axis) in ["x", "y", "z"].iter().enumerate() {
        out.set_item(
            format!("accel_min_{axis}"),
            column(py, r, |r| r.accel_min_at[c]),
        )?;
    }
    let c = &s.curve;
    dc.set_item("ls", column(py, c, |p| p.ls))?;
    dc.set_item("k_min", column(py, c, |p| p.k_min))?;
    dc.set_item("k_max", column(py, c, |p| p.k_max))?;
    dc.set_item("spring_force_max", column(py, c, |p| p.spring_force_max))?;
    dc.set_item("k_best", column(py, c, |p| p.k_best))?;
    dc.set_item("accel_best", column(py, c, |p| p.accel_best))?;
    dc.set_item("task_height", column(py, c, |p| p.task_height))?;
    dc.set_item("feasible", column(py, c, |p| p.feasible))?;
    dc.set_item("n_points", column(py, c, |p| p.n_points as u64))?;
    dc.set_item(
        "reason",
        c.iter()
            .map(|p| p.reason.clone().unwrap_or_default())
            .collect::<Vec<String>>(),
    )?;
    out.set_item("design_curve", dc)?;
    // As summary.json: the grid's optimum, the exact one, why none is feasible (a general
    // robot's rule has no Pareto front: one objective, the peak spring force).
    let results = serde_json::json!({
        "optimum": opt.map(|i| {
            let mut j = serde_json::json!(&s.rows[i]);
            let per = plan.per_geometry();
            for (a, v) in plan.space.axes.iter().zip(plan.space.point(i / per)) {
                j[a.name.name()] = serde_json::json!(v);
            }
            j
        }),
        "optimum_exact": results["optimum_exact"],
        "pareto_front": serde_json::Value::Null,
        "no_feasible_design": results["no_feasible_design"],
    });
    Ok((
        out,
        serde_json::to_string(&results).unwrap_or_else(|_| "null".into()),
    ))
}

/// A sweep row as the optimum dict (the `sweep.csv` columns).
fn row_json(r: &wsmap::sweep::rows::Row) -> serde_json::Value {
    let xyz = |v: &Vec3| serde_json::json!([v.x, v.y, v.z]);
    serde_json::json!({
        "k": r.k, "ls": r.ls, "task_height": r.task_height, "t_min": r.t_min, "t_max": r.t_max,
        "accel_min": r.accel_min, "task_reachable": r.task_reachable, "feasible": r.feasible,
        "n_points": r.n_points, "n_reachable": r.n_reachable, "n_feasible": r.n_feasible,
        "t_min_at": xyz(&r.at[0]), "t_max_at": xyz(&r.at[1]), "accel_min_at": xyz(&r.at[2]),
    })
}

#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn map<'py>(
    py: Python<'py>,
    k: Option<f64>,
    ls: Option<f64>,
    grid: usize,
    accel: Option<String>,
    fmin: Option<f64>,
    fmax: Option<f64>,
    dirs_n: Option<usize>,
    dirs: Option<PyReadonlyArray2<'py, f64>>,
    config_path: Option<String>,
    config: Option<Bound<'py, PyDict>>,
    mech: Option<Bound<'py, PyDict>>,
    backend: &str,
    bbox: Option<String>,
    orientation: Option<String>,
    orientations: Option<String>,
    tilt: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let args = MapRequest {
        grid,
        slice_res: 200,
        bbox,
        output: None,
        mesh: "none".into(),
        views: 0,
        orientation,
        orientations: orientations.map(PathBuf::from),
        tilt,
        model: common(
            accel,
            fmin,
            fmax,
            config_path,
            config.as_ref(),
            mech.as_ref(),
        )?,
        k,
        ls,
        dirs: directions(dirs_n, dirs)?,
        run: run_args(backend_choice(backend)?),
    };
    enum Mapped {
        Seed(wsmap::map::Fields),
        General(wsmap::map::general::GeneralFields),
    }
    let mapped = compute(py, move || {
        let plan = args.plan()?;
        let mut be = backend::select_for(plan.run.backend, true, &plan.config)?;
        if !plan.config.cables.is_square() {
            // A general cable robot: the exact capability and the flags (as its .npy files).
            let grid = plan.grid;
            return Ok(Mapped::General(wsmap::map::general::evaluate(
                be.as_mut(),
                &plan,
                &grid,
            )?));
        }
        Ok(Mapped::Seed(wsmap::map::evaluate_fields(
            be.as_mut(),
            &plan.config,
            &plan.dirs,
            &plan.grid,
            &wsmap::progress::Silent,
        )?))
    })?;
    let fields = match mapped {
        Mapped::Seed(f) => f,
        Mapped::General(f) => return general_map(py, f),
    };
    let g = fields.grid;
    let [nx, ny, nz] = g.dims;
    let shape = (nz, ny, nx);
    let out = PyDict::new(py);
    let vols = PyDict::new(py);
    vols.set_item("reachable", fields.volume(&fields.reachable))?;
    vols.set_item("static_feasible", fields.volume(&fields.static_feasible))?;
    vols.set_item("feasible", fields.volume(&fields.feasible))?;
    for (a, name) in ["x", "y", "z"].iter().enumerate() {
        out.set_item(*name, g.axis(a).into_pyarray(py))?;
    }
    let f3 = |v: Vec<f64>| Array3::from_shape_vec(shape, v).expect("grid shape");
    let b3 = |v: Vec<u8>| {
        Array3::from_shape_vec(shape, v.into_iter().map(|x| x != 0).collect()).expect("grid shape")
    };
    let wsmap::map::Fields {
        reachable,
        static_feasible,
        feasible,
        t_min,
        t_max,
        accel_max,
        ..
    } = fields;
    out.set_item("t_min", f3(t_min).into_pyarray(py))?;
    out.set_item("t_max", f3(t_max).into_pyarray(py))?;
    out.set_item("accel_max", f3(accel_max).into_pyarray(py))?;
    out.set_item("reachable", b3(reachable).into_pyarray(py))?;
    out.set_item("static_feasible", b3(static_feasible).into_pyarray(py))?;
    out.set_item("feasible", b3(feasible).into_pyarray(py))?;
    out.set_item("volumes", vols)?;
    Ok(out)
}

/// The arrays of a general robot's map: accel_max, reachable, feasible (shape (nz, ny, nx)),
/// the axes and the volumes.
fn general_map<'py>(
    py: Python<'py>,
    f: wsmap::map::general::GeneralFields,
) -> PyResult<Bound<'py, PyDict>> {
    let g = f.grid;
    let [nx, ny, nz] = g.dims;
    let shape = (nz, ny, nx);
    let out = PyDict::new(py);
    for (a, name) in ["x", "y", "z"].iter().enumerate() {
        out.set_item(*name, g.axis(a).into_pyarray(py))?;
    }
    let accel: Vec<f64> = f.evals.iter().map(|e| e.accel_max).collect();
    let flag = |pick: fn(&wsmap::backend::GeneralEval) -> bool| {
        Array3::from_shape_vec(shape, f.evals.iter().map(pick).collect::<Vec<bool>>())
            .expect("grid shape")
    };
    out.set_item(
        "accel_max",
        Array3::from_shape_vec(shape, accel)
            .expect("grid shape")
            .into_pyarray(py),
    )?;
    out.set_item("reachable", flag(|e| e.reachable).into_pyarray(py))?;
    out.set_item("feasible", flag(|e| e.feasible).into_pyarray(py))?;
    let vols = PyDict::new(py);
    vols.set_item("reachable", f.volume(|e| e.reachable))?;
    vols.set_item("feasible", f.volume(|e| e.feasible))?;
    out.set_item("volumes", vols)?;
    Ok(out)
}

#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn trajectory<'py>(
    py: Python<'py>,
    path: String,
    k: Option<f64>,
    ls: Option<f64>,
    dt: f64,
    fd_dt: f64,
    leg_mass: f64,
    duration: Option<f64>,
    vmax: Option<f64>,
    amax: Option<f64>,
    accel: Option<String>,
    fmin: Option<f64>,
    fmax: Option<f64>,
    config_path: Option<String>,
    config: Option<Bound<'py, PyDict>>,
    mech: Option<Bound<'py, PyDict>>,
) -> PyResult<(Bound<'py, PyDict>, String)> {
    let args = TrajRequest {
        path,
        timing: wsmap::traj::Timing {
            duration,
            vmax,
            amax,
        },
        dt,
        fd_dt,
        leg_mass,
        output: None,
        model: common(
            accel,
            fmin,
            fmax,
            config_path,
            config.as_ref(),
            mech.as_ref(),
        )?,
        k,
        ls,
        run: run_args(BackendChoice::Cpu),
    };
    let (header, columns, jumps) = compute(py, move || {
        let plan = args.plan()?;
        let req = plan.cfg.requirements;
        let (header, rows, jumps): (String, Vec<Vec<f64>>, String) = if plan.cfg.cables.is_square()
        {
            let data = wsmap::traj::simulate(&plan);
            let rows = data
                .samples
                .iter()
                .map(|s| wsmap::traj::row_values(s, req.fmin, req.fmax).to_vec())
                .collect();
            let jumps = serde_json::to_string(&data.jumps).unwrap_or_else(|_| "[]".into());
            (wsmap::traj::TRAJ_HEADER.to_string(), rows, jumps)
        } else {
            // A general cable robot: traj.csv's columns for its n cables (least-norm tensions).
            let wsmap::traj::TrajData { samples, jumps, .. } =
                wsmap::traj::general::simulate(&plan);
            let rows = samples
                .iter()
                .map(|s| wsmap::traj::general::row_values(s, &plan.cfg))
                .collect();
            let jumps = serde_json::to_string(&jumps).unwrap_or_else(|_| "[]".into());
            let header = wsmap::traj::general::header(&plan.cfg);
            (header, rows, jumps)
        };
        let width = header.split(',').count();
        let mut columns: Vec<Vec<f64>> =
            (0..width).map(|_| Vec::with_capacity(rows.len())).collect();
        for r in &rows {
            for (c, v) in r.iter().enumerate() {
                columns[c].push(*v);
            }
        }
        Ok((header, columns, jumps))
    })?;
    let out = PyDict::new(py);
    for (name, col) in header.split(',').zip(columns) {
        if matches!(name, "in_workspace" | "within_bounds") {
            out.set_item(
                name,
                col.into_iter()
                    .map(|v| v != 0.0)
                    .collect::<Vec<bool>>()
                    .into_pyarray(py),
            )?;
        } else {
            out.set_item(name, col.into_pyarray(py))?;
        }
    }
    Ok((out, jumps))
}

/// The GPU adapters wgpu sees, as JSON (the list `wsmap devices --json` prints).
#[pyfunction]
fn devices_json(py: Python<'_>) -> PyResult<String> {
    compute(py, || {
        wsmap::backend::gpu::context::check_backend_env()?;
        Ok(
            serde_json::to_string(&wsmap::backend::gpu::context::list_adapters())
                .unwrap_or_else(|_| "[]".into()),
        )
    })
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(map, m)?)?;
    m.add_function(wrap_pyfunction!(trajectory, m)?)?;
    m.add_function(wrap_pyfunction!(devices_json, m)?)?;
    Ok(())
}

/// The 1-based `n`th cable of the facet limiting `e` (0: none).
fn facet_cable(e: &wsmap::physics::cables::GeneralEval, n: usize) -> i64 {
    e.facet
        .and_then(|f| f.cables().nth(n))
        .map_or(0, |i| i as i64 + 1)
}
