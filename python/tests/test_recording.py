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
    # Sent by another process, as a terminal's Ctrl-C is.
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


def test_step_n_lets_other_python_threads_run():
    """`step_n` releases the GIL while it steps (re-taking it between batches of 1000 ticks to
    look for Ctrl-C): a Python thread that notes the time in a loop keeps noting it during the
    call. Were the GIL held, no Python bytecode of another thread could run between the call's
    start and its end, so none of its notes would fall inside the call's middle 80 %."""
    import threading
    import time

    sim = patwin.Sim(scenario("pvaf"), duration=4.0)
    sim.step_n(10)
    notes, stop = [], threading.Event()

    def counter():
        while not stop.is_set():
            notes.append(time.perf_counter())

    t = threading.Thread(target=counter)
    t.start()
    try:
        t0 = time.perf_counter()
        sim.step_n(30_000)
        t1 = time.perf_counter()
    finally:
        stop.set()
        t.join()
    sim.close()
    span = t1 - t0
    inside = sum(1 for x in notes if t0 + 0.1 * span < x < t1 - 0.1 * span)
    assert inside > 100, f"{inside} notes of the other thread during a {span:.3f} s step_n"
