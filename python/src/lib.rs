//! `terrasim` for Python: the engine's `Sim` over PyO3, its state as numpy
//! arrays, runs and checks as functions, errors as Python exceptions.

use std::path::PathBuf;
use std::sync::Arc;

use numpy::{PyArray1, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use terrasim::run::{RunError, RunOptions};
use terrasim::sim::{Model, Sim as Engine, SimError, State};

create_exception!(
    _terrasim,
    TerrasimError,
    PyException,
    "Any error terrasim reports."
);
create_exception!(
    _terrasim,
    ScenarioError,
    TerrasimError,
    "A scenario file, or a value in it, is unusable (`file` and `field` say which)."
);
create_exception!(
    _terrasim,
    UrdfError,
    TerrasimError,
    "A robot URDF is unusable."
);
create_exception!(
    _terrasim,
    CommandError,
    TerrasimError,
    "A drive command does not fit the robot."
);
create_exception!(
    _terrasim,
    SimulationError,
    TerrasimError,
    "The run diverged or its monitor stopped it (the outputs so far are written)."
);
create_exception!(
    _terrasim,
    InternalError,
    TerrasimError,
    "terrasim failed inside (a bug): the interpreter goes on."
);

/// A Python exception for `e`, with `file` and `field` set where terrasim
/// names them.
fn sim_err(e: SimError) -> PyErr {
    let text = e.to_string();
    let (err, file, field) = match &e {
        SimError::Scenario(s) => (
            ScenarioError::new_err(text),
            s.file().map(|f| f.to_path_buf()),
            s.field().map(str::to_string),
        ),
        SimError::Field(f) => (
            ScenarioError::new_err(text),
            Some(f.file.clone()),
            Some(f.field.clone()),
        ),
        SimError::Urdf(u) => (UrdfError::new_err(text), Some(u.file.clone()), None),
        SimError::Command { .. } | SimError::ForeignState => {
            (CommandError::new_err(text), None, None)
        }
        SimError::Diverged { .. } | SimError::Stopped { .. } | SimError::Halted(_) => {
            (SimulationError::new_err(text), None, None)
        }
        SimError::Threads { .. } => (TerrasimError::new_err(text), None, None),
        // The terrain, surface and soil libraries and the gain files are
        // the scenario's inputs.
        _ => (ScenarioError::new_err(text), None, None),
    };
    Python::attach(|py| {
        let v = err.value(py);
        let _ = v.setattr("file", file.map(|f| f.display().to_string()));
        let _ = v.setattr("field", field);
    });
    err
}

fn run_err(e: RunError) -> PyErr {
    match e {
        RunError::Sim(s) => sim_err(*s),
        RunError::Scenario(s) => sim_err(SimError::Scenario(Box::new(s))),
        RunError::Diverged { error, .. } => sim_err(*error),
        other => TerrasimError::new_err(other.to_string()),
    }
}

/// `f`, with a Rust panic turned into `InternalError` (never an abort).
fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => {
            let what = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            Err(InternalError::new_err(format!("terrasim panicked: {what}")))
        }
    }
}

