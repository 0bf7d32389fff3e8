"""Python overhead of the bindings and real-time factors of a numpy PD (README, "Your own
controller" / "Speed").

    python python/bench.py [scenario] [seconds]

No recording (out=None), scenarios/position.json by default. Prints:
- the wall time of one tick inside Rust (`step_n(N, currents)`: one call, N ticks), of one
  `step(currents)` call, and of one `sensed()` call; the overhead per `step` call is the
  second minus the first;
- the real-time factor (simulated s / wall s) of a numpy PD with gravity compensation on six
  joints at 10 kHz (`sensed`, `gravity`, the law, `step` each tick) and at 1 kHz (the same
  every 10th tick, `step_n(10, currents)` holding it);
- the built-in controller's, for reference (`run()`).
"""

import os
import sys
import time

import numpy as np

# The installed package, not the source folder patwin/ beside this script.
sys.path = [p for p in sys.path if os.path.abspath(p or ".") != os.path.dirname(os.path.abspath(__file__))]
import patwin  # noqa: E402

PATH = sys.argv[1] if len(sys.argv) > 1 else "scenarios/position.json"
SECONDS = float(sys.argv[2]) if len(sys.argv) > 2 else 2.0
KP, KD = 400.0, 40.0  # N m/rad, N m s/rad


def per_tick_us():
    n = int(SECONDS / 1e-4)
    with patwin.Sim(PATH, duration=SECONDS) as sim:
        hold = sim.gravity(sim.sensed()["theta"]) / (sim.nominal()["gear_ratio"] * sim.nominal()["ktn"])
        half = n // 2
        t0 = time.perf_counter()
        sim.step_n(half, hold)
        rust = (time.perf_counter() - t0) / half
        t0 = time.perf_counter()
        for _ in range(n - half):
            sim.step(hold)
        call = (time.perf_counter() - t0) / (n - half)
    with patwin.Sim(PATH, duration=SECONDS) as sim:
        m = 20000
        t0 = time.perf_counter()
        for _ in range(m):
            sim.sensed()
        sensed = (time.perf_counter() - t0) / m
    return rust * 1e6, call * 1e6, sensed * 1e6


def pd(every):
    """Real-time factor of the numpy PD run every `every` ticks."""
    with patwin.Sim(PATH, duration=SECONDS) as sim:
        nom = sim.nominal()
        gain = nom["gear_ratio"] * nom["ktn"]
        limit = nom["current_limit"]
        ts = sim.ts * every
        g = min(2000.0, 0.5 / ts)  # pseudo-derivative cutoff (rad/s), below Nyquist
        a, b = (2 - g * ts) / (2 + g * ts), 2 * g / (2 + g * ts)
        th1 = v1 = None
        t0 = time.perf_counter()
        while True:
            s = sim.sensed()
            theta = s["theta"]
            if th1 is None:
                th1, v1 = theta, np.zeros_like(theta)
            v = a * v1 + b * (theta - th1)
            th1, v1 = theta, v
            tau = sim.gravity(theta) + KP * (s["theta_cmd"] - theta) + KD * (s["v_cmd"] - v)
            currents = np.clip(tau / gain, -limit, limit)
            if every == 1:
                if not sim.step(currents):
                    break
            elif sim.step_n(every, currents) < every:
                break
        wall = time.perf_counter() - t0
        steps = sim.summary()["steps"]
    return steps * 1e-4 / wall


def builtin():
    with patwin.Sim(PATH, duration=SECONDS) as sim:
        t0 = time.perf_counter()
        sim.run()
        return SECONDS / (time.perf_counter() - t0)


if __name__ == "__main__":
    rust, call, sensed = per_tick_us()
    print(f"{PATH}, {SECONDS} s simulated, no recording")
    print(f"one tick inside Rust (step_n):  {rust:7.2f} us")
    print(f"one step(currents) call:        {call:7.2f} us  (overhead {call - rust:.2f} us per call)")
    print(f"one sensed() call:              {sensed:7.2f} us")
    print(f"numpy PD at 10 kHz (step):      real-time factor {pd(1):.2f}")
    print(f"numpy PD at 1 kHz (step_n(10)): real-time factor {pd(10):.2f}")
    print(f"built-in controller (run()):    real-time factor {builtin():.2f}")
