"""tvsim.Simulation: the run loop stepped from Python."""
import threading

import numpy as np
import pytest

import tvsim
from conftest import FIXTURES, SCENES
from pd import PythonPD

MINIMAL = FIXTURES / "scenes" / "minimal.xml"


def test_stepping_in_pieces_equals_one_run():
    scene = SCENES / "twolink_spinup.xml"
    whole = tvsim.run(scene)
    sim = tvsim.Simulation(scene)
    assert (sim.time, sim.steps, sim.dt, sim.duration, sim.ended) == (0.0, 0, 0.001, 10.0, False)
    taken = 0
    for n in (1, 2, 997, 3000, 1):
        taken += sim.step(n)
        assert sim.steps == taken and sim.time == taken * 0.001
    assert len(sim.log["time"]) == 2001  # samples at t = 0, 2 ms, ... up to the step reached
    r = sim.run()
    assert r.ok and r.steps == 10000 and sim.ended
    for name in whole.log:
        assert np.array_equal(whole.log[name], r.log[name]), name
    assert r.metrics == whole.metrics


def test_step_stops_at_the_end_of_the_run():
    sim = tvsim.Simulation(MINIMAL)
    assert sim.step(1500) == 1500
    assert sim.step(1000) == 500 and sim.ended and sim.time == 2.0
    assert sim.step(10) == 0
    assert sim.run().ok


def test_writing_the_state_is_starting_from_it():
    # The pendulum released from 0.3 rad by writing its state equals the scene started at 0.3.
    ref = tvsim.run(MINIMAL, {"q0": 0.3})
    sim = tvsim.Simulation(MINIMAL)
    assert sim.state_names == ["pendulum.q.q", "pendulum.q.qd"]
    x = sim.state
    assert x.dtype == np.float64 and x.shape == (2,) and x[0] == 0.5 and x[1] == 0.0
    x[0] = 0.3
    assert sim.state[0] == 0.5  # a copy
    sim.state = x
    assert sim.channel("pendulum.q.q") == 0.3 and sim.plant().q()[0] == 0.3
    r = sim.run()
    for name in ref.log:
        assert np.array_equal(ref.log[name], r.log[name]), name
    with pytest.raises(ValueError, match="expected 2 numbers"):
        tvsim.Simulation(MINIMAL).state = np.zeros(3)


def test_the_state_between_steps_and_reset():
    sim = tvsim.Simulation(SCENES / "spacecraft_slosh.xml", {"burn_start": 0.5, "burn_end": 1.0})
    names = sim.state_names
    assert names[:7] == ["sc.base.com.x", "sc.base.com.y", "sc.base.com.z", "sc.base.q_principal.w",
                         "sc.base.q_principal.x", "sc.base.q_principal.y", "sc.base.q_principal.z"]
    assert "sc.base.w_world.z" in names
    assert len(names) == len(sim.state) and len(set(names)) == len(names)
    x0 = sim.state
    sim.step(150)
    x1 = sim.state
    assert not np.array_equal(x0, x1)
    assert abs(np.linalg.norm(x1[3:7]) - 1.0) < 1e-12
    sim.reset()
    assert sim.time == 0.0 and np.array_equal(sim.state, x0)
    sim.step(150)
    assert np.array_equal(sim.state, x1)  # the same run again


def test_channels_and_plants_of_a_stepped_simulation():
    sim = tvsim.Simulation(SCENES / "twolink_spinup.xml")
    assert sim.plant_names == ["arm"]
    units = sim.channel_units
    values = sim.channels()
    assert set(units) == set(values) and units["arm.qd2"] == "rad/s"
    sim.step(500)
    assert sim.channel("arm.qd2") == sim.plant("arm").qd()[1] > 0
    with pytest.raises(KeyError):
        sim.channel("nope")
    with pytest.raises(KeyError, match="plants: arm"):
        sim.plant("nope")
    p = sim.plant()
    sim.reset()
    with pytest.raises(RuntimeError, match="no longer valid"):
        p.q()


def run_in_thread(fn, results, key):
    results[key] = fn()


def test_simulations_in_threads_equal_the_same_runs_alone():
    scenes = [(SCENES / "twolink_spinup.xml", None), (MINIMAL, None), (SCENES / "twolink_spinup.xml", PythonPD)]
    alone = [tvsim.run(s, controllers={"hold": c} if c else None) for s, c in scenes]
    results = {}
    threads = [threading.Thread(target=run_in_thread,
                                args=(lambda s=s, c=c: tvsim.Simulation(s, controllers={"hold": c} if c else None).run(),
                                      results, i))
               for i, (s, c) in enumerate(scenes)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for i, a in enumerate(alone):
        b = results[i]
        assert b.ok
        for name in a.log:
            assert np.array_equal(a.log[name], b.log[name]), (i, name)


def test_the_gil_is_released_while_the_engine_steps():
    # This thread notes the time while another steps a simulation for a second or two.
    # Had step() kept the GIL, this thread could not run while it steps: its notes would
    # have one gap as long as the step (less the interpreter's 5 ms switch interval at
    # either end). With the GIL released the gaps are the scheduler's, much shorter.
    import time
    sim = tvsim.Simulation(SCENES / "single_link_taylor.xml", {"plant": "bullet"})
    span = {}
    done = threading.Event()

    def stepper():
        span["start"] = time.perf_counter()
        sim.step(40000)
        span["end"] = time.perf_counter()
        done.set()

    notes = []
    t = threading.Thread(target=stepper)
    t.start()
    while not done.is_set():
        notes.append(time.perf_counter())
    t.join()
    assert sim.steps == 40000
    inside = [x for x in notes if span["start"] <= x <= span["end"]]
    edges = [span["start"]] + inside + [span["end"]]
    gap = max(b - a for a, b in zip(edges, edges[1:]))
    length = span["end"] - span["start"]
    assert gap < length / 3, (gap, length)


def test_a_simulation_refuses_a_second_caller_while_it_steps():
    class Reentrant(tvsim.Controller):
        def init(self, ctx):
            ctx.channels.add("hold.u", "N m", lambda: 0.0)

        def update(self, t, plant):
            if t > 0:
                self.sim.step()

    c = Reentrant()
    sim = tvsim.Simulation(SCENES / "twolink_spinup.xml", controllers={"hold": c})
    c.sim = sim
    assert sim.step(10) == 2  # the call at t = 2 ms raised: the run failed there
    assert sim.ended
    r = sim.run()
    assert r.status == "failed" and "this Simulation is stepping" in r.reason
