"""tvsim from Python: run and step scenes, write controllers and tests, logs as numpy.

The same engine as the ``tvsim`` command (one run loop, the same scene reader and run
directories), bound with pybind11. The interface mirrors the C++ one in snake_case; the
whole of it is in docs/python.md.

    import tvsim
    r = tvsim.run("scenes/spacecraft_slosh.xml")
    r.status, r.metrics, r.log["time"], r.log["craft.w.x"], r.log.units["craft.w.x"]

Units are SI throughout (radians, quaternions w, x, y, z); arrays are float64.
"""

import math as _math
import os as _os
import json as _json

from . import _core
from .errors import Error, InputError, IoError, RunError

__version__ = _core.__version__

Plant = _core.Plant
Pose = _core.Pose
MassProperties = _core.MassProperties
Params = _core.Params
Channels = _core.Channels
Metrics = _core.Metrics
Context = _core.Context

__all__ = [
    "check", "run", "Simulation", "Controller", "Result", "Log", "Check", "sweep", "Campaign", "report",
    "data_dir", "scene_path", "Error", "InputError", "IoError", "RunError", "Plant", "Pose", "MassProperties",
    "Params", "Channels", "Metrics", "Context",
]


def _path(p):
    return _os.fspath(p)


def data_dir():
    """The directory holding tvsim's shipped scenes/ and assets/ ("" when none was found)."""
    return _core.Scenario.data_dir()


def scene_path(name):
    """The path of a scene that ships with tvsim, e.g. scene_path("spacecraft_slosh.xml")."""
    d = data_dir()
    if not d:
        raise InputError("error: tvsim's data directory (share/tvsim) was not found; set TVSIM_DATA_DIR",
                         detail="tvsim's data directory (share/tvsim) was not found; set TVSIM_DATA_DIR")
    return _os.path.join(d, "scenes", name)


class Controller:
    """Base of Python controllers (the C++ tvsim::Controller).

    Subclass it and override update(); the others are optional. The engine calls, in one
    run: init(ctx) once (read ctx.params, declare ctx.channels, look at ctx.plant at t = 0),
    reset() once, update(t, plant) at t = 0, period, 2 period, ... (write commands to the
    plant; they are held until the next update), finish(metrics) once at the end (also after
    a failure). An exception in update() ends the run as "failed" with its traceback in the
    reason; in init() or reset() it is bad input (tvsim.InputError at the controller's line).
    """

    def init(self, ctx):
        """Once, before the run: ctx is a tvsim.Context."""

    def reset(self):
        """Once after init, before the first update: the internal state's initial value."""

    def update(self, t, plant):
        """At t [s] (k dt exactly): read the plant, write its commands."""
        raise NotImplementedError("a tvsim.Controller must define update(t, plant)")

    def finish(self, metrics):
        """Once at the end: metrics.set(name, value, unit)."""


class Log(dict):
    """A run's log: channel name -> (n,) float64 numpy array, "time" [s] first.

    The arrays of a finished run are read-only views of the engine's record (no copy).
    ``units`` maps every name to its unit ("" for a pure number); ``history`` is the
    tvsim.testing.History the arrays view (for compare(), against(), drift()).
    """

    def __init__(self, history):
        super().__init__()
        self.history = history
        self["time"] = history.time()
        self.units = {"time": "s"}
        for c in history.channels():
            self[c] = history[c]
            self.units[c] = history.unit(c)

    def unit(self, name):
        """The unit of a channel ("" for a pure number)."""
        return self.units[name]

    @property
    def channels(self):
        """The channel names without "time", in the log's order."""
        return [k for k in self if k != "time"]

    def to_pandas(self):
        """A pandas DataFrame of the log (one column per channel, "time" included)."""
        try:
            import pandas
        except ImportError as e:  # pragma: no cover - depends on the machine
            raise ImportError("Log.to_pandas() needs pandas (Debian: python3-pandas)") from e
        df = pandas.DataFrame({k: v for k, v in self.items()})
        df.attrs["units"] = dict(self.units)
        return df


def _metric_values(summary):
    values, units = {}, {}
    for name, m in summary.get("metrics", {}).items():
        v = m.get("value")
        values[name] = None if v is None else float(v)
        units[name] = m.get("unit", "")
    return values, units


