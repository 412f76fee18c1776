//! [`Cell`]: one simulated cell, stepped from Python.

use std::sync::Arc;
use std::time::Instant;

use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use safecell::math::{DVec3, quat_of};
use safecell::robot::{LinkId, point_jacobian};
use safecell::scenario::Scenario;
use safecell::sim::{CellModel, Scratch, Sensed, SummaryBuilder, World, sense, summary_context};

use crate::{ScenarioError, load, observe_into, runtime};

/// The joint velocities of a step: a float64 array of one per joint.
fn command<'a>(qdot: &'a Bound<'_, PyAny>, dof: usize) -> PyResult<PyReadonlyArray1<'a, f64>> {
    if let Ok(a) = qdot.cast::<PyArray1<f64>>() {
        return Ok(a.readonly());
    }
    let what = match qdot.getattr("dtype") {
        Ok(dtype) => format!("an array of {} with shape {}", dtype.str()?, qdot.getattr("shape")?.str()?),
        Err(_) => format!("a {}", qdot.get_type().name()?),
    };
    Err(PyTypeError::new_err(format!(
        "qdot must be a float64 NumPy array of shape ({dof},) (joint velocities, rad/s or m/s), not {what}"
    )))
}

/// The cell's state as a dict of NumPy arrays (see `Cell.state`).
fn state_dict<'py>(py: Python<'py>, world: &World, s: &Sensed) -> PyResult<Bound<'py, PyDict>> {
    let model = world.model();
    let robot = model.robot();
    let d = PyDict::new(py);
    let state = world.state();
    let p = s.proximity;
    let q = quat_of(&s.tool_pose);
    // The nearest co-worker (on the true bodies) is "the co-worker".
    let nearest = s.truth.coworker;
    let (body, motion) = (&s.bodies[nearest], &s.motions[nearest]);
    let parts: Vec<f64> =
        body.parts.iter().flat_map(|c| [c.a.x, c.a.y, c.a.z, c.b.x, c.b.y, c.b.z, c.radius]).collect();
    let positions: Vec<f64> = s.bodies.iter().flat_map(|b| [b.reference.x, b.reference.y]).collect();
    d.set_item("time", s.time)?;
    d.set_item("step", s.step)?;
    d.set_item("q", state.q().to_vec().into_pyarray(py))?;
    d.set_item("qd", state.qd().to_vec().into_pyarray(py))?;
    d.set_item("tcp", s.tcp.to_array().to_vec().into_pyarray(py))?;
    d.set_item("tcp_quaternion", vec![q.x, q.y, q.z, q.w].into_pyarray(py))?;
    d.set_item("goal", world.frame().goal.to_array().to_vec().into_pyarray(py))?;
    d.set_item("d_min", p.distance)?;
    d.set_item("p_r", p.robot_point.to_array().to_vec().into_pyarray(py))?;
    d.set_item("p_o", p.human_point.to_array().to_vec().into_pyarray(py))?;
    d.set_item("direction", p.direction.to_array().to_vec().into_pyarray(py))?;
    d.set_item("link", robot.link(p.link).name.clone())?;
    d.set_item("part", p.part.map(|q| q.name()))?;
    d.set_item("s_p", s.ssm.s_p)?;
    d.set_item("ssm_margin", s.ssm.margin)?;
    d.set_item("task_state", state.task().state().name())?;
    d.set_item("cycles", state.task().cycles())?;
    d.set_item("coworker", nearest)?;
    d.set_item("coworker_position", body.reference.truncate().to_array().to_vec().into_pyarray(py))?;
    d.set_item("coworker_heading", motion.heading)?;
    d.set_item("coworker_speed", motion.speed)?;
    d.set_item(
        "coworker_positions",
        Array2::from_shape_vec((s.bodies.len(), 2), positions).map_err(runtime)?.into_pyarray(py),
    )?;
    d.set_item("coworker_distances", s.distances.clone().into_pyarray(py))?;
    d.set_item(
        "coworker_parts",
        Array2::from_shape_vec((parts.len() / 7, 7), parts).map_err(runtime)?.into_pyarray(py),
    )?;
    Ok(d)
}