/// `set=` as `--set` overrides: a dict {path: value} or a list of
/// "PATH=VALUE" strings.
fn overrides(set: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<String>> {
    let Some(set) = set else {
        return Ok(Vec::new());
    };
    if let Ok(d) = set.cast::<PyDict>() {
        let mut out = Vec::new();
        for (k, v) in d.iter() {
            // A Python bool is TOML's `true`/`false`; a str goes as written
            // (a bare word is a string, as with --set); anything else as
            // Python prints it (numbers, lists of numbers).
            let v = if let Ok(b) = v.extract::<bool>() {
                b.to_string()
            } else if let Ok(s) = v.extract::<String>() {
                s
            } else {
                v.str()?.to_string()
            };
            out.push(format!("{}={v}", k.str()?));
        }
        return Ok(out);
    }
    set.extract::<Vec<String>>()
}

fn load(scenario: PathBuf, set: Option<&Bound<'_, PyAny>>) -> PyResult<Arc<Model>> {
    let o = overrides(set)?;
    let refs: Vec<&str> = o.iter().map(String::as_str).collect();
    guarded(|| Model::load(&scenario, &refs).map(Arc::new).map_err(sim_err))
}

/// A run of a scenario, stepped from Python (`step`), read as numpy arrays
/// (`state`, `wheels`), driven (`set_torques`, `set_speed_targets`), and
/// branched (`snapshot`, `restore`). Values are SI (m, rad, s, N, N m);
/// arrays are copies, never views of the engine.
#[pyclass(module = "terrasim")]
struct Sim {
    sim: Engine,
}

/// A copy of a run's whole state (`Sim.snapshot`), for `Sim.restore`.
#[pyclass(module = "terrasim", frozen)]
struct Snapshot {
    state: State,
}

/// Ticks per chunk of `step`: about 0.05 s of simulated time, so that Ctrl-C
/// is honoured within 0.1 s of simulated work.
fn chunk(dt: f64) -> u64 {
    ((0.05 / dt).round() as u64).max(1)
}

#[pymethods]
impl Sim {
    /// A run of the scenario file `scenario` (its seed unless `seed`), with
    /// `set` overrides as `terrasim run --set` takes them.
    #[new]
    #[pyo3(signature = (scenario, *, seed=None, set=None))]
    fn new(scenario: PathBuf, seed: Option<u64>, set: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let model = load(scenario, set)?;
        let sim = guarded(|| Engine::new(model, seed).map_err(sim_err))?;
        Ok(Self { sim })
    }

    /// Tick length, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.sim.dt()
    }

    /// Simulated time, s.
    #[getter]
    fn time(&self) -> f64 {
        self.sim.time()
    }

    /// Ticks done.
    #[getter]
    fn tick(&self) -> u64 {
        self.sim.tick()
    }

    /// Ticks in the scenario's duration.
    #[getter]
    fn ticks(&self) -> u64 {
        self.sim.model().ticks()
    }

    /// Robot names, in scenario order.
    #[getter]
    fn robots(&self) -> Vec<String> {
        self.sim.model().robot_names().map(str::to_string).collect()
    }

    /// Advance `n` ticks with the GIL released; Ctrl-C stops it within
    /// 0.1 s of simulated work (raising KeyboardInterrupt).
    #[pyo3(signature = (n=1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
        let per = chunk(self.sim.dt());
        let mut left = n;
        while left > 0 {
            let k = left.min(per);
            let sim = &mut self.sim;
            py.detach(|| guarded(|| sim.step_n(k).map_err(sim_err)))?;
            left -= k;
            py.check_signals()?;
        }
        Ok(())
    }

    /// Every robot's state, a dict of float64 arrays of shape (n_robots, k):
    /// `position` (x, y, z, m), `rpy` (rad), `velocity` (body frame u, v,
    /// w, m/s), `yaw_rate` (rad/s, k = 1), `pivot` (rad, k = pivots of the
    /// robot with the most; missing ones 0). Copies.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let robots: Vec<_> = self.sim.robots().collect();
        let n = robots.len();
        let pivots = robots
            .iter()
            .map(|r| r.pivot_angles().len())
            .max()
            .unwrap_or(0);
        let d = PyDict::new(py);
        let table = |k: usize, f: &dyn Fn(&terrasim::sim::RobotView) -> Vec<f64>| -> PyResult<_> {
            let mut flat = Vec::with_capacity(n * k);
            for r in &robots {
                let mut v = f(r);
                v.resize(k, 0.0);
                flat.extend(v);
            }
            PyArray1::from_vec(py, flat).reshape([n, k])
        };
        d.set_item("position", table(3, &|r| r.position().to_vec())?)?;
        d.set_item("rpy", table(3, &|r| r.rpy().to_vec())?)?;
        d.set_item("velocity", table(3, &|r| r.velocity().to_vec())?)?;
        d.set_item("yaw_rate", table(1, &|r| vec![r.yaw_rate()])?)?;
        d.set_item("pivot", table(pivots, &|r| r.pivot_angles())?)?;
        Ok(d)
    }

    /// Robot `robot`'s wheels (index or name), a dict of (n_wheels,) float64
    /// arrays: `slip`, `slip_angle` (rad), `fx`, `fy`, `fz` (N), `sinkage`
    /// (m), `torque` (N m), `speed` (rad/s); and `names` (URDF links).
    fn wheels<'py>(
        &self,
        py: Python<'py>,
        robot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let k = self.index(robot)?;
        let r = self.sim.robot(k);
        let ws: Vec<_> = r.wheels().collect();
        let d = PyDict::new(py);
        let col = |f: &dyn Fn(&terrasim::sim::WheelView) -> f64| {
            PyArray1::from_vec(py, ws.iter().map(f).collect())
        };
        d.set_item("slip", col(&|w| w.slip()))?;
        d.set_item("slip_angle", col(&|w| w.slip_angle()))?;
        d.set_item("fx", col(&|w| w.fx()))?;
        d.set_item("fy", col(&|w| w.fy()))?;
        d.set_item("fz", col(&|w| w.fz()))?;
        d.set_item("sinkage", col(&|w| w.sinkage()))?;
        d.set_item("torque", col(&|w| w.torque()))?;
        d.set_item("speed", col(&|w| w.speed()))?;
        let names: Vec<&str> = ws.iter().map(|w| w.name()).collect();
        d.set_item("names", PyList::new(py, names)?)?;
        Ok(d)
    }

    /// Drive robot `robot`'s driven wheels with these torques (N m, one per
    /// driven wheel in URDF order, or one for all) from the next tick.
    fn set_torques(&mut self, robot: &Bound<'_, PyAny>, torques: Vec<f64>) -> PyResult<()> {
        let k = self.index(robot)?;
        self.sim.set_torques(k, &torques).map_err(sim_err)
    }

    /// Drive robot `robot`'s driven wheels to these speeds (rad/s) through
    /// its own speed loop, from the next tick.
    fn set_speed_targets(&mut self, robot: &Bound<'_, PyAny>, speeds: Vec<f64>) -> PyResult<()> {
        let k = self.index(robot)?;
        self.sim.set_speed_targets(k, &speeds).map_err(sim_err)
    }

    /// A copy of the whole state now.
    fn snapshot(&self) -> Snapshot {
        Snapshot {
            state: self.sim.snapshot(),
        }
    }

    /// Go back to `snap` (of this run's scenario): the run continues bit
    /// for bit as it did from there.
    fn restore(&mut self, snap: &Snapshot) -> PyResult<()> {
        self.sim.restore(&snap.state).map_err(sim_err)
    }

    /// The run's summary so far: summary.json's content, as a dict.
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json(
            py,
            &serde_json::to_string(&self.sim.summary()).expect("json"),
        )
    }

    /// Run to the scenario's end (the GIL released), writing the outputs of
    /// `terrasim run` into `out` (run.mcap, layout.json, summary.json,
    /// plots) when given; returns the summary as a dict.
    #[pyo3(signature = (out=None))]
    fn run<'py>(&mut self, py: Python<'py>, out: Option<PathBuf>) -> PyResult<Bound<'py, PyAny>> {
        match out {
            None => {
                let left = self.ticks().saturating_sub(self.tick());
                self.step(py, left)?;
                self.summary(py)
            }
            Some(out) => {
                let opts = RunOptions {
                    out,
                    mcap: true,
                    plots: true,
                    ..Default::default()
                };
                let sim = &mut self.sim;
                let (summary, _, diverged) =
                    py.detach(|| guarded(|| terrasim::run::run_sim(sim, &opts).map_err(run_err)))?;
                if let Some(e) = diverged {
                    return Err(sim_err(*e));
                }
                json(py, &serde_json::to_string(&summary).expect("json"))
            }
        }
    }
}

