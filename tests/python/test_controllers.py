"""Python controllers on the step bus: the same calls, hold and results as a C++ one."""
import numpy as np
import pytest

import tvsim
import tvsim.testing as tt
from conftest import FIXTURES, SCENES
from pd import PythonPD


class Logged(tvsim.Controller):
    """Declares <name>.u: the scenes log their controller's channels (a pattern that matches
    nothing is bad input)."""

    def init(self, ctx):
        self.ctx = ctx
        ctx.channels.add(ctx.name + ".u", "N m", lambda: 0.0)


class OffPD(PythonPD):
    """The PD with Kp one part in a million off."""

    def init(self, ctx):
        super().init(ctx)
        self.kp = self.kp * (1 + 1e-6)


def assert_same_logs(a, b, tol):
    assert list(a.log) == list(b.log)
    for name in a.log:
        d = np.max(np.abs(a.log[name] - b.log[name]))
        assert d <= tol, f"{name}: {d}"


def test_python_pd_equals_the_builtin_pd_on_the_analytic_arm():
    # The two-link arm's joint-1 PD (10 s, 5000 calls), replaced by the same law in Python.
    scene = SCENES / "twolink_spinup.xml"
    c = tvsim.run(scene)
    ctl = PythonPD()
    p = tvsim.run(scene, controllers={"hold": ctl})
    assert c.ok and p.ok, (c.reason, p.reason)
    assert ctl.calls == 5001  # t = 0, 2 ms, ..., 10 s: the period, and the final call
    assert_same_logs(c, p, 1e-12)
    assert np.max(np.abs(c.log["hold.tau1"])) > 10.0  # the PD does work against the disturbance
    # and the comparison sees a law that differs in the sixth digit of a gain
    off = tvsim.run(scene, controllers={"hold": OffPD()})
    assert np.max(np.abs(off.log["arm.q1"] - c.log["arm.q1"])) > 1e-9


def test_python_pd_equals_the_builtin_pd_on_a_bullet_plant():
    scene = FIXTURES / "scenes" / "outputs.xml"
    c = tvsim.run(scene)
    p = tvsim.run(scene, controllers={"ctl": PythonPD})  # a class: made once per run
    assert c.ok and p.ok
    assert_same_logs(c, p, 1e-12)


def test_python_pd_with_a_trajectory_equals_the_builtin_on_both_single_link_twins():
    gains = {"Kp": 400, "Kd": 40, "amplitude": 0.5, "frequency": 0.5}
    for plant in ("analytic", "bullet"):
        s = tt.Scenario(SCENES / "single_link_taylor.xml").plant(plant).duration(1.0).record(["link*", "ctl.e1", "ctl.tau1"])
        c = s.copy().controller("ctl", "pd", gains).run()
        p = s.copy().controller("ctl", PythonPD(), gains).run()
        assert c.ok() and p.ok(), (c.reason, p.reason)
        cmp = tt.compare(p, c)
        assert cmp.max_abs() <= 1e-12, cmp.report()
        assert cmp["ctl.e1"].scale > 1e-3


class Recorder(tvsim.Controller):
    """Writes tau = (t, -t) and records when it was called and what it read."""

    def __init__(self):
        self.times, self.q, self.inits, self.resets, self.finished = [], [], 0, 0, None

    def init(self, ctx):
        self.inits += 1
        self.ctx = ctx
        self.n = ctx.plant.dof()
        ctx.channels.add(f"{ctx.name}.calls", "1", lambda: float(len(self.times)))

    def reset(self):
        self.resets += 1

    def update(self, t, plant):
        self.times.append(t)
        self.q.append(plant.q())
        plant.set_joint_torques(np.full(self.n, t))

    def finish(self, metrics):
        metrics.set(f"{self.ctx.name}.calls", len(self.times), "1")
        metrics.set(f"{self.ctx.name}.nothing", float("nan"), "rad")
        metrics.unavailable(f"{self.ctx.name}.never", "s", "not measured")
        self.finished = True