/// One simulated cell.
///
/// Make one with `Cell.from_scenario(path, set={...})` or
/// `Cell.from_toml(text)`. `step()` advances one control step of the
/// scenario's `sim.dt` with safecell's controller; `step(qdot)` with the
/// joint velocities given instead (rad/s or m/s, a float64 array of one per
/// joint; the drive lag and the joint limits still apply). `state` and the
/// Jacobians describe the cell as it is now, after the last step: at time
/// `state["time"]`, with the robot at `state["q"]`.
#[pyclass(module = "safecell._safecell", unsendable)]
pub(crate) struct Cell {
    scenario: Scenario,
    base: Arc<CellModel>,
    world: World,
    scratch: Scratch,
    sensed: Sensed,
    sensed_for: Option<u64>,
    summary: SummaryBuilder,
    stepping_time: f64,
    renderer: Option<safecell::render::Renderer>,
    /// The scenario's cell extent (of `base`, whatever seed a reset
    /// drew), swept on the first render: the presets frame it, so every
    /// episode is drawn from the same cameras.
    extent: Option<safecell::sim::Extent>,
}

impl Cell {
    fn new(scenario: Scenario) -> PyResult<Self> {
        let base = Arc::new(CellModel::from_scenario(&scenario).map_err(|e| ScenarioError::new_err(e.to_string()))?);
        Ok(Self {
            world: World::new(Arc::clone(&base)),
            scratch: Scratch::new(&base),
            sensed: Sensed::new(&base),
            sensed_for: None,
            summary: SummaryBuilder::new(summary_context(&base)),
            stepping_time: 0.0,
            renderer: None,
            extent: None,
            base,
            scenario,
        })
    }

    fn sensed(&mut self) -> &Sensed {
        let k = self.world.steps_taken();
        if self.sensed_for != Some(k) {
            sense(self.world.model(), self.world.state(), &mut self.scratch, &mut self.sensed);
            self.sensed_for = Some(k);
        }
        &self.sensed
    }
}

#[pymethods]
impl Cell {
    /// The cell a scenario file describes; `set` overrides keys as
    /// `--set KEY=VALUE` does (e.g. `{"controller.d0": 1.2}`). A bad
    /// scenario raises `ScenarioError` (a `ValueError`) with the CLI's
    /// messages.
    #[staticmethod]
    #[pyo3(signature = (path, set=None))]
    fn from_scenario(py: Python<'_>, path: &str, set: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Self::new(load(py, path, None, set)?)
    }

    /// The cell a scenario's TOML text describes (relative paths are taken
    /// from the current folder); `name` names it in messages.
    #[staticmethod]
    #[pyo3(signature = (text, set=None, name="scenario.toml"))]
    fn from_toml(py: Python<'_>, text: &str, set: Option<&Bound<'_, PyDict>>, name: &str) -> PyResult<Self> {
        Self::new(load(py, name, Some(text), set)?)
    }

    /// Back to the start: time 0, the robot at home, the co-worker at the
    /// start of its motion, the summary empty. With `seed`, the co-worker's
    /// random walk is drawn from it (`human.seed`); other motions ignore it.
    #[pyo3(signature = (seed=None))]
    fn reset(&mut self, seed: Option<u64>) {
        let model = match seed {
            Some(s) => Arc::new(self.base.with_walk_seed(s)),
            None => Arc::clone(&self.base),
        };
        self.summary = SummaryBuilder::new(summary_context(&model));
        self.world = World::new(model);
        self.sensed_for = None;
        self.stepping_time = 0.0;
    }

    /// One control step: with safecell's controller, or with `qdot` (joint
    /// velocities, rad/s or m/s, float64, one per joint) in its place.
    /// Returns d_min (m) at the step's start.
    #[pyo3(signature = (qdot=None))]
    fn step(&mut self, qdot: Option<&Bound<'_, PyAny>>) -> PyResult<f64> {
        let start = Instant::now();
        match qdot {
            None => self.world.step(),
            Some(q) => {
                let q = command(q, self.world.model().robot().dof())?;
                let slice = q.as_slice().map_err(|_| PyValueError::new_err("qdot must be a contiguous array"))?;
                self.world.step_commanded(slice).map_err(|e| PyValueError::new_err(format!("qdot: {e}")))?;
            }
        }
        let frame = self.world.frame();
        let Ok(()) = safecell::sim::FrameSink::record(&mut self.summary, &frame);
        self.stepping_time += start.elapsed().as_secs_f64();
        Ok(frame.proximity.distance)
    }

