//! Python bindings of patwin's step API ([`patwin::sim::Sim`]), built by maturin
//! (`pip install ./python`) as the extension module `patwin._patwin`, which the Python package
//! `patwin` re-exports.
//!
//! A run is a [`Sim<'static>`] owned by the Python object (`#[pyclass(unsendable)]`: it stays
//! on the thread that made it). Arrays come back as fresh numpy float64 arrays (copies: the
//! caller may keep them across ticks); the summary is the same JSON as `patwin run --summary`,
//! turned into Python by `json.loads`.

use std::path::PathBuf;

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use patwin::scenario::Profile;
use patwin::sim::{SignalSpec, Sim, WrongCurrents};

pyo3::create_exception!(
    _patwin,
    ScenarioError,
    PyValueError,
    "A scenario that cannot be read or built (a missing file, a malformed field): the message \
     is patwin's one-line error, naming the file and the field."
);

/// Ticks between two looks for a pending signal (Ctrl-C) in `step_n` and `run`: 0.1 s of
/// simulated time at 10 kHz, a few milliseconds of wall time.
const SIGNAL_EVERY: u64 = 1000;

/// A run of a scenario, one tick at a time (patwin's `Sim`).
///
/// `Sim(scenario, realism=None, out=None, duration=None, signals=None)`: `scenario` is the
/// JSON file, `realism` None (the scenario's own `realism` block), "ideal" or "realistic",
/// `out` the MCAP recording (None: none), `duration` (s) overrides the scenario's, `signals` a
/// list of `(name, unit)` the caller's controller records as `/signals` (their values go with
/// the currents: `step(currents, signals)`).
#[pyclass(unsendable, module = "patwin._patwin", name = "Sim")]
struct PySim {
    /// None once finished (`summary`, `close`, an interrupt in `step_n`).
    sim: Option<Sim<'static>>,
    /// The summary's dict, once finished.
    summary: Option<Py<PyAny>>,
    joints: usize,
    ts: f64,
    /// The caller's currents of the coming ticks (A).
    buf: Vec<f64>,
    /// The caller's values of the declared signals, and whether the last call gave any.
    signal_buf: Vec<f64>,
    signals_given: bool,
}

fn closed() -> PyErr {
    PyRuntimeError::new_err("the run is finished (summary() or close() was called)")
}

