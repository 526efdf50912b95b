//! `drtk._drtk`: the Python extension, a thin layer over `drtk-analysis` (no numerics here).
//!
//! Every function takes plain Python numbers and lists (the package `drtk` converts numpy
//! arrays; a chart's or a margin's system is a Python function returning such lists, called
//! back with the GIL at each parameter point) and returns the result as JSON text in the schema of the command line's `--json`
//! output, which `drtk/__init__.py` turns into numpy arrays: serde writes each `f64` in its
//! shortest exact form and Python's `json` reads it back bit for bit, so a root here is the
//! same number as in `drtk roots --json`. Computations run with the GIL released, on a worker
//! thread, and a Ctrl-C stops them within a tenth of a second ([`interruptible`]). Limits and
//! checks are the library's own (`validate()` in each analysis), so a value the command line
//! refuses is refused here with the same message, raised as `ValueError` on one line.

use analysis::admissible::{MapGrid, MapSettings, map};
use analysis::chart::{Axis, ChartSettings, Family, MarginSettings, chart, delay_margin};
use analysis::design::{Design, DesignInput, VirtualDamping, design};
use analysis::model::SystemSpec;
use analysis::plant::Plant;
use analysis::quasipoly::{Layout, QuasipolySpec, Quasipolynomial};
use analysis::roots::{
    Characteristic, Determinant, MatrixSystem, Region, RootSettings, Search, Searched, search,
};
use analysis::sensitivity::{
    ErrorDistribution, MonteCarloSettings, monte_carlo, root_sensitivities,
};
use analysis::simulate::{Experiment, Scenario, SimSettings, run_experiment};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use serde_json::Value;

/// A root computation for Python: the JSON of `drtk roots --json` (parsed only on demand) with
/// the fields the package reads at once: `(json, status, count, spectral_abscissa,
/// complete_above, re, im, multiplicity, radius, has_conjugates)` of the roots in the upper
/// half-plane and on the real axis.
type RootsOut = (
    String,
    &'static str,
    usize,
    Option<f64>,
    Option<f64>,
    Vec<f64>,
    Vec<f64>,
    Vec<usize>,
    Vec<Option<f64>>,
    bool,
);

fn roots_out(s: &Searched, matrix: Option<analysis::roots::MatrixFacts>) -> PyResult<RootsOut> {
    let r = &s.report;
    // the command line's `drtk roots --json` object, from the same view
    let text = to_json(&s.summary(matrix, None))?;
    // the upper half-plane and real roots (the conjugates the region lists stay in the JSON)
    let upper: Vec<&analysis::roots::Root> = r.roots.iter().filter(|x| !x.conjugate).collect();
    Ok((
        text,
        r.status.name(),
        r.count,
        s.spectral_abscissa,
        s.complete_above,
        upper.iter().map(|x| x.re).collect(),
        upper.iter().map(|x| x.im).collect(),
        upper.iter().map(|x| x.multiplicity).collect(),
        upper.iter().map(|x| x.radius).collect(),
        r.roots.len() > upper.len(),
    ))
}

/// A library error as Python's `ValueError`, on one line.
fn err(e: impl std::fmt::Display) -> PyErr {
    let text = e.to_string();
    let line: Vec<&str> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    PyValueError::new_err(line.join(" "))
}

/// Runs `work` with the GIL released and answers Ctrl-C within about 50 ms: the work runs on a
/// worker thread while this thread waits for it in 50 ms slices and runs Python's signal
/// handlers between them. An exception from a handler (`KeyboardInterrupt`) asks the library to
/// stop ([`analysis::interrupt`]), waits for the worker (its checks are milliseconds apart),
/// discards its unfinished result and is raised.
fn interruptible<T: Send>(py: Python<'_>, work: impl FnOnce() -> T + Send) -> PyResult<T> {
    use std::sync::{Condvar, Mutex};
    analysis::interrupt::clear();
    let finished = (Mutex::new(false), Condvar::new());
    std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            let out = work();
            *finished.0.lock().unwrap_or_else(|e| e.into_inner()) = true;
            finished.1.notify_all();
            out
        });
        loop {
            let done = py.detach(|| {
                let guard = finished.0.lock().unwrap_or_else(|e| e.into_inner());
                let (guard, _) = finished
                    .1
                    .wait_timeout_while(guard, std::time::Duration::from_millis(50), |d| !*d)
                    .unwrap_or_else(|e| e.into_inner());
                *guard
            });
            // finished, or the worker panicked (it never sets the flag)
            if done || worker.is_finished() {
                break;
            }
            if let Err(e) = py.check_signals() {
                analysis::interrupt::request();
                // without the GIL: a worker calling back into Python (a chart's system
                // function) needs it to reach its next check
                let _ = py.detach(|| worker.join());
                analysis::interrupt::clear();
                return Err(e);
            }
        }
        worker.join().map_err(|_| {
            pyo3::exceptions::PyRuntimeError::new_err("drtk: the computation panicked")
        })
    })
}

