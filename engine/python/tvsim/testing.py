"""The plugin test kit in Python (the C++ tvsim/testing.h): run a scene in memory with your
controller in it, on the analytic twin or the Bullet plant, and compare what comes back.

    import tvsim.testing as tt

    s = tt.Scenario.installed("single_link_taylor.xml").controller("ctl", MyController())
    a = s.plant("analytic").run()
    b = s.plant("bullet").run()
    assert a.ok, a.reason
    c = tt.compare(a, b, ["ctl.e1"])
    assert c.max_abs() < 1e-6, c.report()

Nothing is written to disk unless Scenario.out_dir() asks for a run directory. The
functions return numbers and raise on bad input (tvsim.InputError with the scene's
file:line), so pytest (or any framework) asserts on them. A Scenario is cheap to copy and
run() never changes it: one Scenario runs several times (plants, controllers, seeds);
note that plant(), set(), ... change the Scenario they are called on and return it.
"""

import math as _math
import os as _os

from . import _core
from .errors import InputError

History = _core.History
ChannelDiff = _core.ChannelDiff
Comparison = _core.Comparison

__all__ = ["Scenario", "RunResult", "Metric", "History", "ChannelDiff", "Comparison", "compare", "against", "drift",
           "derived", "data_dir"]

_INF = _math.inf


def data_dir():
    """The directory holding tvsim's scenes/ and assets/ ("" when none was found)."""
    return _core.Scenario.data_dir()


class Metric:
    """A summary metric: value (None where the summary has null) and unit."""

    __slots__ = ("value", "unit")

    def __init__(self, value, unit):
        self.value = value
        self.unit = unit

    def __repr__(self):
        return f"Metric({self.value!r}, {self.unit!r})"

    def __eq__(self, other):
        return isinstance(other, Metric) and (self.value, self.unit) == (other.value, other.unit)


class RunResult:
    """A Scenario's run (the C++ tvsim::testing::RunResult).

    status   "done", "failed" (divergence, a controller's stop, an exception in a Python
             controller) or "interrupted"; reason: why it stopped early ("" when done)
    steps, time [s], stepper (how the world was stepped), events
    history  the recorded channels (a History); log: the same as a tvsim.Log (dict of arrays)
    metrics  name -> Metric(value, unit); metric(name) -> value
    """

    def __init__(self, raw):
        self.status = raw.status
        self.reason = raw.reason
        self.steps = raw.steps
        self.time = raw.time
        self.stepper = raw.stepper
        self.events = list(raw.events)
        self.history = raw.history
        self.metrics = {k: Metric(v[0], v[1]) for k, v in raw.metrics.items()}
        self._log = None

    def ok(self):
        """True when the run is done (as the C++ ok())."""
        return self.status == "done"

    @property
    def log(self):
        """The history as a tvsim.Log: channel -> read-only numpy array, "time" included."""
        if self._log is None:
            from . import Log
            self._log = Log(self.history)
        return self._log

    def metric(self, name):
        """A metric's value (None when null); KeyError naming the metrics there are."""
        if name not in self.metrics:
            raise KeyError(f"run: no metric '{name}' (metrics: {', '.join(sorted(self.metrics)) or 'none'})")
        return self.metrics[name].value

    def __repr__(self):
        return (f"<tvsim.testing.RunResult {self.status} after {self.steps} steps (t = {self.time:g} s)"
                + (f": {self.reason}" if self.reason else "") + ">")


class Scenario(_core.Scenario):
    """A scene to run, with what the test changes in it (the C++ tvsim::testing::Scenario).

    Scenario(scene_file)            relative paths are relative to the working directory
    Scenario.installed(name)        a scene that ships with tvsim ("single_link_taylor.xml")
    set(param, value)               a scene <param> (as ``tvsim run --set``)
    plant(which)                    set("plant", which): "analytic" or "bullet" twins
    duration(seconds), seed(seed)   replace <physics duration> and <physics seed>
    controller(name, c, params=None)
                                    c: a Python controller (an object with update(t, plant), or
                                    a class made once per run) or a built-in type name ("pd");
                                    in place of the scene's controller `name` ("" = its only
                                    one): same name, body and period; the scene's parameters of
                                    that element are dropped for `params` ({name: value})
    controller_params(name, params) change or add parameters of the scene's controller
    record(patterns), every(steps)  what to record (globs; default the scene's <log channels>)
                                    and how often (default the scene's log schedule)
    out_dir(dir)                    also write a run directory
    allow_root(dir)                 a directory includes, meshes and plugins may come from
    run()                           a RunResult (the GIL is released while the engine runs)

    Each method but run() changes this Scenario and returns it, for chaining; copy() first
    to branch.
    """

    def __init__(self, scene_file):
        super().__init__(_os.fspath(scene_file))

    @classmethod
    def installed(cls, name):
        """A scene that ships with tvsim (<prefix>/share/tvsim/scenes/NAME)."""
        d = data_dir()
        if not d:
            text = "tvsim's data directory (share/tvsim) was not found; set TVSIM_DATA_DIR"
            raise InputError("error: " + text, detail=text)
        return cls(_os.path.join(d, "scenes", name))

    data_dir = staticmethod(data_dir)

    def copy(self):
        """An independent copy with everything set so far (the C++ Scenario is a value)."""
        c = Scenario(self.scene_file)
        c._assign(self)
        return c

    __copy__ = copy

    def run(self):
        """Loads, builds and runs the scene in this process: a RunResult."""
        return RunResult(self._run())

    def __repr__(self):
        return f"<tvsim.testing.Scenario {self.scene_file}>"


def _history(x):
    if isinstance(x, History):
        return x
    h = getattr(x, "history", None)
    if isinstance(h, History):
        return h
    raise TypeError(f"tvsim.testing: expected a History, a RunResult, a tvsim.Result or a tvsim.Log, not {type(x).__name__}")


def compare(a, b, channels=None, t_begin=-_INF, t_end=_INF):
    """Compares a against b channel by channel at a's sample times (b interpolated linearly),
    over the times both cover within [t_begin, t_end] [s]. channels: glob patterns (default
    every channel both have). a, b: a History, RunResult, tvsim.Result or tvsim.Log.
    Returns a Comparison (c["name"].max_abs, c.max_abs(), c.report()); ValueError when a
    pattern matches no common channel or the histories do not overlap."""
    if isinstance(channels, str):
        channels = [channels]
    return _core.compare(_history(a), _history(b), list(channels or []), t_begin, t_end)


def against(h, channel, f, t_begin=-_INF, t_end=_INF):
    """A channel against a closed form f(t) [t in s] at its samples in [t_begin, t_end]:
    a ChannelDiff (max_abs, rms, t_at_max, scale = max |f|, samples)."""
    return _core.against(_history(h), channel, f, t_begin, t_end)


def drift(h, channel, t_begin=-_INF, t_end=_INF):
    """A quantity that should stay constant: its samples against its first value in the
    window (max_abs = the largest drift, scale = |first value|): a ChannelDiff."""
    return _core.drift(_history(h), channel, t_begin, t_end)


def derived(h, name, unit, f):
    """A History with one channel `name` [unit]: f(get) at each sample, where get(channel)
    is that sample's value of a channel (an energy, a norm)."""
    return _core.derived(_history(h), name, unit, f)
