"""docs/python.md: its example runs, and every name it gives exists."""
import os
import re
import subprocess
import sys

import pytest

import tvsim
import tvsim.testing
from conftest import REPO

DOC = (REPO / "docs" / "python.md").read_text()


def code_block_after(text, marker):
    lines = text[text.index(marker):].splitlines()[1:]
    while not lines[0].startswith("    "):
        lines = lines[1:]
    block = []
    for l in lines:
        if not l.startswith("    ") and l.strip():
            break
        block.append(l[4:])
    return "\n".join(block).strip() + "\n"


def test_the_quick_start_runs_and_plots(tmp_path):
    pytest.importorskip("matplotlib")
    code = code_block_after(DOC, "tests/python/test_docs.py runs these")
    assert code.count("\n") == 5 and "tvsim.run(" in code and "plt.plot(" in code
    env = dict(os.environ, MPLBACKEND="Agg")
    p = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    png = tmp_path / "wx.png"
    assert png.stat().st_size > 10000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_every_name_the_doc_gives_exists():
    names = set(re.findall(r"`(tvsim(?:\.testing)?\.[A-Za-z_]+)", DOC))
    assert len(names) > 15
    for n in sorted(names):
        parts = n.split(".")
        obj = tvsim
        for p in parts[1:]:
            assert hasattr(obj, p), n
            obj = getattr(obj, p)
    for cls, members in [(tvsim.Result, "status reason ok steps time wall_time metrics metric_units metric events summary "
                                        "log out raise_for_status"),
                         (tvsim.Simulation, "step time steps dt duration ended state state_names channel channels "
                                            "channel_units plant plant_names log run reset"),
                         (tvsim.Plant, "name time dof joint_names q qd read_q read_qd floating_base base_pose "
                                       "base_linear_velocity base_angular_velocity set_joint_torques set_base_torque "
                                       "set_base_force applied_base_torque composite composite_inertia_rate "
                                       "angular_momentum truth"),
                         (tvsim.Params, "number integer boolean string vector positive non_negative has keys loc_of fail"),
                         (tvsim.Context, "name plant params channels dt period duration seed stop"),
                         (tvsim.testing.Scenario, "installed data_dir set plant duration seed controller "
                                                  "controller_params record every out_dir allow_root copy run"),
                         (tvsim.testing.History, "time channels unit has at window renamed write_csv from_columns"),
                         (tvsim.Campaign, "dataframe")]:
        for m in members.split():
            assert hasattr(cls, m) or m in ("status", "reason", "steps", "time", "wall_time", "metrics", "metric_units",
                                            "events", "summary", "log", "out"), (cls, m)
            assert m in DOC, m
