"""tvsim.testing: the test kit with Python controllers, on the analytic and Bullet twins."""
import math

import numpy as np
import pytest

import tvsim
import tvsim.testing as tt
from conftest import REPO, SCENES
from pd import PythonPD

TWINS = REPO / "tests" / "kit" / "scenes" / "rigid_body_twins.xml"


class BodyTorque(tvsim.Controller):
    """tau = (0, 0, torque) in body axes."""

    def init(self, ctx):
        self.torque = ctx.params.number("torque")
        self.calls = 0
        ctx.channels.add(ctx.name + ".calls", "", lambda: float(self.calls))

    def update(self, t, plant):
        self.calls += 1
        plant.set_base_torque((0.0, 0.0, self.torque))

    def finish(self, metrics):
        metrics.set("ctl.calls", float(self.calls), "")


def test_a_python_controller_on_the_analytic_and_the_bullet_single_link_agree():
    # A Python PD on seed 001's single link: the paper's equation (analytic) and a Bullet
    # multibody whose inertia comes from a sliding mass give the same motion. The twins model
    # Coulomb friction differently at a reversal (eq. 21's fc sgn(qd); the Bullet joint sticks
    # with qd = 0 while the other torques stay within fc), so they are compared without it.
    s = tt.Scenario.installed("single_link_taylor.xml").set("fc", "0")
    s.duration(1.0).controller("ctl", PythonPD, {"Kp": 400, "Kd": 40, "amplitude": 0.5, "frequency": 0.5})
    s.record(["link*", "ctl.*"])
    a = s.copy().plant("analytic").run()
    b = s.copy().plant("bullet").run()
    assert a.ok() and b.ok(), (a.reason, b.reason)
    assert "analytic" in a.stepper and "Bullet" in b.stepper
    bh = b.history.renamed({"link_bt.joint1.q": "link.q1", "link_bt.joint1.qd": "link.qd1"})
    c = tt.compare(a, bh, ["link.q1", "link.qd1", "ctl.e1"])
    assert [d.channel for d in c.channels] == ["link.q1", "link.qd1", "ctl.e1"]
    assert c.max_abs() < 1e-6, c.report()
    assert c["ctl.e1"].scale > 1e-3  # PD without a model does track, but not well: the check is not vacuous
    assert c["link.q1"].samples == 1001 and (c.t_begin, c.t_end) == (0.0, 1.0)
    e = a.log["ctl.e1"]
    assert isinstance(e, np.ndarray) and e.shape == (1001,)


def test_conserved_quantities_and_twins_with_a_python_controller():
    s = tt.Scenario(TWINS).controller("ctl", BodyTorque(), {"torque": 0})
    a = s.copy().plant("analytic").run()
    b = s.copy().plant("bullet").run()
    assert a.ok() and b.ok()
    assert len(a.history) == 201 and a.history.time()[-1] == 2.0
    for c in ("body.L.x", "body.L.y", "body.L.z", "body.energy"):
        d = tt.drift(a, c)
        assert d.max_abs < 1e-9 * max(1.0, d.scale), c
    bh = b.history.renamed("body_bt.", "body.")
    cmp = tt.compare(a, bh, ["body.L.*", "body.energy"])
    assert len(cmp.channels) == 4 and cmp.max_abs() < 1e-9, cmp.report()
    assert tt.drift(a, "body.wx").max_abs > 0.02  # the body tumbles: drift() sees change
    assert a.metric("ctl.calls") == 2001.0 and a.metrics["ctl.calls"].unit == ""


def test_against_a_closed_form_on_both_twins():
    izz, w0, torque = 4.0, 0.5, 0.2
    wz = lambda t: w0 + torque * t / izz  # noqa: E731
    for plant in ("analytic", "bullet"):
        r = tt.Scenario(TWINS).controller("ctl", BodyTorque, {"torque": torque}).set("w0", [0, 0, 0.5]).plant(plant).run()
        assert r.ok(), r.reason
        h = r.history.renamed("body_bt.base.", "body.").renamed("body_bt.", "body.")
        dw = tt.against(h, "body.wz", wz)
        de = tt.against(h, "body.energy", lambda t: 0.5 * izz * wz(t) ** 2)
        assert dw.max_abs < 1e-12 and de.max_abs < 1e-12, (plant, dw, de)
        assert dw.scale == pytest.approx(wz(2.0), abs=1e-12)
        # a wrong closed form is seen: the check can fail
        assert tt.against(h, "body.wz", lambda t: w0 + 1.01 * torque * t / izz).max_abs > 1e-3


def test_compare_interpolates_within_the_linear_bound():
    w, ha, hb = 3.0, 0.001, 0.01
    ta, tb = np.arange(2001) * ha, np.arange(201) * hb
    a = tt.History.from_columns(ta, {"x": np.sin(w * ta)}, {"x": "m"})
    b = tt.History.from_columns(tb, {"x": np.sin(w * tb)}, {"x": "m"})
    c = tt.compare(a, b)
    bound = hb * hb * w * w / 8
    assert 0.5 * bound < c["x"].max_abs <= bound and c["x"].samples == 2001
    shifted = tt.History.from_columns(ta, {"x": np.sin(w * ta) + 0.25})
    d = tt.compare(shifted, a, ["x"], 0.5, 1.5)
    assert d["x"].max_abs == pytest.approx(0.25, abs=1e-12) and (d.t_begin, d.t_end) == (0.5, 1.5)
    with pytest.raises(ValueError, match="matches no channel"):
        tt.compare(a, b, ["y*"])
    assert a.unit("x") == "m" and a.at("x", 0.0015) == pytest.approx(0.5 * (math.sin(w * 0.001) + math.sin(w * 0.002)))
    e = tt.derived(a, "x2", "m^2", lambda get: get("x") ** 2)
    assert e.channels() == ["x2"] and np.allclose(e["x2"], np.sin(w * ta) ** 2, rtol=0, atol=1e-15)


def test_results_from_run_and_the_kit_compare_alike(tmp_path):
    r = tvsim.run(SCENES / "twolink_spinup.xml")
    k = tt.Scenario(SCENES / "twolink_spinup.xml").run()
    c = tt.compare(r, k.log)
    assert c.max_abs() == 0.0 and len(c.channels) == len(r.log) - 1
    assert k.history.window(1.0, 2.0).time()[0] == 1.0
    k.history.write_csv(tmp_path / "h.csv")
    assert (tmp_path / "h.csv").read_text().splitlines()[0] == "time," + ",".join(k.history.channels())


def test_bad_input_in_a_scenario_names_the_line():
    with pytest.raises(tvsim.InputError, match="no_such_param"):
        tt.Scenario(TWINS).set("no_such_param", 1).run()
    with pytest.raises(tvsim.InputError, match="no controller named 'nope'"):
        tt.Scenario(TWINS).controller("nope", BodyTorque()).run()
    with pytest.raises(tvsim.InputError, match="matches no channel"):
        tt.Scenario(TWINS).record(["nothing.*"]).run()
    with pytest.raises(tvsim.InputError, match="no built-in controller 'pdq'"):
        tt.Scenario(TWINS).controller("ctl", "pdq", {}).run()
    with pytest.raises(KeyError, match="no metric 'nope'"):
        tt.Scenario(TWINS).controller("ctl", BodyTorque(), {"torque": 0}).duration(0.01).run().metric("nope")