/// A quasipolynomial from its rows (ascending coefficients) and delays.
fn quasipolynomial(coefs: Vec<Vec<f64>>, delays: Vec<f64>) -> Result<Quasipolynomial, String> {
    QuasipolySpec { delays, coefs }
        .to_quasipolynomial(Layout::Ascending)
        .map_err(|e| e.to_string())
}

/// The determinant of the matrix system `x' + sum H_k x'(t - hH_k) = sum A_i x(t - hA_i)`
/// (tdcpy's layout).
fn tds_determinant(
    a: Vec<Vec<Vec<f64>>>,
    ha: Vec<f64>,
    h: Option<Vec<Vec<Vec<f64>>>>,
    hh: Option<Vec<f64>>,
) -> Result<Determinant, String> {
    let spec = SystemSpec {
        a: Some(a),
        ha: Some(ha),
        h,
        hh,
        ..SystemSpec::default()
    };
    Ok(Determinant::new(&spec.to_tds().map_err(|e| e.to_string())?))
}

/// The matrix system as `drtk roots --tds` builds it (`MatrixSystem::from_spec`: a one-state
/// system is its quasipolynomial).
fn tds_system(
    a: Vec<Vec<Vec<f64>>>,
    ha: Vec<f64>,
    h: Option<Vec<Vec<Vec<f64>>>>,
    hh: Option<Vec<f64>>,
) -> Result<analysis::roots::MatrixSystem, String> {
    let spec = SystemSpec {
        a: Some(a),
        ha: Some(ha),
        h,
        hh,
        ..SystemSpec::default()
    };
    analysis::roots::MatrixSystem::from_spec(&spec).map_err(|e| e.to_string())
}

fn to_json(v: &impl serde::Serialize) -> PyResult<String> {
    serde_json::to_string(v).map_err(err)
}

/// The roots as `drtk roots` computes them: in `region`, or every root right of `above`, or
/// (neither) the rightmost roots down to `-1000 / tau_max`. Runs inside rayon's pool (one
/// hand-off; from outside it every parallel step of the finder would be one).
fn solve<F: Characteristic + Sync>(
    q: &F,
    region: Option<[f64; 4]>,
    above: Option<f64>,
) -> Result<Searched, String> {
    // a small problem runs on the calling thread: handing it to rayon's sleeping workers costs
    // more than it gains (tens of microseconds of wake-up on a 25-microsecond problem); the
    // result is the same either way (the finder is deterministic in its thread count)
    let small = region.is_some_and(|[a, b, c, d]| {
        let step = std::f64::consts::PI / (2.0 * q.max_delay().max(1e-300));
        (b - a).abs() * (d - c).abs() / (step * step) < 5000.0
    });
    let settings = RootSettings {
        parallel: !small,
        ..RootSettings::default()
    };
    let question = match (region, above) {
        (Some(_), Some(_)) => return Err("give region or above, not both".into()),
        (Some([a, b, c, d]), None) => {
            Search::Region(Region::new(a, b, c, d).map_err(|e| format!("region: {e}"))?)
        }
        (None, Some(sigma)) => Search::Above(sigma),
        (None, None) => Search::Rightmost {
            sigma_min: Search::default_floor(q),
        },
    };
    let run = || search(q, &question, &settings).map_err(|e| e.to_string());
    if small {
        run()
    } else {
        rayon::scope(|_| run())
    }
}