def test_calls_at_the_period_and_commands_held_between_them():
    rec = Recorder()
    sim = tvsim.Simulation(SCENES / "twolink_spinup.xml", controllers={"hold": rec})
    assert rec.inits == 1 and rec.resets == 1
    ctx = rec.ctx
    assert (ctx.name, ctx.dt, ctx.period, ctx.duration) == ("hold", 0.001, 0.002, 10.0)
    assert isinstance(ctx.seed, int)
    assert rec.times == []  # nothing runs before the first step
    held = []
    for k in range(7):
        sim.step()
        held.append(sim.channel("arm.tau1"))
    # update at t = 0, 2, 4, 6 ms (t = k dt exactly), and each command held over two steps
    assert rec.times == [0.0, 2 * 0.001, 4 * 0.001, 6 * 0.001]
    assert held == [0.0, 0.0, 0.002, 0.002, 0.004, 0.004, 0.006]
    r = sim.run()
    assert r.ok and rec.finished
    assert rec.times[-1] == 10000 * 0.001 and len(rec.times) == 5001
    assert r.metrics["hold.calls"] == 5001.0
    assert r.metrics["hold.nothing"] is None and r.metrics["hold.never"] is None
    assert r.summary["metrics"]["hold.never"]["reason"] == "not measured"
    assert r.metric_units["hold.nothing"] == "rad"
    assert r.log["hold.calls"][-1] == 5001.0 and r.log.units["hold.calls"] == "1"
    # what update read is the state the log holds at the same time
    q1 = np.array([q[0] for q in rec.q])
    t = r.log["time"]
    assert np.array_equal(q1[::1][: len(t)], r.log["arm.q1"])


def test_an_exception_in_update_fails_the_run_with_its_traceback(tmp_path):
    class Bad(Logged):
        def update(self, t, plant):
            if t >= 0.5:
                raise ValueError(f"gain schedule undefined at t = {t}")
            plant.set_joint_torques([0.0, 0.0])

    r = tvsim.run(SCENES / "twolink_spinup.xml", controllers={"hold": Bad()}, out=tmp_path / "r")
    assert r.status == "failed"
    assert "at t = 0.5 s" in r.reason and "Python controller 'hold' raised in update()" in r.reason
    assert "Traceback (most recent call last)" in r.reason and "in update" in r.reason
    assert "ValueError: gain schedule undefined at t = 0.5" in r.reason
    assert r.summary["reason"] == r.reason and r.log["time"][-1] == pytest.approx(0.5)
    assert (tmp_path / "r" / "summary.json").exists()


def test_a_keyboard_interrupt_in_a_controller_ends_the_run_as_interrupted(tmp_path):
    class CtrlC(Logged):
        def update(self, t, plant):
            if t >= 0.1:
                raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        tvsim.run(SCENES / "twolink_spinup.xml", controllers={"hold": CtrlC()}, out=tmp_path / "r")
    import json
    s = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert s["status"] == "interrupted" and "KeyboardInterrupt" in s["reason"]


def test_a_controller_can_stop_the_run():
    class Stopper(Logged):
        def update(self, t, plant):
            if t >= 1.0:
                self.ctx.stop("failed", "the error left its bound")

    r = tvsim.run(SCENES / "twolink_spinup.xml", controllers={"hold": Stopper()})
    assert r.status == "failed" and r.reason == "controller 'hold': the error left its bound"
    assert r.time == pytest.approx(1.0)


def test_the_plant_proxies_expire_with_their_run():
    rec = Recorder()
    tvsim.run(SCENES / "twolink_spinup.xml", controllers={"hold": rec})
    with pytest.raises(RuntimeError, match="no longer valid"):
        rec.ctx.plant.q()
    with pytest.raises(RuntimeError, match="no longer valid"):
        rec.ctx.params.number("Kp")


def test_plant_reads_on_the_spacecraft():
    class Reader(Logged):
        def init(self, ctx):
            super().init(ctx)
            self.rows = []

        def update(self, t, plant):
            pose = plant.base_pose()
            m = plant.composite()
            self.rows.append((t, pose.q, plant.base_angular_velocity(), m.mass, m.inertia, plant.angular_momentum()))
            plant.set_base_torque([0.0, 0.0, 0.01])

    rd = Reader()
    r = tvsim.run(SCENES / "spacecraft_slosh.xml", {"burn_start": 1, "burn_end": 2}, controllers={"ctl": rd},
                  max_steps=300)
    assert r.status == "interrupted"
    t, q, w, mass, inertia, h = rd.rows[-1]
    assert q.shape == (4,) and w.shape == (3,) and inertia.shape == (3, 3) and h.shape == (3,)
    assert abs(np.linalg.norm(q) - 1.0) < 1e-12
    assert np.allclose(inertia, inertia.T, atol=1e-12) and np.all(np.linalg.eigvalsh(inertia) > 0)
    assert 150.0 < mass < 190.0  # the bus and the hydrazine of the scene
    assert w[2] > 0.0  # spun up about z by the torque
