"""tvsim.run and tvsim.check: the same runs and logs as the tvsim command."""
import csv
import json
import math

import numpy as np
import pytest

import tvsim
from conftest import FIXTURES, SCENES, cli


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head = rows[0]
    cols = {h: np.array([float(r[i]) for r in rows[1:]]) for i, h in enumerate(head)}
    return head, cols


def test_run_and_cli_give_identical_logs(tvsim_bin, tmp_path):
    # A shipped scene on its Bullet twin: the command's run directory and tvsim.run's
    # (its in-memory log and its own log.csv) hold the same numbers, bit for bit.
    scene = SCENES / "single_link_taylor.xml"
    sets = {"plant": "bullet"}
    rc, _, err = cli(tvsim_bin, "run", scene, "--set", "plant=bullet", "--set", "period=0.002", "--out",
                     tmp_path / "cli", "--quiet", "--no-frames", "--no-plots")
    assert rc == 0, err
    sets["period"] = 0.002
    r = tvsim.run(scene, sets, out=tmp_path / "py")
    assert r.status == "done" and r.reason == ""
    head_cli, cli_cols = read_csv(tmp_path / "cli" / "log.csv")
    head_py, py_cols = read_csv(tmp_path / "py" / "log.csv")
    assert head_cli == head_py == list(r.log.keys())
    assert len(cli_cols["time"]) == 5001  # 5 s, logged every 10 steps of 0.1 ms, t = 0 included
    for name in head_cli:
        assert np.array_equal(cli_cols[name], r.log[name]), name  # exact: the CSV is shortest round-trip
        assert np.array_equal(cli_cols[name], py_cols[name]), name
    cli_summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert r.summary["status"] == cli_summary["status"] == "done"
    assert r.summary["steps"] == cli_summary["steps"] == r.steps == 50000
    assert r.summary["metrics"] == cli_summary["metrics"]
    assert r.metrics == {k: v["value"] for k, v in cli_summary["metrics"].items()}
    # The sidecar's units are the log's.
    cols = json.loads((tmp_path / "cli" / "log_columns.json").read_text())["columns"]
    assert {c["name"]: c["unit"] for c in cols} == r.log.units
    manifest = json.loads((tmp_path / "py" / "manifest.json").read_text())
    assert manifest["parameters"]["plant"] == {"value": "bullet", "overridden": True}


def test_log_arrays_are_read_only_views_of_one_record():
    r = tvsim.run(SCENES / "twolink_spinup.xml")
    log = r.log
    assert isinstance(log, dict) and list(log)[0] == "time"
    t = log["time"]
    assert t.dtype == np.float64 and t.ndim == 1 and t.flags.c_contiguous
    assert not t.flags.writeable and not t.flags.owndata  # a view, no copy
    with pytest.raises(ValueError):
        t[0] = 1.0
    for name, a in log.items():
        assert a.shape == t.shape, name
    # Two reads of a channel view the same memory (the history's), not two copies.
    assert np.shares_memory(log["arm.qd2"], r.history["arm.qd2"])
    assert log.units["time"] == "s" and log.units["arm.qd2"] == "rad/s"
    assert log.unit("hold.tau1") == "N m"
    # t = 0, 2 ms, ..., 10 s (log decimation 2 at dt = 1 ms): t = k dt exactly.
    assert len(t) == 5001
    assert np.array_equal(t, np.arange(5001) * 0.002) or np.max(np.abs(t - np.arange(5001) * 0.002)) < 1e-12
    assert r.time == pytest.approx(10.0, abs=1e-12)
    # The log outlives the result it came from.
    qd2 = log["arm.qd2"]
    del r, log
    assert math.isfinite(float(qd2[-1])) and qd2[-1] > 10.0  # link 2 spun up towards 20 rad/s
    df = tvsim.run(SCENES / "twolink_spinup.xml", max_steps=100).log.to_pandas()
    assert list(df.columns)[0] == "time" and len(df) == 51


def test_result_fields_follow_the_summary(tmp_path):
    r = tvsim.run(FIXTURES / "scenes" / "e2e_diverge_pd.xml", out=tmp_path / "run")
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert r.status == summary["status"] == "failed"
    assert r.reason == summary["reason"] and "non-finite" in r.reason
    assert r.summary == summary
    assert r.events == summary["events"]
    assert not r.ok
    with pytest.raises(tvsim.RunError) as e:
        r.raise_for_status()
    assert e.value.status == "failed" and e.value.reason == r.reason
    # The failed state is the log's last row, as in the command's log.csv.
    _, cols = read_csv(tmp_path / "run" / "log.csv")
    assert np.array_equal(cols["time"], r.log["time"])
    assert r.log["time"][-1] == pytest.approx(r.time)