/// Roots of `sum_i P_i(s) e^{-delays[i] s}`, `coefs[i]` the ascending coefficients of `P_i`.
#[pyfunction]
#[pyo3(signature = (coefs, delays, region=None, above=None))]
fn roots_json(
    py: Python<'_>,
    coefs: Vec<Vec<f64>>,
    delays: Vec<f64>,
    region: Option<[f64; 4]>,
    above: Option<f64>,
) -> PyResult<RootsOut> {
    let q = quasipolynomial(coefs, delays).map_err(err)?;
    let solved = interruptible(py, || solve(&q, region, above))?.map_err(err)?;
    roots_out(&solved, None)
}

/// Roots of the matrix system `x' + sum H_k x'(t - hH_k) = sum A_i x(t - hA_i)` (tdcpy's
/// layout).
#[pyfunction]
#[pyo3(signature = (a, ha, h=None, hh=None, region=None, above=None))]
fn roots_tds_json(
    py: Python<'_>,
    a: Vec<Vec<Vec<f64>>>,
    ha: Vec<f64>,
    h: Option<Vec<Vec<Vec<f64>>>>,
    hh: Option<Vec<f64>>,
    region: Option<[f64; 4]>,
    above: Option<f64>,
) -> PyResult<RootsOut> {
    let det = tds_system(a, ha, h, hh).map_err(err)?;
    let solved = interruptible(py, || solve(&det, region, above))?.map_err(err)?;
    roots_out(&solved, Some(det.facts()))
}

/// The re-proof of a saved result as the JSON of `drtk check --json` (a Python result has no
/// input file, so no hash is compared: the certificates are).
fn proof_json<F: analysis::roots::Characteristic>(
    py: Python<'_>,
    f: &F,
    result: &str,
) -> PyResult<String> {
    let saved: analysis::roots::SavedResult =
        serde_json::from_str(result).map_err(|e| err(format!("result: {e}")))?;
    let proof = interruptible(py, || analysis::roots::prove_saved(f, &saved))?.map_err(err)?;
    to_json(&serde_json::json!({
        "status": if proof.proved { "proved" } else { "not_proved" },
        "counted": proof.counted,
        "claimed": proof.claimed,
        "failures": proof.failures,
    }))
}

/// Re-proves a saved result of `roots_json` for the quasipolynomial (qpmr's layout).
#[pyfunction]
fn check_json(
    py: Python<'_>,
    result: &str,
    coefs: Vec<Vec<f64>>,
    delays: Vec<f64>,
) -> PyResult<String> {
    let q = quasipolynomial(coefs, delays).map_err(err)?;
    proof_json(py, &q, result)
}

/// Re-proves a saved result of `roots_tds_json` for the matrix system.
#[pyfunction]
#[pyo3(signature = (result, a, ha, h=None, hh=None))]
fn check_tds_json(
    py: Python<'_>,
    result: &str,
    a: Vec<Vec<Vec<f64>>>,
    ha: Vec<f64>,
    h: Option<Vec<Vec<Vec<f64>>>>,
    hh: Option<Vec<f64>>,
) -> PyResult<String> {
    let det = tds_system(a, ha, h, hh).map_err(err)?;
    proof_json(py, &det, result)
}

/// Roots of the mechanical form `M q'' + C q' + K q = -sum_j (P_j q(t - tau_j) + V_j q'(t -
/// tau_j))` (`feedback`: the JSON list of `drtk roots --tds` files), by the path that fits it:
/// through the undamped modes where the damping follows them (theory 12.7), else the
/// first-order determinant.
#[pyfunction]
#[pyo3(signature = (m, c, k, feedback, region=None, above=None))]
fn roots_mechanical_json(
    py: Python<'_>,
    m: Vec<Vec<f64>>,
    c: Vec<Vec<f64>>,
    k: Vec<Vec<f64>>,
    feedback: &str,
    region: Option<[f64; 4]>,
    above: Option<f64>,
) -> PyResult<RootsOut> {
    let feedback: Vec<analysis::model::Feedback> =
        serde_json::from_str(feedback).map_err(|e| err(format!("feedback: {e}")))?;
    let spec = SystemSpec {
        m: Some(m),
        c: Some(c),
        k: Some(k),
        feedback,
        ..SystemSpec::default()
    };
    let system = MatrixSystem::from_spec(&spec).map_err(err)?;
    let solved = interruptible(py, || solve(&system, region, above))?.map_err(err)?;
    roots_out(&solved, Some(system.facts()))
}