impl Sim {
    /// A robot given by index or by name.
    fn index(&self, robot: &Bound<'_, PyAny>) -> PyResult<usize> {
        let n = self.sim.robot_count();
        if let Ok(k) = robot.extract::<usize>() {
            return if k < n {
                Ok(k)
            } else {
                Err(CommandError::new_err(format!(
                    "no robot {k}: the run has {n}"
                )))
            };
        }
        let name: String = robot.extract()?;
        self.sim
            .model()
            .robot_index(&name)
            .ok_or_else(|| CommandError::new_err(format!("no robot named `{name}`")))
    }
}

/// JSON text as Python objects.
fn json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// Run scenario `scenario` to its end as `terrasim run` does (outputs into
/// `out` when given); returns summary.json's content as a dict.
#[pyfunction]
#[pyo3(signature = (scenario, out=None, seed=None, set=None))]
fn run<'py>(
    py: Python<'py>,
    scenario: PathBuf,
    out: Option<PathBuf>,
    seed: Option<u64>,
    set: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut sim = Sim::new(scenario, seed, set)?;
    sim.run(py, out)
}

/// Check a scenario (.toml) or a URDF (.urdf) as `terrasim check` does:
/// None, or the error.
#[pyfunction]
fn check(path: PathBuf) -> PyResult<()> {
    guarded(|| terrasim::run::check(&path).map(|_| ()).map_err(run_err))
}

/// The compiled extension of the `terrasim` package.
#[pymodule]
fn _terrasim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Sim>()?;
    m.add_class::<Snapshot>()?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    let py = m.py();
    for (name, e) in [
        ("TerrasimError", py.get_type::<TerrasimError>()),
        ("ScenarioError", py.get_type::<ScenarioError>()),
        ("UrdfError", py.get_type::<UrdfError>()),
        ("CommandError", py.get_type::<CommandError>()),
        ("SimulationError", py.get_type::<SimulationError>()),
        ("InternalError", py.get_type::<InternalError>()),
    ] {
        m.add(name, e)?;
    }
    Ok(())
}
