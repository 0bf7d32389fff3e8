"""A controller in Python is a controller in Rust: examples/pd_gravity.rs's law, written here
in numpy and stepped through `Sim.step(currents)`, gives the example's trajectory.

The example (a Rust `ArmController` inside the loop) prints `final true angles (rad): [...]`
(Rust's shortest round-trip form of each f64). The same law here reads what the bindings
expose between ticks: the encoder angles and the coming tick's commands (`sensed()`), the
nominal model's gravity and mass-matrix diagonal at those angles (`gravity`,
`mass_matrix_diagonal`), the nominal drives (`nominal()`), and keeps its own pseudo-derivative
(src/control/filter.rs, Tustin, primed at tick 0 as the example's `reset(theta, 0)`). Every
operation is the example's, in its order, in IEEE float64 (tanh through `math.tanh`, the C
library's, which Rust's `f64::tanh` calls too), so the final angles should agree to the bit;
the test asserts 1e-9 rad, the brief's tolerance, and reports the largest difference.
"""

import math
import re

import numpy as np

import patwin
from conftest import cargo_run, scenario

SECONDS = "0.5"
KP, KD, G_VELOCITY = 900.0, 60.0, 2000.0


def pd_gravity_in_python(path, seconds, out=None):
    """The example's law; with `out`, recorded with the example's own signals (`e_<joint>`,
    rad, and `v_<joint>`, rad/s)."""
    names = patwin.Sim(path, duration=1e-4).joint_names
    signals = [(f"e_{n}", "rad") for n in names] + [(f"v_{n}", "rad/s") for n in names]
    with patwin.Sim(path, duration=seconds, out=out, signals=signals if out else None) as sim:
        nom = sim.nominal()
        gain = nom["gear_ratio"] * nom["ktn"]
        limit = nom["current_limit"]
        gt = G_VELOCITY * sim.ts
        a, b = (2.0 - gt) / (2.0 + gt), 2.0 * G_VELOCITY / (2.0 + gt)
        th1 = v1 = None
        while True:
            s = sim.sensed()
            theta = s["theta"]
            if s["tick"] == 0:
                th1, v1 = theta.copy(), np.zeros_like(theta)
            v = a * v1 + b * (theta - th1)
            th1, v1 = theta, v
            tau_g = sim.gravity(theta)
            inertia = sim.mass_matrix_diagonal(theta)
            v_cmd = s["v_cmd"]
            sign = np.array([math.tanh(x) for x in v_cmd / nom["v_eps"]])
            friction = nom["coulomb"] * sign + nom["viscous"] * v_cmd
            tau = tau_g + friction + inertia * (KP * (s["theta_cmd"] - theta) + KD * (v_cmd - v))
            currents = np.clip(tau / gain, -limit, limit)
            values = np.concatenate([s["theta_cmd"] - theta, v]) if out else None
            if not sim.step(currents, values):
                break
        q = sim.truth()["position"]
        summary = sim.summary()
    return q, summary


def test_python_pd_is_the_rust_example():
    path = scenario("position")
    out = cargo_run(["--example", "pd_gravity", "--", path, SECONDS]).stdout
    line = re.search(r"final true angles \(rad\): \[(.*)\]", out)
    assert line, out
    rust = np.array([float(x) for x in line.group(1).split(",")])
    python, summary = pd_gravity_in_python(path, float(SECONDS))
    diff = np.max(np.abs(python - rust))
    print(f"largest difference of the final true angles: {diff:.3e} rad")
    assert diff <= 1e-9, (python, rust)
    assert summary["steps"] == 5000
    assert summary["ending"] == {"kind": "completed"}


def test_python_pd_records_the_rust_examples_signals(tmp_path):
    """Declared from Python (`Sim(..., signals=[(name, unit)])`, values with each step), the
    example's signals are recorded as in the Rust example, which declares them through
    `ArmController::signals`: the same names, units, log times and values."""
    path = scenario("position")
    rust, python = tmp_path / "rust.mcap", tmp_path / "python.mcap"
    cargo_run(["--example", "pd_gravity", "--", path, "0.2", str(rust)])
    pd_gravity_in_python(path, 0.2, out=str(python))
    a, b = patwin.read_topic(str(python), "/signals"), patwin.read_topic(str(rust), "/signals")
    assert a["schema_name"] == b["schema_name"] == "patwin.ControllerSignals"
    assert a["labels"] == b["labels"]
    assert a["labels"]["unit"] == ["rad"] * 6 + ["rad/s"] * 6
    assert a["value"].shape == b["value"].shape == (2000, 12)
    assert np.array_equal(a["time_s"], b["time_s"])
    diff = np.max(np.abs(a["value"] - b["value"]))
    assert diff <= 1e-9, f"largest difference {diff}"
    assert np.max(np.abs(a["value"][:, 6:])) > 1e-3, "the velocity estimates move"