fn designed(m: f64, c: f64, k: f64, h: f64, wd: f64, kd: Option<f64>) -> PyResult<Design> {
    let plant = Plant::new(m, c, k).map_err(err)?;
    let mut input = DesignInput::new(h, wd);
    if let Some(kd) = kd {
        input.virtual_damping = VirtualDamping::Given(kd);
    }
    design(&plant, &input).map_err(err)
}

/// The paper's tuning algorithm: the same object as `drtk design --json`.
#[pyfunction]
#[pyo3(signature = (m, c, k, h, wd, kd=None))]
fn design_json(m: f64, c: f64, k: f64, h: f64, wd: f64, kd: Option<f64>) -> PyResult<String> {
    to_json(&designed(m, c, k, h, wd, kd)?)
}

/// A DR with the acceleration or the distributed law (`docs/theory.md` section 14): the same
/// object as `drtk design --law ... --json`.
#[pyfunction]
#[pyo3(signature = (m, c, k, wd, law, window=None, branches=5))]
#[allow(clippy::too_many_arguments)]
fn design_law_json(
    py: Python<'_>,
    m: f64,
    c: f64,
    k: f64,
    wd: f64,
    law: &str,
    window: Option<f64>,
    branches: usize,
) -> PyResult<String> {
    use analysis::laws::{LawSpec, design_law};
    let plant = Plant::new(m, c, k).map_err(err)?;
    let spec = match (law, window) {
        ("acceleration", None) => LawSpec::Acceleration,
        ("distributed", Some(window)) => LawSpec::Distributed { window },
        ("distributed", None) => return Err(err("the distributed law needs its window")),
        ("acceleration", Some(_)) => return Err(err("window belongs to the distributed law")),
        (other, _) => {
            return Err(err(format!(
                "law = '{other}': must be 'acceleration' or 'distributed'"
            )));
        }
    };
    let d = interruptible(py, || {
        design_law(&plant, spec, wd, branches, &RootSettings::default())
    })?
    .map_err(err)?;
    to_json(&d)
}

fn design_from_json(text: &str) -> PyResult<Design> {
    serde_json::from_str(text).map_err(|e| err(format!("design: {e}")))
}

/// The admissible map over the grid `h x zeta_bar x wd`: one object per point, the columns of
/// `drtk map`'s CSV (at most `analysis::admissible::MAX_COLLECTED_POINTS` points; larger maps
/// stream to disk with `drtk map`).
#[pyfunction]
#[pyo3(signature = (m, c, k, h, zeta_bar, wd, floor_factor=5.0, band=None, max_g1=None, max_g2=None))]
#[allow(clippy::too_many_arguments)]
fn admissible_map_json(
    py: Python<'_>,
    m: f64,
    c: f64,
    k: f64,
    h: Vec<f64>,
    zeta_bar: Vec<f64>,
    wd: Vec<f64>,
    floor_factor: f64,
    band: Option<[f64; 2]>,
    max_g1: Option<f64>,
    max_g2: Option<f64>,
) -> PyResult<String> {
    let plant = Plant::new(m, c, k).map_err(err)?;
    let settings = MapSettings {
        floor_factor,
        band,
        max_g1,
        max_g2,
        ..MapSettings::default()
    };
    // the library checks the grid (values, at most 1e6 points held in memory) before any work
    let grid = MapGrid { h, zeta_bar, wd };
    let out = interruptible(py, || map(&plant, &grid, &settings))?.map_err(err)?;
    to_json(&out)
}

/// First-order sensitivities of the designed root to each loop parameter.
#[pyfunction]
fn sensitivity_json(design: &str) -> PyResult<String> {
    to_json(&root_sensitivities(&design_from_json(design)?))
}