    /// Run `seconds` of simulated time (rounded to whole steps) with
    /// safecell's controller, at full speed, without the GIL.
    fn run(&mut self, py: Python<'_>, seconds: f64) -> PyResult<()> {
        if !seconds.is_finite() || seconds < 0.0 {
            return Err(PyValueError::new_err(format!("seconds must be a finite number >= 0, not {seconds}")));
        }
        let steps = (seconds / self.world.dt()).round() as u64;
        let (world, summary) = (&mut self.world, &mut self.summary);
        let elapsed = py.detach(|| {
            let start = Instant::now();
            for _ in 0..steps {
                world.step();
                let Ok(()) = safecell::sim::FrameSink::record(summary, &world.frame());
            }
            start.elapsed().as_secs_f64()
        });
        self.stepping_time += elapsed;
        Ok(())
    }

    /// Simulated time (s): the time of the next step.
    #[getter]
    fn time(&self) -> f64 {
        self.world.time()
    }

    /// Control steps taken since the start.
    #[getter]
    fn steps(&self) -> u64 {
        self.world.steps_taken()
    }

    /// Pick-and-place cycles completed (0 for `hold`).
    #[getter]
    fn cycles(&self) -> u32 {
        self.world.state().task().cycles()
    }

    /// The control period `sim.dt` (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.world.dt()
    }

    /// Steps in the scenario's `sim.duration`.
    #[getter]
    fn duration_steps(&self) -> u64 {
        self.world.model().steps()
    }

    /// The actuated joints' names, in `q` order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        let robot = self.world.model().robot();
        (0..robot.dof()).map(|i| robot.dof_name(i).to_string()).collect()
    }

    /// The links' names, in index order.
    #[getter]
    fn link_names(&self) -> Vec<String> {
        self.world.model().robot().links().iter().map(|l| l.name.clone()).collect()
    }

    /// Speed limits of the joints (rad/s or m/s).
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.world.model().robot().velocity_limits().to_vec().into_pyarray(py)
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.scenario.name.clone()
    }

    /// The cell now, as a dict: `time` (s), `step`, `q`, `qd` (the joint
    /// velocities of the last step), `tcp` (m), `tcp_quaternion` (x, y, z,
    /// w), `goal` (the task's goal at the last step, m), `d_min`, `p_r`,
    /// `p_o`, `direction` (S, unit, from P_o towards P_r), `link`, `part`,
    /// `s_p` and `ssm_margin` (m), `task_state`, `cycles`, and the
    /// co-worker nearest the robot on the true bodies: `coworker` (its
    /// index, 0 in a one-person cell), `coworker_position` (floor, m),
    /// `coworker_heading` (rad), `coworker_speed` (m/s), `coworker_parts`
    /// (16 × [a, b, radius]); and every co-worker's `coworker_positions`
    /// (m × 2, floor) and `coworker_distances` (true d_min to each, m).
    /// World frame, m, rad.
    #[getter]
    fn state<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.sensed();
        state_dict(py, &self.world, &self.sensed)
    }

    /// The observation of the Gymnasium environments, a float64 array of
    /// `2n + 8`: q, q̇, the TCP's error to the goal (3), the vector from P_r
    /// to P_o (3), d_min, the SSM margin.
    fn observe<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.sensed();
        let n = self.world.model().robot().dof();
        let mut out = vec![0.0; 2 * n + 8];
        observe_into(&self.world, &self.sensed, &mut out);
        out.into_pyarray(py)
    }

    /// The tool's 6 × n Jacobian at the TCP (rows: linear velocity, then
    /// angular velocity; world frame; one column per joint).
    fn jacobian<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let s = self.sensed();
        let n = s.tool_linear.len();
        let mut j = Array2::zeros((6, n));
        for c in 0..n {
            for r in 0..3 {
                j[[r, c]] = s.tool_linear[c][r];
                j[[r + 3, c]] = s.tool_angular[c][r];
            }
        }
        Ok(j.into_pyarray(py))
    }

    /// The 3 × n Jacobian of a point (world frame, m) on a link (its name
    /// or index): the point's linear velocity per joint velocity.
    fn point_jacobian<'py>(
        &mut self,
        py: Python<'py>,
        link: &Bound<'_, PyAny>,
        point: [f64; 3],
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let robot_links = self.link_names();
        let id = if let Ok(i) = link.extract::<usize>() {
            (i < robot_links.len()).then_some(i)
        } else {
            let name: String = link.extract().map_err(|_| PyTypeError::new_err("link must be a name or an index"))?;
            robot_links.iter().position(|l| *l == name)
        }
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "unknown link {} (links: {})",
                link.repr().map(|r| r.to_string()).unwrap_or_default(),
                robot_links.join(", ")
            ))
        })?;
        let model = Arc::clone(self.world.shared_model());
        let s = self.sensed();
        let mut lin = vec![DVec3::ZERO; model.robot().dof()];
        point_jacobian(model.robot(), &s.kin, LinkId(id), DVec3::from_array(point), &mut lin);
        let mut j = Array2::zeros((3, lin.len()));
        for (c, col) in lin.iter().enumerate() {
            for r in 0..3 {
                j[[r, c]] = col[r];
            }
        }
        Ok(j.into_pyarray(py))
    }

    /// What `summary.json` holds for the steps since the start (or the last
    /// `reset`), as a dict. `wall_time_s` is the time spent stepping.
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let json = serde_json::to_string(&self.summary.finish(self.stepping_time)).map_err(runtime)?;
        py.import("json")?.call_method1("loads", (json,))
    }

    /// The cell drawn by safecell's offscreen renderer: an RGB array of
    /// `height` × `width` × 3 (uint8), from a preset (`iso`, `front`,
    /// `side`, `top`) or a camera of the scenario's `[render.camera]`.
    #[pyo3(signature = (camera="iso", width=None, height=None))]
    fn render<'py>(
        &mut self,
        py: Python<'py>,
        camera: &str,
        width: Option<u32>,
        height: Option<u32>,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let spec = self.scenario.render.camera(camera).ok_or_else(|| {
            PyValueError::new_err(format!("unknown camera {camera:?} (known: {})", self.scenario.render.camera_names()))
        })?;
        let (w, h) = (width.unwrap_or(self.scenario.render.width), height.unwrap_or(self.scenario.render.height));
        if !(16..=8192).contains(&w) || !(16..=8192).contains(&h) {
            return Err(PyValueError::new_err(format!("{w}x{h}: width and height must be 16 to 8192 pixels")));
        }
        let base = &self.base;
        let extent = self.extent.get_or_insert_with(|| safecell::sim::cell_extent(base));
        let camera = safecell::recording::spec::camera(&spec, extent, w as f32 / h as f32);
        if self.renderer.is_none() {
            let backend = safecell::recording::spec::backend(None, self.scenario.render.backend);
            let gpu = safecell::render::Gpu::new(backend).map_err(runtime)?;
            self.renderer =
                Some(safecell::recording::renderer_with(&self.scenario, &self.world, gpu).map_err(runtime)?);
        }
        let Some(renderer) = self.renderer.as_mut() else { unreachable!("made above") };
        renderer.resize(w, h).map_err(|e| PyValueError::new_err(e.to_string()))?;
        renderer.set_d0(self.world.params().d0);
        let frame = self.world.frame();
        let mut rgba = Vec::new();
        renderer.render(&frame, &Default::default(), &camera, None, &mut rgba).map_err(runtime)?;
        let rgb: Vec<u8> = rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
        Ok(Array3::from_shape_vec((h as usize, w as usize, 3), rgb).map_err(runtime)?.into_pyarray(py))
    }

    fn __repr__(&self) -> String {
        format!("Cell({:?}, t = {:.3} s)", self.scenario.name, self.world.time())
    }
}