def test_null_metrics_are_none():
    # A run stopped before its transient has measured nothing: the summary says null.
    r = tvsim.run(SCENES / "single_link_taylor.xml", max_steps=10)
    assert r.status == "interrupted"
    nulls = [k for k, v in r.summary["metrics"].items() if v["value"] is None]
    assert nulls, r.summary["metrics"]
    for k in nulls:
        assert r.metrics[k] is None
        assert r.metric(k) is None
    with pytest.raises(KeyError, match="no metric 'nope'"):
        r.metric("nope")


def test_check_accepts_what_run_starts(tvsim_bin):
    scene = SCENES / "spacecraft_slosh.xml"
    c = tvsim.check(scene)
    rc, out, _ = cli(tvsim_bin, "check", scene)
    assert rc == 0
    assert out.strip().endswith(str(c).split(": ", 1)[1]) and str(c) == f"{scene}: ok" + str(c).split(": ok", 1)[1]
    assert c.bodies == 1 and c.controllers == 1 and c.steps == 15000 and c.dt == 0.01


def test_frames_and_plots_need_a_run_directory():
    with pytest.raises(ValueError, match="out="):
        tvsim.run(SCENES / "twolink_spinup.xml", plots=True)


def test_plots_in_the_run_directory(tmp_path):
    r = tvsim.run(SCENES / "twolink_spinup.xml", {"u2": 2}, out=tmp_path / "r", plots=True, max_steps=200)
    assert r.status == "interrupted"  # plots are drawn for runs that are done only, as the command does
    r = tvsim.run(SCENES / "twolink_spinup.xml", {"u2": 2}, out=tmp_path / "r", plots=True, overwrite=True)
    assert r.ok and r.summary["plots"]["files"] == 4
    assert sorted(p.name for p in (tmp_path / "r" / "plots").iterdir())[0].endswith(".png")
    page = tvsim.report(tmp_path / "r")
    assert page.endswith("report.html") and "Joint rates" in open(page, encoding="utf-8").read()


CTRL_C = r"""
import json, os, signal, sys, threading, tvsim
threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
try:
    tvsim.run(sys.argv[1], out=sys.argv[2])
    print("no interrupt")
except KeyboardInterrupt:
    print("KeyboardInterrupt")
r = tvsim.run(sys.argv[1], max_steps=5)  # Python's own Ctrl-C handling is back, and runs go on
print(r.status)
"""


def test_ctrl_c_ends_the_run_as_interrupted_then_raises(tmp_path):
    import os
    import subprocess
    import sys
    # the minimal pendulum for a day: only the interrupt ends it
    scene = tmp_path / "long.xml"
    scene.write_text((FIXTURES / "scenes" / "minimal.xml").read_text().replace('duration="2"', 'duration="86400"'))
    out = tmp_path / "r"
    p = subprocess.run([sys.executable, "-c", CTRL_C, str(scene), str(out)], capture_output=True, text=True,
                       env=dict(os.environ), timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split() == ["KeyboardInterrupt", "interrupted"], p.stdout + p.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "interrupted" and s["reason"] == "KeyboardInterrupt"
    assert 0 < s["steps"] < 86400000
    _, cols = read_csv(out / "log.csv")
    assert cols["time"][-1] == pytest.approx(s["simulated_time"])  # the last state reached is logged


def test_every_log_file_and_the_record_hold_one_read_of_each_sample(tmp_path):
    # single_link_taylor's Bullet twin logs the prescribed-motion force (link_bt.slide.F,
    # the force of the last stage the physics evaluated) before link_bt.link1.d, whose
    # joint-space probe evaluates the dynamics again: a second read of a sample gives
    # another F. log.csv, log.h5 and the record in memory hold the same read.
    h5py = pytest.importorskip("h5py")
    text = (SCENES / "single_link_taylor.xml").read_text()
    text = text.replace('<log decimation="10" channels="link* ctl.*"/>',
                        '<log decimation="10" channels="link* ctl.*" format="csv hdf5"/>')
    assert 'format="csv hdf5"' in text
    scene = tmp_path / "single_link_taylor_h5.xml"
    scene.write_text(text)
    r = tvsim.run(scene, {"plant": "bullet", "period": 0.002}, out=tmp_path / "r", max_steps=5000)
    head, cols = read_csv(tmp_path / "r" / "log.csv")
    with h5py.File(tmp_path / "r" / "log.h5", "r") as f:
        assert list(f.keys()) == sorted(head) or set(f.keys()) == set(head)
        for name in head:
            assert np.array_equal(f[name][:], cols[name]), name
            assert np.array_equal(f[name][:], r.log[name]), name
    assert np.max(np.abs(r.log["link_bt.slide.F"])) > 10.0
