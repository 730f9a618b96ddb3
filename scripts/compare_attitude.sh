#!/usr/bin/env bash
# Seed 000's attitude controllers on every plant: one markdown table.
#
#   scripts/compare_attitude.sh [--tvsim ./build/tvsim] [--out runs/compare_attitude]
#                               [--plants "paper_sac spacecraft_transfer spacecraft_slosh spacecraft_slosh_tracking"]
#                               [--controllers "sac adaptive_slotine_li pd_attitude computed_torque_attitude"]
#   scripts/compare_attitude.sh --campaign runs/slosh_mass_eta
#
# Runs `tvsim run scenes/<plant>.xml --set controller=<c> --no-frames --no-plots` for each
# pair (each scene's own gains, documented in the scene), reads summary.json and log.csv
# with python3's standard library and prints, per pair: RMS and peak attitude error after
# the scene's transient, peak and RMS commanded torque, fuel the attitude thrusters burnt
# (total tank mass burnt minus what the main engine burnt, integrated from its logged
# flow; "-" when the actuator draws none), and the final parameter error |ahat - a| of the
# adaptive laws against the plant's current inertia (relative in brackets). A second table
# follows the adaptive laws' relative parameter error |ahat - a(t)| / |a(t)| through the run
# (at 0, 1/4, 1/2, 3/4 and the end of the duration; a(t) the plant's inertia of reference).
#
# --campaign DIR summarises a finished `tvsim sweep scenes/sweeps/slosh_mass_eta.xml --out DIR`
# instead: per (fill, eta), the RMS error's mean and standard deviation over the seeds, the
# worst seed's peak error, the mean RMS torque and the mean final relative parameter error.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
tvsim="${TVSIM_BIN:-$here/build/tvsim}"
out="runs/compare_attitude"
plants="paper_sac spacecraft_transfer spacecraft_slosh spacecraft_slosh_tracking"
controllers="sac adaptive_slotine_li pd_attitude computed_torque_attitude"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --tvsim) tvsim="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --plants) plants="$2"; shift 2 ;;
    --controllers) controllers="$2"; shift 2 ;;
    --campaign) campaign="$2"; shift 2 ;;
    -h|--help) sed -n 2,20p "$0"; exit 0 ;;
    *) echo "compare_attitude.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
if [[ -n "${campaign:-}" ]]; then
  python3 - "$campaign/results.csv" <<'PY'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
groups = {}
for r in rows:
    groups.setdefault((float(r["fill"]), float(r["eta"])), []).append(r)
g = lambda x: f"{x:.3g}"
col = lambda rs, k: [float(r[k]) for r in rs]
print("| fill [kg/tank] | eta [1/s] | RMS error, mean +- sd over the seeds [rad] | peak error, worst seed [rad] "
      "| RMS torque, mean [N m] | final parameter error (rel.), mean | cases done |")
print("|---|---|---|---|---|---|---|")
for (fill, eta), rs in sorted(groups.items()):
    e = col(rs, "ctl.err_rms[rad]")
    print(f"| {fill:g} | {eta:g} | {g(statistics.mean(e))} +- {g(statistics.stdev(e))} "
          f"| {g(max(col(rs, 'ctl.err_peak[rad]')))} | {g(statistics.mean(col(rs, 'ctl.tau_rms[N m]')))} "
          f"| {statistics.mean(col(rs, 'ctl.aerr_final_rel[1]')):.2f} "
          f"| {sum(r['status'] == 'done' for r in rs)} of {len(rs)} |")
PY
  exit 0
fi
[[ -x "$tvsim" ]] || { echo "compare_attitude.sh: no tvsim binary at $tvsim (use --tvsim)" >&2; exit 2; }

mkdir -p "$out"
for p in $plants; do
  for c in $controllers; do
    dir="$out/$p/$c"
    if ! "$tvsim" run "$here/scenes/$p.xml" --set "controller=$c" --no-frames --no-plots --quiet --overwrite --out "$dir" \
        > "$out/$p.$c.stdout" 2> "$out/$p.$c.stderr"; then
      echo "compare_attitude.sh: $p / $c did not finish (see $out/$p.$c.stderr)" >&2
    fi
  done
done

python3 - "$out" "$plants" "$controllers" <<'PY'
import csv, json, math, os, sys