/// A Monte Carlo batch: `errors` maps parameter names (`m`, `c`, `k`, `h`, `g1`, `g2`, `kd`) to
/// percent, uniform (`normal = false`) or normal standard deviations.
#[pyfunction]
#[pyo3(signature = (design, errors, n, seed, normal=false))]
fn monte_carlo_json(
    py: Python<'_>,
    design: &str,
    errors: Vec<(String, f64)>,
    n: usize,
    seed: u64,
    normal: bool,
) -> PyResult<String> {
    let d = design_from_json(design)?;
    let errors = errors
        .into_iter()
        .map(|(name, percent)| {
            let p = serde_json::from_value(Value::String(name.clone()))
                .map_err(|_| err(format!("errors: unknown parameter '{name}'")))?;
            let dist = if normal {
                ErrorDistribution::Normal { percent }
            } else {
                ErrorDistribution::Uniform { percent }
            };
            Ok((p, dist))
        })
        .collect::<PyResult<Vec<_>>>()?;
    let mut settings = MonteCarloSettings::new(n, errors);
    settings.seed = seed;
    let r = interruptible(py, || monte_carlo(&d, &settings))?.map_err(err)?;
    to_json(&r)
}

/// The paper's experiments simulated ([`run_experiment`]): `scenario` is `sdof` (experiment 1:
/// a step force, the DR on at `t_on`), `absorber` (experiment 2: the DR cart on the primary
/// `primary = (m, c, k)`, `force sin(wd t)`, the DR on at `t_on`), `passive` or `primary`.
/// Returns the column names and the rows as one row-major buffer of native-endian `f64`
/// (`numpy.frombuffer`: no text on the way).
#[pyfunction]
#[pyo3(signature = (design, scenario, t_end, t_on, force, dt=1e-4, primary=None))]
#[allow(clippy::too_many_arguments)]
fn simulate_rows<'py>(
    py: Python<'py>,
    design: &str,
    scenario: &str,
    t_end: f64,
    t_on: f64,
    force: f64,
    dt: f64,
    primary: Option<(f64, f64, f64)>,
) -> PyResult<(Vec<String>, Bound<'py, PyBytes>)> {
    let d = design_from_json(design)?;
    let scenario: Scenario = scenario.parse().map_err(err)?;
    let primary = primary
        .map(|(m, c, k)| Plant::new(m, c, k))
        .transpose()
        .map_err(err)?;
    let experiment = Experiment {
        scenario,
        force,
        t_on,
        t_end,
        primary,
    };
    let settings = SimSettings {
        dt,
        stride: 1,
        ..SimSettings::default()
    };
    let run = interruptible(py, || run_experiment(&d, &experiment, &settings))?.map_err(err)?;
    let bytes: Vec<u8> = run
        .rows
        .iter()
        .flatten()
        .flat_map(|v| v.to_ne_bytes())
        .collect();
    Ok((run.columns, PyBytes::new(py, &bytes)))
}

/// A family of quasipolynomials from a Python function of the parameter values (a list)
/// returning `(coefs, delays)` as plain lists (the package converts numpy arrays).
struct PyQuasipolynomials(Py<PyAny>);

impl Family for PyQuasipolynomials {
    type System = Quasipolynomial;
    fn at(&self, p: &[f64]) -> Result<Quasipolynomial, String> {
        Python::attach(|py| {
            let out = self.0.call1(py, (p.to_vec(),)).map_err(|e| e.to_string())?;
            let (coefs, delays) = out
                .extract::<(Vec<Vec<f64>>, Vec<f64>)>(py)
                .map_err(|e| e.to_string())?;
            quasipolynomial(coefs, delays)
        })
    }
}

/// A family of matrix systems from a Python function of the parameter values returning `(A,
/// hA, H, hH)` as plain lists (`H`, `hH` may be `None`).
struct PyMatrixSystems(Py<PyAny>);

type MatrixLists = (
    Vec<Vec<Vec<f64>>>,
    Vec<f64>,
    Option<Vec<Vec<Vec<f64>>>>,
    Option<Vec<f64>>,
);

impl Family for PyMatrixSystems {
    type System = Determinant;
    fn at(&self, p: &[f64]) -> Result<Determinant, String> {
        Python::attach(|py| {
            let out = self.0.call1(py, (p.to_vec(),)).map_err(|e| e.to_string())?;
            let (a, ha, h, hh) = out.extract::<MatrixLists>(py).map_err(|e| e.to_string())?;
            tds_determinant(a, ha, h, hh)
        })
    }
}