class Result:
    """What tvsim.run() and Simulation.run() return.

    status     "done", "failed", "interrupted" or "io_error" (summary.json's status)
    reason     why it stopped early ("" when done)
    steps      physics steps taken; time: simulated time [s]; wall_time [s]
    metrics    name -> value (None where the summary has null); metric_units: name -> unit
    events     the summary's events ("t = 3.2 s: tank 't1' ran dry", ...)
    summary    summary.json as a dict
    log        a tvsim.Log: channel -> numpy array, "time" included, with .units
    out        the run directory (None when nothing was written)
    """

    def __init__(self, raw):
        self.status = raw.status
        self.reason = raw.reason
        self.steps = raw.steps
        self.time = raw.time
        self.wall_time = raw.wall_time
        self.summary = _json.loads(raw.summary)
        self.metrics, self.metric_units = _metric_values(self.summary)
        self.events = list(self.summary.get("events", []))
        self.log = Log(raw.history)
        self.history = raw.history
        self.out = raw.out or None

    @property
    def ok(self):
        """True when the run is done."""
        return self.status == "done"

    def metric(self, name):
        """A metric's value (None when the summary has null); KeyError names the metrics there are."""
        if name not in self.metrics:
            raise KeyError(f"no metric '{name}' (metrics: {', '.join(sorted(self.metrics)) or 'none'})")
        return self.metrics[name]

    def raise_for_status(self):
        """Raises tvsim.RunError (or IoError for "io_error") unless the run is done; returns self."""
        if self.status == "done":
            return self
        text = f"run {self.status}: {self.reason}" if self.reason else f"run {self.status}"
        if self.status == "io_error":
            raise IoError(self.reason or text)
        raise RunError(text, self.status, self.reason)

    def __repr__(self):
        return (f"<tvsim.Result {self.status} after {self.steps} steps (t = {self.time:g} s)"
                + (f": {self.reason}" if self.reason else "") + ">")


class Check:
    """What tvsim.check() returns for a valid scene (str(c) is the command's line)."""

    def __init__(self, d):
        self.scene = d["scene"]
        self.bodies = d["bodies"]
        self.controllers = d["controllers"]
        self.steps = d["steps"]
        self.dt = d["dt"]
        self.imports = d["imports"]

    def __str__(self):
        return (f"{self.scene}: ok ({self.bodies} bodies, {self.controllers} controllers, "
                f"{self.steps} steps of {self.dt:g} s)")

    __repr__ = __str__


def check(scene, overrides=None, controllers=None, *, allow_roots=(), load_plugins=False):
    """Validates a scene as the run would before its first step (``tvsim check``).

    overrides: {param: value} (``--set``); controllers: {name: controller} as for run();
    load_plugins: load the scene's <plugin> libraries (runs their code). Raises
    tvsim.InputError with .file, .line, .element; returns a tvsim.Check.
    """
    return Check(_core.check(_path(scene), overrides, controllers, [_path(r) for r in allow_roots], load_plugins))


def run(scene, overrides=None, controllers=None, out=None, frames=False, plots=False, *, overwrite=False,
        quiet=True, allow_roots=(), max_steps=None):
    """Runs a scene to its end and returns a tvsim.Result.

    scene       a scene file (or a URDF/MJCF model), str or path
    overrides   {param: value}: the scene's <param>s, as ``tvsim run --set``
    controllers {name: controller}: a Python controller (a tvsim.Controller object, or a class
                made once per run) in place of the scene's controller of that name, on the
                step bus at its period with the same zero-order hold
    out         a run directory to write (log, summary.json, manifest.json, as the command);
                None writes nothing
    frames      render the scene's cameras into out/frames; plots: draw its plots in out/plots
    overwrite   replace the run out holds; quiet: no progress on stderr
    max_steps   stop after this many steps (status "interrupted")

    Bad input raises tvsim.InputError, a run directory that cannot be written tvsim.IoError;
    a run that fails returns with status "failed" (Result.raise_for_status() raises). Ctrl-C
    ends the run as "interrupted" (its directory written) and then raises KeyboardInterrupt.
    """
    raw = _core.run(_path(scene), overrides, controllers, None if out is None else _path(out), frames, plots,
                    overwrite, quiet, [_path(r) for r in allow_roots], -1 if max_steps is None else int(max_steps))
    return Result(raw)


