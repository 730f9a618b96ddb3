"""Every error type with its file and line, and the message the command prints."""
import re

import pytest

import tvsim
from conftest import FIXTURES, SCENES, cli

MALFORMED = FIXTURES / "malformed"
LOC = re.compile(r"^(.*):(\d+): error: ")


@pytest.mark.parametrize("name", ["dt_negative.xml", "duplicate_body.xml", "include_error.xml", "mass_zero.xml",
                                  "controller_missing_type.xml", "parent_unknown.xml"])
def test_input_error_is_what_the_command_prints(tvsim_bin, name):
    scene = str(MALFORMED / name)
    rc, _, err = cli(tvsim_bin, "check", scene)
    assert rc == 2
    with pytest.raises(tvsim.InputError) as e:
        tvsim.check(scene)
    assert e.value.message == str(e.value) == err.strip()
    file, line = LOC.match(err).groups()
    assert e.value.file == file and e.value.line == int(line)
    assert e.value.element and e.value.detail and e.value.detail in e.value.message
    # run refuses the same input the same way, before writing anything
    with pytest.raises(tvsim.InputError) as r:
        tvsim.run(scene)
    assert r.value.message == e.value.message
    assert isinstance(e.value, ValueError) and isinstance(e.value, tvsim.Error)


def test_an_undeclared_override_is_refused_as_by_the_command(tvsim_bin):
    scene = str(SCENES / "twolink_spinup.xml")
    rc, _, err = cli(tvsim_bin, "check", scene, "--set", "nope=1")
    assert rc == 2
    with pytest.raises(tvsim.InputError) as e:
        tvsim.check(scene, {"nope": 1})
    assert e.value.message == err.strip()
    assert "nope" in e.value.detail


def test_a_python_controller_for_a_controller_the_scene_lacks():
    scene = str(SCENES / "twolink_spinup.xml")
    with pytest.raises(tvsim.InputError) as e:
        tvsim.run(scene, controllers={"ctl": tvsim.Controller()})
    assert e.value.file == scene and e.value.line == 1
    assert "no controller named 'ctl'" in str(e.value) and "hold" in str(e.value)


class ReadsGain(tvsim.Controller):
    def init(self, ctx):
        kp = ctx.params.number("Kp")
        if kp > 100:
            ctx.params.fail("Kp", "at most 100 for this controller")

    def update(self, t, plant):
        pass


def test_a_parameter_refused_by_a_python_controller_names_its_line():
    scene = str(SCENES / "twolink_spinup.xml")
    lines = open(scene).read().splitlines()
    kp_line = next(i + 1 for i, l in enumerate(lines) if 'Kp="2000"' in l)
    with pytest.raises(tvsim.InputError) as e:
        tvsim.check(scene, controllers={"hold": ReadsGain()})
    assert (e.value.file, e.value.line, e.value.element) == (scene, kp_line, "controller")
    assert "parameter 'Kp'" in e.value.detail and "at most 100" in e.value.detail
    # a malformed value: the engine's own typed read, at the same line
    with pytest.raises(tvsim.InputError) as e2:
        tvsim.testing.Scenario(scene).controller("hold", ReadsGain(), {"Kp": "fast"}).run()
    assert e2.value.line == lines.index(next(l for l in lines if "<controller" in l)) + 1
    assert "'Kp'" in e2.value.detail


class BrokenInit(tvsim.Controller):
    def init(self, ctx):
        raise ZeroDivisionError("no gains")

    def update(self, t, plant):
        pass


def test_an_exception_in_init_is_bad_input_at_the_controller():
    scene = str(SCENES / "twolink_spinup.xml")
    lines = open(scene).read().splitlines()
    with pytest.raises(tvsim.InputError) as e:
        tvsim.run(scene, controllers={"hold": BrokenInit()})
    assert e.value.line == next(i + 1 for i, l in enumerate(lines) if "<controller" in l)
    assert "Traceback (most recent call last)" in e.value.detail
    assert "ZeroDivisionError: no gains" in e.value.detail


def test_io_error_is_what_the_command_prints(tvsim_bin, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    scene = str(SCENES / "twolink_spinup.xml")
    out = str(blocker / "run")
    rc, _, err = cli(tvsim_bin, "run", scene, "--out", out, "--quiet", "--no-frames", "--no-plots")
    assert rc == 3
    with pytest.raises(tvsim.IoError) as e:
        tvsim.run(scene, out=out)
    assert e.value.message == err.strip()
    assert str(blocker) in str(e.value) and str(e.value) == e.value.message[len("error: "):]
    assert isinstance(e.value, OSError)
    assert blocker.read_text() == "not a directory"  # nothing lost


def test_run_error_when_stepping_a_finished_simulation():
    sim = tvsim.Simulation(SCENES / "twolink_spinup.xml")
    sim.step(5)
    r = sim.run()
    assert r.ok
    with pytest.raises(tvsim.RunError, match="has ended"):
        sim.step()
    with pytest.raises(tvsim.RunError):
        sim.run()
    sim.reset()
    assert sim.time == 0.0 and sim.step(3) == 3


def test_sweep_errors_name_the_sweep_line(tmp_path, tvsim_bin):
    sweep = str(FIXTURES / "sweeps" / "bad_param.xml")
    rc, _, err = cli(tvsim_bin, "sweep", sweep, "--out", tmp_path / "c1", "--quiet")
    assert rc == 2
    with pytest.raises(tvsim.InputError) as e:
        tvsim.sweep(sweep, tmp_path / "c2")
    assert e.value.message == err.strip()
    assert e.value.file and e.value.line


def test_a_run_directory_holding_a_run_is_refused_as_by_the_command(tvsim_bin, tmp_path):
    scene = str(SCENES / "twolink_spinup.xml")
    out = str(tmp_path / "r")
    first = tvsim.run(scene, out=out, max_steps=20)
    assert first.out == out
    before = (tmp_path / "r" / "summary.json").read_text()
    rc, _, err = cli(tvsim_bin, "run", scene, "--out", out, "--quiet", "--no-frames", "--no-plots")
    assert rc == 2
    with pytest.raises(tvsim.InputError) as e:
        tvsim.run(scene, out=out)
    assert e.value.message == err.strip() and "--overwrite" in e.value.message
    assert (tmp_path / "r" / "summary.json").read_text() == before  # the earlier run is intact
    again = tvsim.run(scene, out=out, overwrite=True, max_steps=30)
    assert again.steps == 30
