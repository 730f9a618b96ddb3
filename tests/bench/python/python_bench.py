#!/usr/bin/env python3
"""What the Python binding costs, against the same work in C++ measured in the same run.

    PYTHONPATH=build/python python3 tests/bench/python/python_bench.py [--repeat 3]

1. A controller call: the seed-001 single link (analytic, RK4 at 0.1 ms) with its
   controller at every step (50 000 calls in 5 s). Python controllers against C++ ones:
   - "null": Python `plant.set_joint_torques(zeros)` vs the built-in constant_torque
     (the binding alone: the GIL, the call, one array crossing into C++);
   - "pd": the built-in PD written again in Python (tests/python/pd.py: q(), qd(), the law
     on numpy scalars, set_joint_torques) vs the built-in pd.
   The cost per call is (wall time of the Python run - the C++ run) / calls.
2. Simulation.step(): N calls of step() from Python vs one step(N) (the C++ loop), on the
   same scene without a controller call per step; the cost per call is the difference / N.
3. The sloshing spacecraft (scenes/spacecraft_slosh.xml) at 1 kHz: physics step and
   controller period 1 ms (the scene's are 10 ms), 20 s simulated, with a quaternion PD
   written in Python vs the built-in pd_attitude: the realtime factor (simulated time /
   wall time) of each.

Times are CPU times of this process (steadier than wall time on a shared machine; the
engine and Python run on one thread here, so they are also the wall time of an idle
machine), each the best of --repeat runs. Nothing is asserted; the ratios are printed.
"""
import argparse
import math
import os
import pathlib
import re
import sys
import tempfile
import time

import numpy as np

import tvsim
import tvsim.testing as tt

REPO = pathlib.Path(__file__).resolve().parents[3]
sys.path.insert(0, str(REPO / "tests" / "python"))
from pd import PythonPD  # noqa: E402


class NullController(tvsim.Controller):
    """What constant_torque does: zero torque, and one log channel <name>.tau1."""

    def init(self, ctx):
        self.zero = np.zeros(ctx.plant.dof())
        ctx.channels.add(ctx.name + ".tau1", "N m", lambda: 0.0)

    def update(self, t, plant):
        plant.set_joint_torques(self.zero)


class QuaternionPD(tvsim.Controller):
    """tau = -Kp sgn(qe0) qe_vec - Kd w, qe = q_d^-1 q (body axes): a 1 kHz attitude law in
    plain Python floats (numpy's per-call overhead on 3-vectors, np.cross in particular,
    would cost more than the law)."""

    def init(self, ctx):
        self.tau = [0.0, 0.0, 0.0]
        for i, a in enumerate("xyz"):
            ctx.channels.add(f"{ctx.name}.tau.{a}", "N m", lambda i=i: self.tau[i])
        g = (0.2, -0.1, 0.15)  # the scene's target, a Gibbs vector
        n = math.sqrt(1.0 + g[0] ** 2 + g[1] ** 2 + g[2] ** 2)
        self.qd = (1.0 / n, -g[0] / n, -g[1] / n, -g[2] / n)  # q_d^-1
        self.kp, self.kd = 8.0, 40.0

    def update(self, t, plant):
        a0, a1, a2, a3 = self.qd
        b0, b1, b2, b3 = plant.base_pose().q
        w = plant.base_angular_velocity()
        e0 = a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3
        e1 = a0 * b1 + b0 * a1 + a2 * b3 - a3 * b2
        e2 = a0 * b2 + b0 * a2 + a3 * b1 - a1 * b3
        e3 = a0 * b3 + b0 * a3 + a1 * b2 - a2 * b1
        k = -self.kp if e0 >= 0 else self.kp
        self.tau = [k * e1 - self.kd * w[0], k * e2 - self.kd * w[1], k * e3 - self.kd * w[2]]
        plant.set_base_torque(self.tau)


def best(f, repeat):
    """The least CPU time of `repeat` runs of f (this process, all its threads: on a shared
    machine CPU time is steadier than wall time), and f's result."""
    out, t = None, math.inf
    for _ in range(repeat):
        t0 = time.process_time()
        out = f()
        t = min(t, time.process_time() - t0)
    return t, out