fn array<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A `serde::Serialize` value as Python data: its JSON through `json.loads`.
fn to_python<T: serde::Serialize>(py: Python<'_>, value: &T) -> PyResult<Py<PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

impl PySim {
    fn sim(&mut self) -> PyResult<&mut Sim<'static>> {
        self.sim.as_mut().ok_or_else(closed)
    }

    fn sim_ref(&self) -> PyResult<&Sim<'static>> {
        self.sim.as_ref().ok_or_else(closed)
    }

    /// Numbers from `obj` (a float64 numpy array, or any sequence of numbers) into `buf`.
    fn numbers(obj: &Bound<'_, PyAny>, buf: &mut Vec<f64>) -> PyResult<()> {
        buf.clear();
        if let Ok(arr) = obj.extract::<PyReadonlyArray1<'_, f64>>()
            && let Ok(slice) = arr.as_slice()
        {
            buf.extend_from_slice(slice);
        } else {
            buf.extend(obj.extract::<Vec<f64>>()?);
        }
        Ok(())
    }

    /// The caller's currents (and signal values) of the coming ticks, into `self.buf` and
    /// `self.signal_buf`: false when the scenario's controller is to run. Signal values without
    /// currents are a ValueError (the scenario's controller declares no signals).
    fn take_inputs(
        &mut self,
        currents: Option<&Bound<'_, PyAny>>,
        signals: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<bool> {
        let Some(obj) = currents else {
            if signals.is_some() {
                return Err(PyValueError::new_err(
                    "signals need currents: the scenario's own controller records no signals",
                ));
            }
            return Ok(false);
        };
        Self::numbers(obj, &mut self.buf)?;
        match signals {
            Some(values) => {
                Self::numbers(values, &mut self.signal_buf)?;
                self.signals_given = true;
            }
            None => self.signals_given = false,
        }
        Ok(true)
    }

    /// One tick with the inputs [`PySim::take_inputs`] read (none: the scenario's controller).
    fn tick_with(
        sim: &mut Sim<'static>,
        inputs: Option<(&[f64], Option<&[f64]>)>,
    ) -> Result<bool, WrongCurrents> {
        match inputs {
            None => Ok(sim.step()),
            Some((currents, None)) => sim.step_with(currents),
            Some((currents, Some(values))) => sim.step_with_signals(currents, values),
        }
    }

    /// The inputs read by [`PySim::take_inputs`], as [`PySim::tick_with`] takes them.
    fn inputs(&self, external: bool) -> Option<(&[f64], Option<&[f64]>)> {
        external.then(|| {
            (
                self.buf.as_slice(),
                self.signals_given.then_some(self.signal_buf.as_slice()),
            )
        })
    }

    /// Finishes the run (once) and keeps its summary.
    fn finish(&mut self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        if let Some(sim) = self.sim.take() {
            let summary = sim.finish();
            self.summary = Some(to_python(py, &summary)?);
        }
        self.summary
            .as_ref()
            .map(|s| s.clone_ref(py))
            .ok_or_else(closed)
    }

    /// Up to `n` ticks, holding the inputs, in batches of [`SIGNAL_EVERY`] run without the GIL
    /// (other Python threads run meanwhile), looking for signals between them: on Ctrl-C the
    /// run is marked interrupted and finished (its recording finalized) and the error
    /// re-raised.
    fn ticks(
        &mut self,
        py: Python<'_>,
        n: u64,
        currents: Option<&Bound<'_, PyAny>>,
        signals: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<u64> {
        let external = self.take_inputs(currents, signals)?;
        let mut k = 0;
        while k < n {
            let batch = (n - k).min(SIGNAL_EVERY);
            let mut sim = self.sim.take().ok_or_else(closed)?;
            let inputs = self.inputs(external);
            let unsent = AssertUnsent(&mut sim);
            let ran = py.detach(move || {
                // Through a method: the closure must capture the wrapper, not its field.
                let sim = unsent.into_inner();
                let mut ran = 0;
                while ran < batch {
                    match Self::tick_with(sim, inputs) {
                        Ok(true) => ran += 1,
                        Ok(false) => return Ok(ran),
                        Err(e) => return Err(e),
                    }
                }
                Ok(ran)
            });
            self.sim = Some(sim);
            let ran = ran.map_err(|e| PyValueError::new_err(e.to_string()))?;
            k += ran;
            if ran < batch {
                break;
            }
            if let Err(e) = py.check_signals() {
                self.sim()?.interrupt();
                self.finish(py)?;
                return Err(e);
            }
        }
        Ok(k)
    }
}

/// The run, handed to the closure `Python::detach` runs on this same thread while the GIL is
/// released. `Sim` is not `Send` (its controller and sinks are boxed trait objects), which
/// `detach` asks as a proxy for "holds nothing of Python's": this one holds no Python object
/// (the currents were copied out of Python before), and the closure never leaves the thread.
struct AssertUnsent<'s>(&'s mut Sim<'static>);

impl<'s> AssertUnsent<'s> {
    fn into_inner(self) -> &'s mut Sim<'static> {
        self.0
    }
}

// SAFETY: see the type's docs: the value is used only by `detach`'s closure, which runs on the
// thread that owns it, and it holds no Python object.
unsafe impl Send for AssertUnsent<'_> {}

#[pymethods]
impl PySim {
    #[new]
    #[pyo3(signature = (scenario, realism=None, out=None, duration=None, signals=None))]
    fn new(
        scenario: PathBuf,
        realism: Option<&str>,
        out: Option<PathBuf>,
        duration: Option<f64>,
        signals: Option<Vec<(String, String)>>,
    ) -> PyResult<Self> {
        let profile = realism
            .map(|name| name.parse::<Profile>())
            .transpose()
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let mut sim = Sim::from_file_as(&scenario, duration, profile)
            .map_err(|e| ScenarioError::new_err(e.to_string()))?;
        if let Some(out) = out {
            sim = sim.recording(out);
        }
        if let Some(signals) = signals {
            let specs = signals
                .into_iter()
                .map(|(name, unit)| SignalSpec::new(name, unit))
                .collect();
            sim = sim.with_signals(specs);
        }
        let joints = sim.setup().description().dof();
        let ts = sim.setup().scenario().ts_s;
        Ok(Self {
            sim: Some(sim),
            summary: None,
            joints,
            ts,
            buf: Vec::with_capacity(joints),
            signal_buf: Vec::new(),
            signals_given: false,
        })
    }

    /// Number of joints (6).
    #[getter]
    fn joints(&self) -> usize {
        self.joints
    }

    /// Sample time (s): one tick.
    #[getter]
    fn ts(&self) -> f64 {
        self.ts
    }

    /// The joints' names, URDF order.
    #[getter]
    fn joint_names(&self) -> PyResult<Vec<String>> {
        let sim = self.sim_ref()?;
        Ok(sim
            .setup()
            .description()
            .joints
            .iter()
            .map(|j| j.name.clone())
            .collect())
    }

    /// Indices of the joints the scenario controls (the others are to be held at their
    /// initial angle, their position command).
    #[getter]
    fn controlled(&self) -> PyResult<Vec<usize>> {
        Ok(self.sim_ref()?.setup().controlled().to_vec())
    }

    /// The run's simulated duration (s).
    #[getter]
    fn duration(&self) -> PyResult<f64> {
        Ok(self.sim_ref()?.setup().duration_s())
    }

    /// What the controller has for the coming tick: `t` (s, its sample time), `tick` (ticks
    /// run so far), `theta` (encoder angles, rad), `currents` (the last tick's current
    /// references, A), `theta_cmd` = θp + θa (rad) and `v_cmd` = vp + va (rad/s): the coming
    /// tick's commands, exactly what a Rust controller gets (numpy float64 arrays, per joint).
    fn sensed<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let sim = self.sim()?;
        let n = sim.upcoming_commands().len();
        let (mut theta_cmd, mut v_cmd) = (Vec::with_capacity(n), Vec::with_capacity(n));
        let s = sim.sensed();
        for c in s.commands {
            theta_cmd.push(c.theta_p + c.theta_a);
            v_cmd.push(c.v_p + c.v_a);
        }
        let d = PyDict::new(py);
        d.set_item("t", s.t)?;
        d.set_item("tick", s.tick)?;
        d.set_item("theta", array(py, s.theta))?;
        d.set_item("currents", array(py, s.currents))?;
        d.set_item("theta_cmd", array(py, &theta_cmd))?;
        d.set_item("v_cmd", array(py, &v_cmd))?;
        Ok(d)
    }

    /// The coming tick's commands in their parts, per joint: `theta_p`, `theta_a` (rad),
    /// `v_p`, `v_a` (rad/s), `f_p`, `f_a` (N m).
    fn commands<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.sim()?.upcoming_commands();
        let part = |f: fn(&patwin::control::Commands) -> f64| c.iter().map(f).collect::<Vec<_>>();
        let d = PyDict::new(py);
        d.set_item("theta_p", array(py, &part(|c| c.theta_p)))?;
        d.set_item("theta_a", array(py, &part(|c| c.theta_a)))?;
        d.set_item("v_p", array(py, &part(|c| c.v_p)))?;
        d.set_item("v_a", array(py, &part(|c| c.v_a)))?;
        d.set_item("f_p", array(py, &part(|c| c.f_p)))?;
        d.set_item("f_a", array(py, &part(|c| c.f_a)))?;
        Ok(d)
    }

    /// One tick. With `currents` (A, one per joint: a numpy array or a list) they replace the
    /// controller's (`Sim::step_with`); without, the scenario's own controller runs. False when
    /// the run had already ended (nothing ran). `signals`: the values of the signals declared
    /// by `Sim(..., signals=...)`, recorded at this tick (without them they hold their last
    /// values). A wrong number of currents or of signal values is a ValueError.
    #[pyo3(signature = (currents=None, signals=None))]
    fn step(
        &mut self,
        currents: Option<&Bound<'_, PyAny>>,
        signals: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<bool> {
        let external = self.take_inputs(currents, signals)?;
        let mut sim = self.sim.take().ok_or_else(closed)?;
        let result = Self::tick_with(&mut sim, self.inputs(external));
        self.sim = Some(sim);
        result.map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Up to `n` ticks, holding `currents` (zero-order hold: a controller slower than the
    /// twin's 10 kHz) and the `signals` values, or with the scenario's controller; the number
    /// run (fewer at the end). The GIL is released while it runs (other Python threads go
    /// on). Ctrl-C finishes the run (the recording is finalized) and raises KeyboardInterrupt.
    #[pyo3(signature = (n, currents=None, signals=None))]
    fn step_n(
        &mut self,
        py: Python<'_>,
        n: u64,
        currents: Option<&Bound<'_, PyAny>>,
        signals: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<u64> {
        self.ticks(py, n, currents, signals)
    }

    /// Runs the scenario's controller to the end; the number of ticks run.
    fn run(&mut self, py: Python<'_>) -> PyResult<u64> {
        self.ticks(py, u64::MAX, None, None)
    }

    /// True once the run has ended (its duration, a divergence, an error, an interrupt).
    fn is_done(&self) -> PyResult<bool> {
        Ok(self.sim_ref()?.is_done())
    }

    /// How the run stands: `{"kind": "completed"}` while it runs normally, else its ending as
    /// in the summary.
    fn ending(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_python(py, self.sim_ref()?.ending())
    }

    /// The twin's true joint state: `position` (rad), `velocity` (rad/s), `current` (A),
    /// `torque` (N m), `rotor_position` (rad, link side).
    fn truth<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.sim_ref()?.truth();
        let d = PyDict::new(py);
        d.set_item("position", array(py, &s.position))?;
        d.set_item("velocity", array(py, &s.velocity))?;
        d.set_item("current", array(py, &s.current))?;
        d.set_item("torque", array(py, &s.torque))?;
        d.set_item("rotor_position", array(py, &s.rotor_position))?;
        Ok(d)
    }

    /// The contact forces of the last step: `wall_n`, `operator_n` (N, magnitudes),
    /// `wall_force`, `operator_force` (N, world, 3-vectors), `wall_sensed_n`,
    /// `operator_sensed_n` (N, as the safety monitor's sensor reads them), `wall_at`,
    /// `operator_at` (None without contact, else `point` (m, world) and `link` (its name)).
    fn contact<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let sim = self.sim_ref()?;
        let c = sim.contact();
        let names = sim.setup().environment().contact_names();
        let d = PyDict::new(py);
        d.set_item("wall_n", c.wall_n)?;
        d.set_item("operator_n", c.operator_n)?;
        d.set_item("wall_force", array(py, c.wall_force.as_slice()))?;
        d.set_item("operator_force", array(py, c.operator_force.as_slice()))?;
        d.set_item("wall_sensed_n", c.wall_sensed_n)?;
        d.set_item("operator_sensed_n", c.operator_sensed_n)?;
        for (key, at) in [("wall_at", &c.wall_at), ("operator_at", &c.operator_at)] {
            match at {
                None => d.set_item(key, py.None())?,
                Some(at) => {
                    let a = PyDict::new(py);
                    a.set_item("point", array(py, at.point.coords.as_slice()))?;
                    let link = names.get(at.link as usize).cloned().unwrap_or_default();
                    a.set_item("link", link)?;
                    d.set_item(key, a)?;
                }
            }
        }
        Ok(d)
    }

    /// Each joint's nominal drive as the controller believes it (numpy arrays): `jn`
    /// (kg m²), `ktn` (N m/A), `gear_ratio`, `current_limit` (A), `coulomb` (N m), `viscous`
    /// (N m s/rad), `v_eps` (rad/s).
    fn nominal<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = self.sim_ref()?.setup().joint_params();
        let col = |f: fn(&patwin::control::NominalJoint) -> f64| {
            p.iter().map(|j| f(&j.nominal)).collect::<Vec<_>>()
        };
        let d = PyDict::new(py);
        d.set_item("jn", array(py, &col(|n| n.jn)))?;
        d.set_item("ktn", array(py, &col(|n| n.ktn)))?;
        d.set_item("gear_ratio", array(py, &col(|n| n.gear_ratio)))?;
        d.set_item("current_limit", array(py, &col(|n| n.current_limit)))?;
        d.set_item("coulomb", array(py, &col(|n| n.coulomb)))?;
        d.set_item("viscous", array(py, &col(|n| n.viscous)))?;
        d.set_item("v_eps", array(py, &col(|n| n.v_eps)))?;
        Ok(d)
    }

    /// The nominal model's gravity torques at the angles `theta` (rad → N m): what a built-in
    /// controller compensates.
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        theta: Vec<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.check_angles(&theta)?;
        let g = self.sim_ref()?.setup().model().gravity_torques(&theta);
        Ok(array(py, &g))
    }

    /// The diagonal of the nominal model's joint-space mass matrix at `theta` (kg m², rotor
    /// inertia included).
    fn mass_matrix_diagonal<'py>(
        &self,
        py: Python<'py>,
        theta: Vec<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.check_angles(&theta)?;
        let m = self.sim_ref()?.setup().model().mass_matrix_diagonal(&theta);
        Ok(array(py, &m))
    }

    /// Finishes the run (closes the recording, grades it) and returns its summary: the same
    /// JSON as `patwin run --summary`, as a dict. Later calls return the same dict.
    fn summary(&mut self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.finish(py)
    }

    /// As `summary()`, returning None (also done by the context manager and on deletion).
    fn close(&mut self, py: Python<'_>) -> PyResult<()> {
        self.finish(py).map(|_| ())
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    #[pyo3(signature = (*_args))]
    fn __exit__(
        &mut self,
        py: Python<'_>,
        _args: &Bound<'_, pyo3::types::PyTuple>,
    ) -> PyResult<bool> {
        self.finish(py)?;
        Ok(false)
    }
}

