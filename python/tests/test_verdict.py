"""The built-in controller stepped from Python (`sim.step()` with no currents) is `patwin run`:
the same summary (objectives, ending, steps, forces, saturation, ...), all but the wall-clock
fields."""

import json

import patwin
from conftest import patwin_cli, scenario

WALL_CLOCK = {"wall_seconds", "realtime_factor"}


def test_stepping_the_built_in_controller_is_patwin_run(tmp_path):
    path = scenario("pvaf")
    out = tmp_path / "summary.json"
    proc = patwin_cli("run", path, "--duration", "0.3", "--no-record", "--quiet", "--summary", str(out))
    assert out.exists(), proc.stderr
    cli = json.loads(out.read_text())

    sim = patwin.Sim(path, duration=0.3)
    n = 0
    while sim.step():
        n += 1
    assert n == 3000 and sim.is_done()
    mine = sim.summary()
    assert sim.summary() is mine, "later calls return the same dict"

    assert mine["steps"] == cli["steps"] == 3000
    assert mine["ending"] == cli["ending"]
    assert mine["objectives"] == cli["objectives"]
    assert mine["failures"] == cli["failures"]
    strip = lambda s: {k: v for k, v in s.items() if k not in WALL_CLOCK}
    assert strip(mine) == strip(cli)


def test_run_and_step_n_are_the_same_ticks():
    path = scenario("pvaf")
    with patwin.Sim(path, duration=0.05) as a:
        assert a.run() == 500
        qa = a.truth()["position"]
    with patwin.Sim(path, duration=0.05) as b:
        assert b.step_n(123) == 123
        assert b.step_n(1000) == 377
        assert b.step_n(1) == 0
        qb = b.truth()["position"]
    assert (qa == qb).all()
