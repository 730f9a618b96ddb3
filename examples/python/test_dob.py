"""The Python DOB controller (dob.py) under tvsim's test kit, with pytest.

The scene is tvsim's own single link of seed 001 (installed with tvsim):
I(t) = 3 + 1.5 sin(4 pi t) kg m^2, d(t) = 120 sin(3 pi t) N m, Coulomb and viscous
friction, q_d = 0.5 sin(pi t) rad, RK4 at 0.1 ms, control every 1 ms. Its two twins are the
paper's equation (plant="analytic") and a Bullet multibody whose inertia comes from a mass
sliding along the link (plant="bullet").

    python3 -m pytest examples/python        # with tvsim importable (the .deb, or PYTHONPATH)
"""
import numpy as np
import pytest

import tvsim
import tvsim.testing as tt

from dob import DobController

FEEDBACK = {"Kp": 2000, "Kd": 100}


def scene(plant):
    # The twins model Coulomb friction differently at a reversal (eq. 21's fc sgn(qd); the
    # Bullet joint sticks with qd = 0 while the other torques stay within fc), so they are
    # compared without it.
    return (tt.Scenario.installed("single_link_taylor.xml").set("fc", "0").plant(plant).duration(2.0)
            .record(["link*", "ctl.*"]))


def run_dob(plant):
    return scene(plant).controller("ctl", DobController, dict(FEEDBACK, I0=3, L=200)).run()


def run_pd(plant):
    # tvsim's built-in joint PD with the same gains and nominal inertia feed-forward
    return scene(plant).controller("ctl", "pd", dict(FEEDBACK, inertia=3, amplitude=0.5, frequency=0.5,
                                                      transient=0.5)).run()


@pytest.fixture(scope="module")
def runs():
    return {plant: run_dob(plant) for plant in ("analytic", "bullet")}


@pytest.mark.parametrize("plant", ["analytic", "bullet"])
def test_tracks_on_the_analytic_and_the_bullet_single_link(runs, plant):
    r = runs[plant]
    assert r.ok(), r.reason
    rms = r.metric("ctl.e1_rms")
    print(f"[ measured ] {plant}: RMS error after 0.5 s {rms:.3g} rad, peak {r.metric('ctl.e1_peak'):.3g} rad")
    assert rms < 5e-3
    # the metric the controller publishes is the RMS of its logged error channel
    e = tt.against(r, "ctl.e1", lambda t: 0.0, 0.5)
    assert e.rms == pytest.approx(rms, rel=0.05)


def test_the_analytic_and_the_bullet_twins_agree(runs):
    a, b = runs["analytic"], runs["bullet"]
    # the analytic plant logs link.q1; the Bullet twin, body link_bt, its joint joint1
    bh = b.history.renamed({"link_bt.joint1.q": "link.q1", "link_bt.joint1.qd": "link.qd1"})
    c = tt.compare(a, bh, ["link.q1", "link.qd1", "ctl.*"])
    print("[ measured ] analytic vs Bullet:\n" + c.report())
    assert c["link.q1"].max_abs < 1e-7, c.report()
    assert c["ctl.tau1"].max_abs < 1e-3 * c["ctl.tau1"].scale, c.report()


def test_the_observer_estimates_the_lumped_disturbance(runs):
    # On the analytic twin, d(I qd)/dt = tau + d(t) - fv qd - fc sgn(qd) (the paper's eq. 21),
    # so what the nominal model I0 qdd = tau + w misses is
    #   w = (I0 - I) qdd - Idot qd + d - fv qd - fc sgn(qd),
    # computed here from the logged I(t), d(t) and qd (qdd, Idot by differences). The
    # observer follows it with a lag of 1/L = 5 ms: within a tenth of its RMS.
    log = runs["analytic"].log
    t, qd, inertia, d = log["time"], log["link.qd1"], log["link.I"], log["link.d"]
    qdd, idot = np.gradient(qd, t), np.gradient(inertia, t)
    w = (3.0 - inertia) * qdd - idot * qd + d - 0.01 * qd - 3.0 * np.sign(qd)
    after = t >= 0.5
    err = log["ctl.what"][after] - w[after]
    rms_w = np.sqrt(np.mean(w[after] ** 2))
    print(f"[ measured ] RMS of w {rms_w:.3g} N m, of what - w {np.sqrt(np.mean(err ** 2)):.3g} N m")
    assert rms_w > 50.0
    assert np.sqrt(np.mean(err ** 2)) < 0.1 * rms_w


@pytest.mark.parametrize("plant", ["analytic", "bullet"])
def test_beats_the_pd_baseline_tenfold(runs, plant):
    dob, pd = runs[plant].metric("ctl.e1_rms"), run_pd(plant).metric("ctl.e1_rms")
    print(f"[ measured ] {plant}: RMS error PD {pd:.3g} rad, DOB {dob:.3g} rad: {pd / dob:.1f} times smaller")
    assert pd / dob > 10.0


def test_refuses_a_malformed_parameter_with_its_line():
    with pytest.raises(tvsim.InputError) as e:
        scene("analytic").controller("ctl", DobController, dict(FEEDBACK, I0="three")).run()
    assert "'I0'" in e.value.detail and e.value.line > 1
