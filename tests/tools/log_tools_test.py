#!/usr/bin/env python3
"""The log as tools read it (ctest `log_tools`): the one-liners of scenes/README.md work.

pandas and numpy read log.csv by its plain column names, the units come from the sidecar
log_columns.json, and h5py reads log.h5 equal to the CSV, with units as attributes.

Usage: log_tools_test.py TVSIM_BINARY SCENE WORK_DIR
"""
import json
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np
import pandas as pd


def main():
    tvsim, scene, work = sys.argv[1:4]
    run = os.path.join(work, "run")
    shutil.rmtree(run, ignore_errors=True)
    subprocess.run([tvsim, "run", scene, "--quiet", "--no-frames", "--no-plots", "--out", run], check=True)
    os.chdir(run)
    failures = []

    def check(ok, what):
        print(("ok    " if ok else "FAIL  ") + what)
        if not ok:
            failures.append(what)

    # The README's one-liners, as written there.
    df = pd.read_csv("log.csv")
    a = np.genfromtxt("log.csv", delimiter=",", names=True, deletechars="")
    units = {c["name"]: c["unit"] for c in json.load(open("log_columns.json"))["columns"]}
    f = h5py.File("log.h5", "r")

    check(list(df.columns[:2]) == ["time", "pendulum.q.q"], "pandas: plain column names " + str(list(df.columns[:3])))
    check(all(t.kind in "fi" for t in df.dtypes), "pandas: every column is numeric (no header row read as data)")
    check(df["ctl.e1"].shape == (61,), "pandas: df['ctl.e1'] has the 61 samples of 2 s at 30 Hz")
    check(a.dtype.names == tuple(df.columns), "numpy genfromtxt: the same names")
    exact = pd.read_csv("log.csv", float_precision="round_trip")
    check(all(np.array_equal(a[c], exact[c].to_numpy()) for c in df.columns),
          "numpy genfromtxt and pandas (round_trip) read the same doubles")
    check(units["time"] == "s" and units["ctl.e1"] == "rad" and units["ctl.tau1"] == "N m", "sidecar: units")
    check(list(f["/"]) == list(df.columns), "h5py: datasets in the CSV's column order (creation order)")
    check(all(np.array_equal(f[c][:], a[c]) for c in df.columns), "h5py: every dataset equals the CSV column, bit for bit")
    check(all(f[c].attrs["unit"] == units[c] for c in df.columns), "h5py: unit attributes equal the sidecar's")
    check(f["ctl.e1"].compression is None and f["ctl.e1"].chunks is not None,
          "h5py: chunked, uncompressed (raw data reaches the file as it is written)")
    manifest = json.load(open("manifest.json"))
    check(manifest["log"]["columns"] == "log_columns.json", "manifest names the sidecar")
    print(f"{len(failures) == 0 and 'passed' or 'failed'}: {len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