fn margin_of<F: Family>(family: &F, settings: &MarginSettings) -> Result<String, String> {
    let m = delay_margin(family, settings).map_err(|e| e.to_string())?;
    serde_json::to_string(&m).map_err(|e| e.to_string())
}

/// `drtk margin`'s JSON for the family `system(t)` (a quasipolynomial's or, with `matrix`, a
/// matrix system's lists) over `t` in `[lo, up_to]`.
#[pyfunction]
#[pyo3(signature = (system, matrix, lo, up_to, nominal, w_max=None))]
fn delay_margin_json(
    py: Python<'_>,
    system: Py<PyAny>,
    matrix: bool,
    lo: f64,
    up_to: f64,
    nominal: f64,
    w_max: Option<f64>,
) -> PyResult<String> {
    let settings = MarginSettings {
        lo,
        up_to,
        nominal,
        w_max,
        ..MarginSettings::default()
    };
    let out = if matrix {
        let f = PyMatrixSystems(system);
        interruptible(py, || margin_of(&f, &settings))?
    } else {
        let f = PyQuasipolynomials(system);
        interruptible(py, || margin_of(&f, &settings))?
    };
    out.map_err(err)
}

/// A chart's JSON and its raster (the region of each cell, row by row from the box's lower
/// corner, -1 on a curve).
type ChartOut = (String, Vec<i64>);

fn chart_of<F: Family>(
    family: &F,
    x: &Axis,
    y: &Axis,
    settings: &ChartSettings,
) -> Result<ChartOut, String> {
    let c = chart(family, x, y, settings).map_err(|e| e.to_string())?;
    let cells = c.cells.iter().map(|r| r.map_or(-1, |r| r as i64)).collect();
    Ok((serde_json::to_string(&c).map_err(|e| e.to_string())?, cells))
}

/// `drtk chart`'s JSON for the family `system([x, y])` over the box `x = (name, lo, hi)`, `y`.
#[pyfunction]
#[pyo3(signature = (system, matrix, x, y, lines=6, raster=240, w_max=None))]
#[allow(clippy::too_many_arguments)]
fn chart_json(
    py: Python<'_>,
    system: Py<PyAny>,
    matrix: bool,
    x: (String, f64, f64),
    y: (String, f64, f64),
    lines: usize,
    raster: usize,
    w_max: Option<f64>,
) -> PyResult<ChartOut> {
    let axis = |(name, lo, hi): (String, f64, f64)| Axis { name, lo, hi };
    let (x, y) = (axis(x), axis(y));
    let settings = ChartSettings {
        lines,
        raster,
        w_max,
        ..ChartSettings::default()
    };
    let out = if matrix {
        let f = PyMatrixSystems(system);
        interruptible(py, || chart_of(&f, &x, &y, &settings))?
    } else {
        let f = PyQuasipolynomials(system);
        interruptible(py, || chart_of(&f, &x, &y, &settings))?
    };
    out.map_err(err)
}

/// The extension module.
/// The stability verdict of `drtk stability --json` for a quasipolynomial (`coefs`,
/// `delays`, ascending layout) or a matrix system (`a`, `ha`, `h`, `hh`, tdcpy's layout).
#[pyfunction]
#[pyo3(signature = (coefs=None, delays=None, a=None, ha=None, h=None, hh=None))]
fn stability_json(
    py: Python<'_>,
    coefs: Option<Vec<Vec<f64>>>,
    delays: Option<Vec<f64>>,
    a: Option<Vec<Vec<Vec<f64>>>>,
    ha: Option<Vec<f64>>,
    h: Option<Vec<Vec<Vec<f64>>>>,
    hh: Option<Vec<f64>>,
) -> PyResult<String> {
    use analysis::roots::strong_stability;
    let settings = RootSettings::default();
    let (summary, gamma_0) = match (coefs, delays, a, ha) {
        (Some(coefs), Some(delays), None, None) => {
            let q = quasipolynomial(coefs, delays).map_err(err)?;
            let gamma_0 = q.difference_operator().map(|d| d.gamma(0.0));
            let s = interruptible(py, || strong_stability(&q, -1000.0, &settings))?.map_err(err)?;
            (s, gamma_0)
        }
        (None, None, Some(a), Some(ha)) => {
            let det = tds_system(a, ha, h, hh).map_err(err)?;
            let s =
                interruptible(py, || strong_stability(&det, -1000.0, &settings))?.map_err(err)?;
            (s, None)
        }
        _ => return Err(PyValueError::new_err("give coefs and delays, or A and hA")),
    };
    let mut v = serde_json::to_value(&summary).map_err(err)?;
    v["gamma_0"] = serde_json::json!(gamma_0);
    to_json(&v)
}