out, plants, controllers = sys.argv[1], sys.argv[2].split(), sys.argv[3].split()
labels = {"paper_sac": "paper's plant (analytic, m = 0.08)",
          "spacecraft_transfer": "spacecraft_transfer (Bullet, pumped fuel)",
          "spacecraft_slosh": "spacecraft_slosh (Bullet, slosh + burn)",
          "spacecraft_slosh_tracking": "spacecraft_slosh_tracking (Bullet, slosh + burn, tracking)"}

def g(x, d=3):
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{d}g}"

def fuel(dirname):
    """Attitude-thruster fuel [kg]: total burnt from the tanks minus the main engine's."""
    path = os.path.join(dirname, "log.csv")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return None
    keys = rows[0].keys()  # channel names (units are in log_columns.json)
    burnt = [k for k in keys if k.endswith(".burnt")]
    rcs = [k for k in keys if k.endswith(".rcs.mdot")]
    if not burnt or not rcs:
        return None
    total = sum(float(rows[-1][k]) for k in burnt)
    main = [k for k in keys if k.endswith(".main.mdot")]
    burnt_main = 0.0
    if main:  # the schedule switches on log samples, so the rectangle rule is exact
        t = [float(r["time"]) for r in rows]
        for i in range(len(rows) - 1):
            burnt_main += sum(float(rows[i][k]) for k in main) * (t[i + 1] - t[i])
    return total - burnt_main

print("| plant | controller | RMS error [rad] | peak error [rad] | peak torque [N m] | RMS torque [N m] "
      "| RCS fuel [kg] | final parameter error [kg m^2] (rel.) | status |")
print("|---|---|---|---|---|---|---|---|---|")
for p in plants:
    for c in controllers:
        d = os.path.join(out, p, c)
        try:
            with open(os.path.join(d, "summary.json")) as f:
                s = json.load(f)
        except (OSError, ValueError):
            print(f"| {labels.get(p, p)} | {c} | - | - | - | - | - | - | not run |")
            continue
        m = {k: v["value"] for k, v in s.get("metrics", {}).items()}
        ge = lambda k: m.get("ctl." + k)
        ae = ge("aerr_final")
        aerr = "-" if ae is None else f"{ae:.3g} ({ge('aerr_final_rel'):.2f})"
        print(f"| {labels.get(p, p)} | {c} | {g(ge('err_rms'))} | {g(ge('err_peak'))} | {g(ge('tau_peak'))} "
              f"| {g(ge('tau_rms'))} | {g(fuel(d))} | {aerr} | {s.get('status', '?')} |")
tr = {p: None for p in plants}
for p in plants:
    try:
        with open(os.path.join(out, p, controllers[0], "summary.json")) as f:
            tr[p] = json.load(f)["metrics"].get("ctl.transient", {}).get("value")
    except (OSError, ValueError, KeyError):
        pass
print()
print("Errors after the transient: " + ", ".join(f"{p} {g(t)} s" for p, t in tr.items()) + ".")

# Parameter convergence of the adaptive laws, from the logged ctl.ahat.* and ctl.aerr.*.
P = ["H11", "H12", "H13", "H22", "H23", "H33"]
adaptive = [c for c in controllers if c in ("sac", "adaptive_slotine_li")]
table = []
for p in plants:
    for c in adaptive:
        path = os.path.join(out, p, c, "log.csv")
        if not os.path.exists(path):
            continue
        with open(path) as f:
            rows = list(csv.DictReader(f))
        if not rows or "ctl.aerr.H11" not in rows[0]:
            continue
        t = [float(r["time"]) for r in rows]
        cells = []
        for frac in (0.0, 0.25, 0.5, 0.75, 1.0):
            i = min(range(len(t)), key=lambda k: abs(t[k] - frac * t[-1]))
            e = [float(rows[i]["ctl.aerr." + q]) for q in P]
            a = [float(rows[i]["ctl.ahat." + q]) - x for q, x in zip(P, e)]
            cells.append(f"{math.sqrt(sum(x * x for x in e)) / math.sqrt(sum(x * x for x in a)):.3f} ({t[i]:g} s)")
        table.append(f"| {labels.get(p, p)} | {c} | " + " | ".join(cells) + " |")
if table:
    print()
    print("| plant | controller | relative parameter error at the start | 1/4 | 1/2 | 3/4 | end |")
    print("|---|---|---|---|---|---|---|")
    print("\n".join(table))
PY