class Simulation(_core.Simulation):
    """A scene to step from Python (the run loop in parts; writes no run directory).

        sim = tvsim.Simulation("scenes/single_link_taylor.xml", controllers={"ctl": MyCtl()})
        while not sim.ended:
            sim.step(10)              # 10 physics steps, the GIL released meanwhile
            x = sim.state             # (n,) float64 copy; sim.state = x writes it
        result = sim.run()            # the rest of the run: a tvsim.Result

    step(n=1)     up to n physics steps; returns how many were taken (fewer only when the run
                  ended: its duration, a failure, a stop). It pauses before the controllers'
                  calls of the step it reaches, so what is written between steps is what
                  they see next.
    time          [s] k dt; steps: k; dt, duration [s]; ended: no more steps
    state         the world's state vector (state_names: one name per element)
    channel(name), channels(): current values of log channels; channel_units
    plant(name=None): the tvsim.Plant (read it, or command it between steps)
    log           the log recorded so far (a tvsim.Log of copies)
    run()         steps to the end, makes the final calls and returns a tvsim.Result
    reset()       builds the run again from the scene (Python controllers get init() again)
    """

    def __init__(self, scene, overrides=None, controllers=None, *, allow_roots=()):
        super().__init__(_path(scene), overrides, controllers, [_path(r) for r in allow_roots])

    def run(self):
        """Steps to the end of the run and returns a tvsim.Result (then reset() to run again)."""
        return Result(self._run())

    @property
    def log(self):
        """The log recorded so far: a tvsim.Log of copies (the run goes on)."""
        return Log(self._log())

    def __repr__(self):
        return f"<tvsim.Simulation t = {self.time:g} s, step {self.steps}{' (ended)' if self.ended else ''}>"


class Campaign:
    """What tvsim.sweep() returns: the campaign directory and its results table.

    out         the campaign directory; exit_code: the command's (0 every case done, 1 some
                case not, 3 an I/O failure)
    table       one dict per case: case, seed, status, reason, steps, simulated_time, then
                the swept parameters (text, as passed to --set) and the metrics (None for null)
    columns     the parameter and metric names; metric_units: metric -> unit
    dataframe() the table as a pandas DataFrame (needs pandas)
    """

    def __init__(self, out, exit_code=0):
        self.out = _path(out)
        self.exit_code = exit_code
        with open(_os.path.join(self.out, "results.json"), encoding="utf-8") as f:
            t = _json.load(f)
        self.raw = t
        self.parameters = list(t.get("parameters", []))
        self.metric_names = [m["name"] if isinstance(m, dict) else m for m in t.get("metrics", [])]
        self.metric_units = {m["name"]: m.get("unit", "") for m in t.get("metrics", []) if isinstance(m, dict)}
        self.table = []
        for r in t.get("rows", []):
            row = {k: r.get(k) for k in ("case", "seed", "status", "reason", "steps", "simulated_time")}
            row.update(r.get("params", {}))
            for name, m in r.get("metrics", {}).items():
                row[name] = m.get("value") if isinstance(m, dict) else m
            self.table.append(row)

    def dataframe(self):
        """The table as a pandas DataFrame (one row per case)."""
        try:
            import pandas
        except ImportError as e:  # pragma: no cover - depends on the machine
            raise ImportError("Campaign.dataframe() needs pandas (Debian: python3-pandas)") from e
        return pandas.DataFrame(self.table)

    def __len__(self):
        return len(self.table)

    def __repr__(self):
        done = sum(1 for r in self.table if r["status"] == "done")
        return f"<tvsim.Campaign {self.out}: {len(self.table)} cases, {done} done>"


def sweep(file, out, *, jobs=None, retry_failed=False, keep="none", allow_roots=(), quiet=True):
    """Runs a sweep file's campaign into the directory out (``tvsim sweep FILE --out DIR``).

    Each case runs in its own worker process with the scene's own controllers; finished
    cases are kept on a rerun. jobs: worker processes (default: the core count); keep:
    "none", "logs" or "frames". Returns a tvsim.Campaign with the results table. Bad input
    raises tvsim.InputError (at the sweep file's line); Ctrl-C stops the campaign (its table
    written) and raises KeyboardInterrupt.
    """
    rc = _core._sweep(_path(file), _path(out), int(jobs or 0), retry_failed, keep, [_path(r) for r in allow_roots],
                      quiet)
    return Campaign(out, rc)


def campaign(out):
    """The results of a campaign directory written earlier (a tvsim.Campaign)."""
    return Campaign(out)


def report(run_dirs, out=None):
    """Writes an HTML report (``tvsim report``) and returns its path.

    run_dirs: a run directory or a list of them (side by side), or a campaign directory
    (its page of the results table). out: the page (default RUNDIR/report.html, or
    report.html for several runs; a campaign's DIR/report.html).
    """
    if isinstance(run_dirs, (str, bytes, _os.PathLike)):
        d = _path(run_dirs)
        if _os.path.exists(_os.path.join(d, "sweep.json")):
            return _core._campaign_report(d, "" if out is None else _path(out))
        run_dirs = [d]
    return _core._report([_path(d) for d in run_dirs], "" if out is None else _path(out))


from . import testing  # noqa: E402  (tvsim.testing needs the names above)
