"""Bad input is a Python exception carrying patwin's one-line message."""

import json

import numpy as np
import pytest

import patwin
from conftest import ROOT, scenario


def test_a_missing_scenario_file(tmp_path):
    missing = tmp_path / "nope.json"
    with pytest.raises(patwin.ScenarioError) as e:
        patwin.Sim(str(missing))
    msg = str(e.value)
    assert "nope.json" in msg and "\n" not in msg
    assert isinstance(e.value, ValueError)


def test_a_malformed_scenario(tmp_path):
    doc = json.loads((ROOT / "scenarios" / "pvaf.json").read_text())
    doc["duration_sss"] = 1.0
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    with pytest.raises(patwin.ScenarioError) as e:
        patwin.Sim(bad)  # a path-like works as well as a str
    msg = str(e.value)
    assert "bad.json" in msg and "duration_sss" in msg and "\n" not in msg


def test_a_bad_value(tmp_path):
    doc = json.loads((ROOT / "scenarios" / "pvaf.json").read_text())
    doc["duration_s"] = "long"
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    with pytest.raises(ValueError, match="duration_s"):
        patwin.Sim(str(bad))


def test_the_wrong_number_of_currents():
    with patwin.Sim(scenario("pvaf"), duration=0.01) as sim:
        with pytest.raises(ValueError, match=r"^5 currents for a 6-joint arm$"):
            sim.step(np.zeros(5))
        with pytest.raises(ValueError, match=r"^7 currents for a 6-joint arm$"):
            sim.step([0.0] * 7)
        with pytest.raises(ValueError, match=r"^5 currents for a 6-joint arm$"):
            sim.step_n(3, np.zeros(5))
        with pytest.raises(TypeError):
            sim.step("abcdef")
        assert sim.sensed()["tick"] == 0, "nothing ran"
        assert sim.step([0.0] * 6) and sim.step(np.zeros(6, dtype=np.int64))
        with pytest.raises(ValueError, match="5 angles"):
            sim.gravity([0.0] * 5)


def test_an_unknown_realism_profile():
    with pytest.raises(ValueError, match=r"^'bogus' is not a realism profile \(ideal, realistic\)$"):
        patwin.Sim(scenario("pvaf"), realism="bogus")


def test_a_finished_run():
    sim = patwin.Sim(scenario("pvaf"), duration=0.001)
    assert sim.close() is None
    assert sim.summary()["steps"] == 0
    with pytest.raises(RuntimeError, match="finished"):
        sim.step()
    with pytest.raises(RuntimeError, match="finished"):
        sim.truth()