impl PySim {
    fn check_angles(&self, theta: &[f64]) -> PyResult<()> {
        if theta.len() != self.joints {
            return Err(PyValueError::new_err(format!(
                "{} angles for a {}-joint arm",
                theta.len(),
                self.joints
            )));
        }
        Ok(())
    }
}

/// Deleting the object (or the interpreter's exit) finishes a run not yet finished, so that
/// its recording is finalized.
impl Drop for PySim {
    fn drop(&mut self) {
        if let Some(sim) = self.sim.take() {
            drop(sim.finish());
        }
    }
}

/// What a recording holds, from its summary section (`patwin::record::read::summarize`):
/// `path`, `finalized`, `bytes`, `message_count`, `chunk_count`, `first_log_time_ns`,
/// `last_log_time_ns`, `topics` ({topic: {schema_name, schema_encoding, message_encoding,
/// message_count}}) and `metadata` (names). A file that is not MCAP is a ValueError.
#[pyfunction]
fn summarize<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let s =
        patwin::record::read::summarize(&path).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let d = PyDict::new(py);
    d.set_item("path", s.path.display().to_string())?;
    d.set_item("finalized", s.finalized)?;
    d.set_item("bytes", s.bytes)?;
    d.set_item("message_count", s.message_count)?;
    d.set_item("chunk_count", s.chunk_count)?;
    d.set_item("first_log_time_ns", s.first_log_time_ns)?;
    d.set_item("last_log_time_ns", s.last_log_time_ns)?;
    let topics = PyDict::new(py);
    for (name, t) in &s.topics {
        let td = PyDict::new(py);
        td.set_item("schema_name", &t.schema_name)?;
        td.set_item("schema_encoding", &t.schema_encoding)?;
        td.set_item("message_encoding", &t.message_encoding)?;
        td.set_item("message_count", t.message_count)?;
        topics.set_item(name, td)?;
    }
    d.set_item("topics", topics)?;
    d.set_item("metadata", s.metadata)?;
    Ok(d)
}

