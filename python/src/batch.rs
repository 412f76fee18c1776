//! [`CellBatch`]: n independent cells stepped in one call.

use std::sync::Arc;

use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use safecell::sim::{CellModel, Scratch, Sensed, World, sense};

use crate::{ScenarioError, load, observe_into, runtime};

/// Batches of fewer cells step on the calling thread: handing a step to the
/// pool costs about as much as 10–20 cells' steps (measured: BENCHMARKS.md).
const PARALLEL_FROM: usize = 16;

/// The fewest cells a pool thread steps at once.
const CHUNK: usize = 8;

/// `n` independent cells of one scenario, each with its own co-worker
/// (random walks drawn from `seeds[i]`), stepped together in one call on a
/// rayon pool with the GIL released. Batched arrays are shaped (n, …); the
/// cells never depend on one another or on the number of threads.
#[pyclass(module = "safecell._safecell")]
pub(crate) struct CellBatch {
    base: Arc<CellModel>,
    worlds: Vec<World>,
    scratch: Vec<(Scratch, Sensed)>,
    pool: rayon::ThreadPool,
}

#[pymethods]
impl CellBatch {
    /// `n` cells of the scenario at `path` (or of `text` when given), with
    /// `set` overrides; `seeds` (n of them) draw each co-worker's random
    /// walk, by default 0 … n−1. `threads` (0: one per core) sizes the pool.
    #[new]
    #[pyo3(signature = (path, n, seeds=None, set=None, text=None, threads=0))]
    fn new(
        py: Python<'_>,
        path: &str,
        n: usize,
        seeds: Option<Vec<u64>>,
        set: Option<&Bound<'_, PyDict>>,
        text: Option<&str>,
        threads: usize,
    ) -> PyResult<Self> {
        if n == 0 {
            return Err(PyValueError::new_err("n must be at least 1"));
        }
        let seeds = seeds.unwrap_or_else(|| (0..n as u64).collect());
        if seeds.len() != n {
            return Err(PyValueError::new_err(format!("seeds has {} values for {n} cells", seeds.len())));
        }
        let scenario = load(py, path, text, set)?;
        let base = Arc::new(CellModel::headless(&scenario).map_err(|e| ScenarioError::new_err(e.to_string()))?);
        let worlds: Vec<World> = seeds.iter().map(|s| World::new(Arc::new(base.with_walk_seed(*s)))).collect();
        let scratch = worlds.iter().map(|w| (Scratch::new(w.model()), Sensed::new(w.model()))).collect();
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(runtime)?;
        Ok(Self { base, worlds, scratch, pool })
    }

    /// Number of cells.
    #[getter]
    fn n(&self) -> usize {
        self.worlds.len()
    }

    /// Actuated joints per cell.
    #[getter]
    fn dof(&self) -> usize {
        self.base.robot().dof()
    }

    /// Reset cell `i` (every cell when `None`), its random walk drawn from
    /// `seed` when given.
    #[pyo3(signature = (i=None, seed=None))]
    fn reset(&mut self, i: Option<usize>, seed: Option<u64>) -> PyResult<()> {
        let n = self.worlds.len();
        let range = match i {
            Some(i) if i < n => i..i + 1,
            Some(i) => return Err(PyValueError::new_err(format!("cell {i} does not exist (n = {n})"))),
            None => 0..n,
        };
        for k in range {
            let model = match seed {
                Some(s) => Arc::new(self.base.with_walk_seed(s)),
                None => Arc::clone(self.worlds[k].shared_model()),
            };
            self.worlds[k] = World::new(model);
        }
        Ok(())
    }

    /// One control step of every cell: with safecell's controller, or with
    /// `qdot` (an (n, dof) float64 array of joint velocities). Returns each
    /// cell's d_min (m) at the step's start, (n,).
    #[pyo3(signature = (qdot=None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        qdot: Option<PyReadonlyArray2<'_, f64>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (n, dof) = (self.worlds.len(), self.dof());
        let distances = |worlds: &[World]| Array1::from_iter(worlds.iter().map(|w| w.frame().proximity.distance));
        let Some(q) = qdot else {
            let (pool, worlds) = (&self.pool, &mut self.worlds);
            if n < PARALLEL_FROM {
                worlds.iter_mut().for_each(World::step);
            } else {
                py.detach(|| pool.install(|| worlds.par_iter_mut().with_min_len(CHUNK).for_each(World::step)));
            }
            return Ok(distances(&self.worlds).into_pyarray(py));
        };
        if q.shape() != [n, dof] {
            return Err(PyValueError::new_err(format!("qdot must have shape ({n}, {dof}), not {:?}", q.shape())));
        }
        let rows = q.as_slice().map_err(|_| PyValueError::new_err("qdot must be a contiguous array"))?;
        if let Some(bad) = rows.iter().position(|v| !v.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "qdot[{}, {}] is {}: joint velocities must be finite",
                bad / dof,
                bad % dof,
                rows[bad]
            )));
        }
        let (pool, worlds) = (&self.pool, &mut self.worlds);
        // Counted and finite: checked above.
        if n < PARALLEL_FROM {
            worlds.iter_mut().zip(rows.chunks(dof)).for_each(|(w, q)| {
                let _ = w.step_commanded(q);
            });
        } else {
            py.detach(|| {
                pool.install(|| {
                    worlds.par_iter_mut().zip(rows.par_chunks(dof)).with_min_len(CHUNK).for_each(|(w, q)| {
                        let _ = w.step_commanded(q);
                    })
                })
            });
        }
        Ok(distances(&self.worlds).into_pyarray(py))
    }

    /// The cells' observations, an (n, 2·dof + 8) float64 array (see
    /// `Cell.observe`).
    fn observe<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let width = 2 * self.dof() + 8;
        let mut out = Array2::zeros((self.worlds.len(), width));
        let (pool, worlds, scratch) = (&self.pool, &self.worlds, &mut self.scratch);
        let flat = out.as_slice_mut().unwrap_or_default();
        py.detach(|| {
            pool.install(|| {
                worlds.par_iter().zip(scratch.par_iter_mut()).zip(flat.par_chunks_mut(width)).for_each(
                    |((w, (scratch, sensed)), row)| {
                        sense(w.model(), w.state(), scratch, sensed);
                        observe_into(w, sensed, row);
                    },
                )
            })
        });
        out.into_pyarray(py)
    }

    /// Per cell: simulated time (s), (n,).
    fn times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Array1::from_iter(self.worlds.iter().map(World::time)).into_pyarray(py)
    }

    /// Per cell: the joint positions, (n, dof).
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let flat: Vec<f64> = self.worlds.iter().flat_map(|w| w.state().q().to_vec()).collect();
        Ok(Array2::from_shape_vec((self.worlds.len(), self.dof()), flat).map_err(runtime)?.into_pyarray(py))
    }

    /// Per cell: whether its step count reached the scenario's duration, (n,).
    fn truncated<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        Array1::from_iter(self.worlds.iter().map(|w| w.steps_taken() >= w.model().steps())).into_pyarray(py)
    }

    /// Per cell: pick-and-place cycles completed, (n,).
    fn cycles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        Array1::from_iter(self.worlds.iter().map(|w| w.state().task().cycles())).into_pyarray(py)
    }

    /// The velocity limits of the joints (rad/s or m/s).
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.base.robot().velocity_limits().to_vec().into_pyarray(py)
    }

    fn __repr__(&self) -> String {
        format!("CellBatch({:?}, n = {})", self.base.name(), self.worlds.len())
    }
}