def controller_cost(repeat):
    s = tt.Scenario(REPO / "scenes" / "single_link_taylor.xml").set("period", "0.0001").record(["ctl.*"])
    gains = {"Kp": 400, "Kd": 40, "amplitude": 0.5, "frequency": 0.5}
    runs = {
        "null C++ (constant_torque)": s.copy().controller("ctl", "constant_torque", {"tau": 0}),
        "null Python": s.copy().controller("ctl", NullController, {}),
        "pd C++ (built-in pd)": s.copy().controller("ctl", "pd", gains),
        "pd Python (tests/python/pd.py)": s.copy().controller("ctl", PythonPD, gains),
    }
    t = {}
    calls = 50001
    for name, sc in runs.items():
        t[name], r = best(sc.run, repeat)
        assert r.ok(), r.reason
    print(f"1. a controller call, every step of the analytic single link ({calls} calls, best of {repeat})")
    for name, v in t.items():
        print(f"   {name:32s} {v:7.3f} s  {1e6 * v / calls:7.2f} us per step")
    null = (t["null Python"] - t["null C++ (constant_torque)"]) / calls
    pd = (t["pd Python (tests/python/pd.py)"] - t["pd C++ (built-in pd)"]) / calls
    print(f"   Python over C++, per call:  null {1e6 * null:.2f} us (the binding), pd {1e6 * pd:.2f} us "
          f"(the binding and the law in Python); run time ratio pd {t['pd Python (tests/python/pd.py)'] / t['pd C++ (built-in pd)']:.2f}x")
    return null, pd


def step_cost(repeat):
    scene = REPO / "tests" / "fixtures" / "scenes" / "minimal.xml"
    n = 2000

    def loop():
        sim = tvsim.Simulation(scene)
        for _ in range(n):
            sim.step()
        return sim

    def once():
        sim = tvsim.Simulation(scene)
        sim.step(n)
        return sim

    t_loop, a = best(loop, repeat)
    t_once, b = best(once, repeat)
    assert np.array_equal(a.state, b.state)
    per = (t_loop - t_once) / n
    print(f"2. Simulation.step() from Python: {n} x step() {t_loop:.4f} s, step({n}) {t_once:.4f} s "
          f"(the pendulum, {1e6 * t_once / n:.2f} us per physics step): {1e6 * per:.2f} us per call")
    return per


def slosh_1khz(repeat, seconds):
    text = (REPO / "scenes" / "spacecraft_slosh.xml").read_text()
    text = text.replace('<physics dt="0.01"', '<physics dt="0.001"')
    text = re.sub(r'(<controller name="ctl" type="\$\{controller\}" body="sc" period=)"0.01"', r'\1"0.001"', text)
    text = text.replace('<log decimation="10"', '<log decimation="100"')
    assert 'dt="0.001"' in text and 'period="0.001"' in text
    steps = int(round(seconds / 0.001))
    with tempfile.TemporaryDirectory() as d:
        os.makedirs(os.path.join(d, "scenes"))
        os.symlink(REPO / "assets", os.path.join(d, "assets"))
        scene = os.path.join(d, "scenes", "spacecraft_slosh_1khz.xml")
        with open(scene, "w") as f:
            f.write(text)
        c_t, c = best(lambda: tvsim.run(scene, max_steps=steps), repeat)
        p_t, p = best(lambda: tvsim.run(scene, controllers={"ctl": QuaternionPD}, max_steps=steps), repeat)
    assert c.steps == p.steps == steps, (c.reason, p.reason)
    print(f"3. spacecraft_slosh at 1 kHz, {seconds:g} s simulated ({steps} steps and calls, best of {repeat}):")
    print(f"   built-in pd_attitude (C++)  {c_t:6.3f} s CPU: realtime factor {seconds / c_t:6.1f}")
    print(f"   Python quaternion PD        {p_t:6.3f} s CPU: realtime factor {seconds / p_t:6.1f} "
          f"({1e6 * (p_t - c_t) / steps:.2f} us per call over C++)")
    return seconds / p_t


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--slosh-seconds", type=float, default=20.0)
    a = ap.parse_args()
    print(f"tvsim {tvsim.__version__}, Python {sys.version.split()[0]}, numpy {np.__version__}")
    controller_cost(a.repeat)
    step_cost(a.repeat)
    slosh_1khz(a.repeat, a.slosh_seconds)


if __name__ == "__main__":
    main()
