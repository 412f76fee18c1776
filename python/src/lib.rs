//! `safecell._safecell`: the library's cells in the Python process.
//!
//! * [`Cell`]: one cell, stepped by safecell's controller or by joint
//!   velocities from Python (the controller seam: the drive lag and the
//!   limits still apply), read as NumPy arrays.
//! * [`CellBatch`]: n independent cells of one scenario, stepped in one
//!   call on a rayon pool with the GIL released.
//!
//! Nothing is computed here that the library does not compute: a cell is a
//! `sim::World`, its summary a `sim::SummaryBuilder`, its state what
//! `sim::sense` measures, its pictures the offscreen `render::Renderer`'s.
//! Frames and units are the library's: the world frame is the robot base's,
//! Z up; m, s, rad (m for prismatic joints).

mod batch;
mod cell;

use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use safecell::scenario::Scenario;
use safecell::sim::{Sensed, World};

use batch::CellBatch;
use cell::Cell;

create_exception!(
    _safecell,
    ScenarioError,
    PyValueError,
    "A scenario that does not load: its problems, one per line, as `safecell check` prints them; `.issues` lists \
     each problem's key, value, reason and line."
);

/// The scenarios bundled with safecell (the paper's Tests 1–3), by name.
pub(crate) fn builtin_text(name: &str) -> Option<&'static str> {
    safecell::report::TESTS.iter().find(|t| t.key == name).map(|t| t.embedded)
}

/// Load a scenario from a file or text, with `set` overrides; a bad one
/// raises `ScenarioError` with the CLI's messages.
pub(crate) fn load(
    py: Python<'_>,
    path: &str,
    text: Option<&str>,
    set: Option<&Bound<'_, PyDict>>,
) -> PyResult<Scenario> {
    let (mut keys, mut overrides) = (Vec::new(), Vec::new());
    if let Some(set) = set {
        for (k, v) in set.iter() {
            let key: String = k.extract().map_err(|_| PyTypeError::new_err("set: keys must be strings"))?;
            overrides.push(format!("{key}={}", toml_value(&v)?));
            keys.push(key);
        }
    }
    let path = std::path::Path::new(path);
    let result = match text {
        Some(t) => Scenario::from_str(t, path, &overrides),
        None => Scenario::load(path, &overrides),
    };
    result.map_err(|e| {
        // The values came from `set`, not the command line's `--set`.
        let keys: Vec<&str> = keys.iter().map(String::as_str).collect();
        let e = match e.set_by(&keys, "the set argument") {
            safecell::scenario::ScenarioError::Override { arg, reason } => {
                return ScenarioError::new_err(format!("set: {arg}: {reason}"));
            }
            e => e,
        };
        let err = ScenarioError::new_err(e.messages().join("\n"));
        if let safecell::scenario::ScenarioError::Invalid { issues, .. } = &e {
            let list: Vec<(String, Option<String>, String, Option<usize>)> =
                issues.iter().map(|i| (i.key.clone(), i.value.clone(), i.reason.clone(), i.line)).collect();
            let _ = err.value(py).setattr("issues", list);
        }
        err
    })
}

/// A Python value as a TOML value for `--set`.
fn toml_value(v: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(b) = v.extract::<bool>() {
        return Ok(b.to_string());
    }
    if let Ok(i) = v.extract::<i64>() {
        return Ok(i.to_string());
    }
    if let Ok(f) = v.extract::<f64>() {
        return Ok(if f.is_finite() { format!("{f:?}") } else { format!("{f}") });
    }
    if let Ok(s) = v.extract::<String>() {
        return Ok(format!("{s:?}"));
    }
    if let Ok(items) = v.cast::<PyList>() {
        let parts: PyResult<Vec<String>> = items.iter().map(|x| toml_value(&x)).collect();
        return Ok(format!("[{}]", parts?.join(", ")));
    }
    Err(PyTypeError::new_err(format!("set: {} is not a bool, number, string or list", v.repr()?)))
}

pub(crate) fn runtime(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// The observation the Gymnasium environments use, into `out` (length
/// `2n + 8`): q (n), q̇ (n), the TCP's error to the task's goal (3, m), the
/// vector from P_r to P_o (3, m), d_min (m), the SSM margin d_min − S_p (m).
pub(crate) fn observe_into(world: &World, s: &Sensed, out: &mut [f64]) {
    let state = world.state();
    let n = state.q().len();
    out[..n].copy_from_slice(state.q());
    out[n..2 * n].copy_from_slice(state.qd());
    let e = s.tcp - world.frame().goal;
    let v = s.proximity.human_point - s.proximity.robot_point;
    out[2 * n..2 * n + 3].copy_from_slice(&e.to_array());
    out[2 * n + 3..2 * n + 6].copy_from_slice(&v.to_array());
    out[2 * n + 6] = s.proximity.distance;
    out[2 * n + 7] = s.ssm.margin;
}

/// The TOML text of a bundled scenario: `test1`, `test2` or `test3` (the
/// paper's tests, as `scenarios/` ships them).
#[pyfunction]
fn builtin_scenario(name: &str) -> PyResult<&'static str> {
    builtin_text(name).ok_or_else(|| {
        let names: Vec<&str> = safecell::report::TESTS.iter().map(|t| t.key).collect();
        PyValueError::new_err(format!("unknown scenario {name:?} (bundled: {})", names.join(", ")))
    })
}

#[pymodule]
fn _safecell(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Cell>()?;
    m.add_class::<CellBatch>()?;
    m.add_function(wrap_pyfunction!(builtin_scenario, m)?)?;
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
