"""A Python controller's recording: the same topics (and counts, schemas) as the scenario's own
controller recorded by `patwin run`; Ctrl-C in `step_n`, and dropping the object, finalize it."""

import gc
import os
import subprocess

import numpy as np
import pytest

import patwin
from conftest import patwin_cli, scenario


def spring(sim):
    """A P controller with gravity compensation, currents from what `sensed()` gives."""
    nom = sim.nominal()
    gain = nom["gear_ratio"] * nom["ktn"]
    s = sim.sensed()
    return (sim.gravity(s["theta"]) + 50.0 * (s["theta_cmd"] - s["theta"])) / gain


def test_a_python_controllers_recording_has_the_rust_runs_topics(tmp_path):
    path = scenario("position")
    mine = tmp_path / "python.mcap"
    with patwin.Sim(path, duration=0.05, out=str(mine)) as sim:
        while sim.step(spring(sim)):
            pass
        summary = sim.summary()
    assert summary["recording"]["path"] == str(mine)
    builtin = tmp_path / "builtin.mcap"
    proc = patwin_cli("run", path, "--duration", "0.05", "--quiet", "--out", str(builtin))
    assert builtin.exists(), proc.stderr
    a, b = patwin.summarize(mine), patwin.summarize(builtin)
    assert a["finalized"] and b["finalized"]
    assert list(a["topics"]) == list(b["topics"])
    for topic, t in a["topics"].items():
        assert t["message_count"] == b["topics"][topic]["message_count"], topic
        assert t["schema_name"] == b["topics"][topic]["schema_name"], topic
    assert a["topics"]["/joints"]["message_count"] == 500
    with pytest.raises(ValueError):
        patwin.summarize(__file__)


def test_ctrl_c_in_step_n_finalizes_the_recording(tmp_path):
    out = tmp_path / "interrupted.mcap"
    sim = patwin.Sim(scenario("pvaf"), duration=30.0, out=str(out))
    sim.step_n(10)
    # Sent by another process (a thread of this one could not run: step_n holds the GIL), as
    # a terminal's Ctrl-C is.
    killer = subprocess.Popen(["sh", "-c", f"sleep 0.5; kill -INT {os.getpid()}"])
    try:
        with pytest.raises(KeyboardInterrupt):
            sim.step_n(300_000)
    finally:
        killer.wait()
    summary = sim.summary()
    assert summary["ending"] == {"kind": "interrupted"}
    assert 10 < summary["steps"] < 300_000
    rec = patwin.summarize(out)
    assert rec["finalized"]
    assert rec["topics"]["/joints"]["message_count"] == summary["steps"]


def test_dropping_a_sim_finalizes_its_recording(tmp_path):
    out = tmp_path / "dropped.mcap"
    sim = patwin.Sim(scenario("pvaf"), duration=1.0, out=str(out))
    sim.step_n(100)
    del sim
    gc.collect()
    rec = patwin.summarize(out)
    assert rec["finalized"] and rec["topics"]["/joints"]["message_count"] == 100