/// An input-output system from the JSON of its file, and the norm settings at `rtol` (both
/// checked by the library).
fn io_system(
    system: &str,
    rtol: f64,
) -> PyResult<(analysis::hinf::IoSystem, analysis::hinf::HinfSettings)> {
    let spec: analysis::hinf::IoSpec = serde_json::from_str(system).map_err(err)?;
    let sys = spec.to_system().map_err(err)?;
    let settings = analysis::hinf::HinfSettings {
        rtol,
        ..analysis::hinf::HinfSettings::default()
    };
    Ok((sys, settings))
}

/// The H-infinity norm (and, with `distance`, the distance to instability for `weights`) of
/// an input-output system given as the JSON of its file (`drtk hinf`): `{"hinf": ...,
/// "distance": ...}`; an unstable system gives `{"status": "unstable", "stability": ...}`.
#[pyfunction]
#[pyo3(signature = (system, rtol, distance, weights=None))]
fn hinf_json(
    py: Python<'_>,
    system: &str,
    rtol: f64,
    distance: bool,
    weights: Option<Vec<f64>>,
) -> PyResult<String> {
    use analysis::hinf::{HinfStatus, distance_to_instability, hinf_norm};
    let (sys, settings) = io_system(system, rtol)?;
    let (norm, dist) = interruptible(py, || {
        let norm = hinf_norm(&sys, &settings)?;
        let dist = if distance {
            Some(distance_to_instability(
                &sys,
                weights.as_deref(),
                &settings,
            )?)
        } else {
            None
        };
        Ok::<_, analysis::hinf::HinfError>((norm, dist))
    })?
    .map_err(err)?;
    if norm.status == HinfStatus::Unstable {
        return to_json(&serde_json::json!({"status": "unstable", "stability": norm.stability}));
    }
    to_json(&serde_json::json!({"hinf": norm, "distance": dist}))
}

/// The `epsilon`-pseudospectral abscissa for `weights` on the `A_i` (`drtk hinf
/// --pseudospectral`) of an input-output system given as the JSON of its file.
#[pyfunction]
#[pyo3(signature = (system, epsilon, rtol, weights=None))]
fn pseudospectral_json(
    py: Python<'_>,
    system: &str,
    epsilon: f64,
    rtol: f64,
    weights: Option<Vec<f64>>,
) -> PyResult<String> {
    let (sys, settings) = io_system(system, rtol)?;
    let p = interruptible(py, || {
        analysis::hinf::pseudospectral_abscissa(&sys, epsilon, weights.as_deref(), &settings)
    })?
    .map_err(err)?;
    to_json(&p)
}

/// A parameter `(name, lo, hi, start)` of `drtk.optimise`.
type ParamTuple = (String, f64, f64, Option<f64>);

/// The parameters of `drtk.optimise` (checked by the library).
fn parameters(params: &[ParamTuple]) -> Vec<analysis::optimise::Parameter> {
    params
        .iter()
        .map(|(n, lo, hi, start)| analysis::optimise::Parameter::new(n, *lo, *hi, *start))
        .collect()
}

/// The optimiser's settings from the binding's arguments (checked by the library).
fn optimise_settings(
    starts: usize,
    seed: u64,
    max_evaluations: usize,
    tolerance: f64,
) -> analysis::optimise::OptimiseSettings {
    analysis::optimise::OptimiseSettings {
        starts,
        seed,
        max_evaluations,
        tolerance,
        ..analysis::optimise::OptimiseSettings::default()
    }
}