/// One custom topic of a recording as numpy arrays (`patwin::record::read_recording`):
/// `time_s` (log times, s), each numeric field as a 2-D float64 array (messages × values per
/// message), each single string field as a list, and the repeated string fields (`/signals`
/// `name` and `unit`, `/pa` `joint`) as lists from the first message, under `labels`. A
/// missing topic or a file that is not a recording is a ValueError.
#[pyfunction]
fn read_topic<'py>(py: Python<'py>, path: PathBuf, topic: &str) -> PyResult<Bound<'py, PyDict>> {
    let err = |e: &dyn std::fmt::Display| PyValueError::new_err(e.to_string());
    let rec = patwin::record::read_recording(&path, &[topic]).map_err(|e| err(&e))?;
    let table = rec
        .table(topic)
        .ok_or_else(|| PyValueError::new_err(format!("{}: no topic {topic}", path.display())))?;
    let d = PyDict::new(py);
    d.set_item("schema_name", &table.schema_name)?;
    d.set_item("time_s", array(py, &table.times_s()))?;
    for (name, column) in &table.columns {
        let flat = PyArray1::from_slice(py, &column.values);
        let rows = flat.reshape([column.rows(), column.width.max(1)])?;
        d.set_item(name, rows)?;
    }
    for (name, text) in &table.text {
        let values: Vec<&str> = (0..table.len()).map(|i| text.get(i)).collect();
        d.set_item(name, values)?;
    }
    d.set_item("labels", table.labels.clone())?;
    Ok(d)
}

#[pymodule]
fn _patwin(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySim>()?;
    m.add_function(wrap_pyfunction!(summarize, m)?)?;
    m.add_function(wrap_pyfunction!(read_topic, m)?)?;
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    Ok(())
}
