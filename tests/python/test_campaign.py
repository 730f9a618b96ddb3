"""Campaigns and reports from Python: the command's campaign, its table as rows."""
import csv
import json

import pytest

import tvsim
from conftest import FIXTURES, cli

GAINS = FIXTURES / "sweeps" / "gains.xml"


def test_a_sweep_gives_the_table_the_command_writes(tmp_path, tvsim_bin):
    c = tvsim.sweep(GAINS, tmp_path / "py", jobs=2)
    rc, _, err = cli(tvsim_bin, "sweep", GAINS, "--out", tmp_path / "cli", "--jobs", "2", "--quiet")
    assert c.exit_code == rc
    with open(tmp_path / "cli" / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(c) == len(c.table) == len(rows) > 1
    for mine, theirs in zip(c.table, rows):
        assert str(mine["case"]) == theirs["case"] and mine["status"] == theirs["status"]
        for p in c.parameters:
            assert mine[p] == theirs[p]
        for m in c.metric_names:
            unit = c.metric_units[m]
            key = f"{m}[{unit}]" if unit else m
            if mine[m] is None:
                assert theirs[key] == ""
            else:
                assert mine[m] == float(theirs[key])
    assert json.loads((tmp_path / "py" / "results.json").read_text())["rows"][0]["case"] == 0
    # a rerun keeps the finished cases; the table reads back the same
    again = tvsim.sweep(GAINS, tmp_path / "py")
    assert again.table == c.table == tvsim.campaign(tmp_path / "py").table
    page = tvsim.report(tmp_path / "py")
    assert page.endswith("report.html")


def test_the_table_as_a_dataframe(tmp_path):
    pandas = pytest.importorskip("pandas")
    c = tvsim.sweep(GAINS, tmp_path / "c")
    df = c.dataframe()
    assert isinstance(df, pandas.DataFrame) and len(df) == len(c.table)
    assert list(df.columns[:6]) == ["case", "seed", "status", "reason", "steps", "simulated_time"]
    assert set(c.parameters) <= set(df.columns) and set(c.metric_names) <= set(df.columns)


def test_report_of_runs_side_by_side(tmp_path):
    scene = FIXTURES / "sweeps" / "single_link_pd.xml"
    a = tvsim.run(scene, out=tmp_path / "a")
    b = tvsim.run(scene, {"kp": 800}, out=tmp_path / "b")
    assert a.ok and b.ok
    page = tvsim.report([tmp_path / "a", tmp_path / "b"], out=tmp_path / "both.html")
    text = open(page, encoding="utf-8").read()
    assert page == str(tmp_path / "both.html") and "ctl.e1_rms" in text
    with pytest.raises(ValueError):
        tvsim.report([tmp_path / "nothing"])