fn optimise_of<F: Family>(
    family: &F,
    params: &[analysis::optimise::Parameter],
    wd: Option<f64>,
    settings: &analysis::optimise::OptimiseSettings,
    sigma_min: f64,
) -> Result<String, String> {
    let optimum = analysis::optimise::optimise_spectrum(family, params, wd, settings, sigma_min)
        .map_err(|e| e.to_string())?;
    serde_json::to_string(&optimum).map_err(|e| e.to_string())
}

/// `drtk optimise --json`'s optimum for the family `system(p)` (a quasipolynomial's or, with
/// `matrix`, a matrix system's lists): the spectral abscissa or, with `wd`, the decay margin
/// around `+-i wd`, minimised over `params`.
#[pyfunction]
#[pyo3(signature = (system, matrix, params, wd, starts, seed, max_evaluations, tolerance, sigma_min))]
#[allow(clippy::too_many_arguments)]
fn optimise_json(
    py: Python<'_>,
    system: Py<PyAny>,
    matrix: bool,
    params: Vec<ParamTuple>,
    wd: Option<f64>,
    starts: usize,
    seed: u64,
    max_evaluations: usize,
    tolerance: f64,
    sigma_min: f64,
) -> PyResult<String> {
    let params = parameters(&params);
    let settings = optimise_settings(starts, seed, max_evaluations, tolerance);
    let out = if matrix {
        let f = PyMatrixSystems(system);
        interruptible(py, || optimise_of(&f, &params, wd, &settings, sigma_min))?
    } else {
        let f = PyQuasipolynomials(system);
        interruptible(py, || optimise_of(&f, &params, wd, &settings, sigma_min))?
    };
    out.map_err(err)
}

/// The controller of order `order` for an input-output system given as the JSON of its file
/// (`drtk hinf`'s form) minimising the closed loop's spectral abscissa: over `params` (entries
/// `K[i,j]`) or, none given, every entry in `gain_range` from 0 (`drtk optimise --order`).
#[pyfunction]
#[pyo3(signature = (system, order, params, gain_range, starts, seed, max_evaluations, tolerance, sigma_min))]
#[allow(clippy::too_many_arguments)]
fn optimise_controller_json(
    py: Python<'_>,
    system: &str,
    order: usize,
    params: Vec<ParamTuple>,
    gain_range: (f64, f64),
    starts: usize,
    seed: u64,
    max_evaluations: usize,
    tolerance: f64,
    sigma_min: f64,
) -> PyResult<String> {
    use analysis::hinf::IoSpec;
    let spec: IoSpec = serde_json::from_str(system).map_err(err)?;
    let plant = spec.to_system().map_err(err)?;
    let params = parameters(&params);
    let settings = optimise_settings(starts, seed, max_evaluations, tolerance);
    let designed = interruptible(py, || {
        analysis::optimise::optimise_controller(
            &plant,
            order,
            &params,
            [gain_range.0, gain_range.1],
            &settings,
            sigma_min,
        )
    })?
    .map_err(err)?;
    to_json(&designed)
}

#[pymodule]
fn _drtk(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(roots_json, m)?)?;
    m.add_function(wrap_pyfunction!(check_json, m)?)?;
    m.add_function(wrap_pyfunction!(check_tds_json, m)?)?;
    m.add_function(wrap_pyfunction!(roots_tds_json, m)?)?;
    m.add_function(wrap_pyfunction!(roots_mechanical_json, m)?)?;
    m.add_function(wrap_pyfunction!(design_json, m)?)?;
    m.add_function(wrap_pyfunction!(design_law_json, m)?)?;
    m.add_function(wrap_pyfunction!(admissible_map_json, m)?)?;
    m.add_function(wrap_pyfunction!(sensitivity_json, m)?)?;
    m.add_function(wrap_pyfunction!(monte_carlo_json, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_rows, m)?)?;
    m.add_function(wrap_pyfunction!(delay_margin_json, m)?)?;
    m.add_function(wrap_pyfunction!(chart_json, m)?)?;
    m.add_function(wrap_pyfunction!(hinf_json, m)?)?;
    m.add_function(wrap_pyfunction!(pseudospectral_json, m)?)?;
    m.add_function(wrap_pyfunction!(stability_json, m)?)?;
    m.add_function(wrap_pyfunction!(optimise_json, m)?)?;
    m.add_function(wrap_pyfunction!(optimise_controller_json, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
