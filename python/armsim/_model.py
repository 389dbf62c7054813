"""armsim.Model: one arm's constant model and a persistent state to step (docs/python.md)."""

import json
import math
import numbers
import os
import threading

import numpy as np

from . import _armsim
from ._armsim import Error

__all__ = ["Model", "Error"]

# one renderer (an OpenGL context) per thread: a context belongs to one thread at a time
_renderers = threading.local()


def _renderer():
    r = getattr(_renderers, "r", None)
    if r is None:
        r = _renderers.r = _armsim.Renderer()
    return r


def _error(field, message):
    e = Error(message)
    e.field = field
    return e


def _json_default(o):
    # NumPy values in a document or a load list: as the numbers and lists they hold
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(f"{type(o).__name__} is not a JSON value")


def _dumps(field, value):
    """value as JSON text for the C API; NaN and infinities are refused here, by name,
    since JSON has no spelling for them"""
    try:
        return json.dumps(value, allow_nan=False, default=_json_default)
    except TypeError as e:
        raise TypeError(f"{field}: {e}") from None
    except (ValueError, RecursionError) as e:
        raise _error(field, f"{field}: not a JSON document ({e})") from None


def _text(field, value):
    if isinstance(value, os.PathLike):
        value = os.fspath(value)
    if isinstance(value, bytes):
        raise TypeError(f"{field}: expects a str, not bytes")
    if not isinstance(value, str):
        raise TypeError(f"{field}: expects a str, not {type(value).__name__}")
    return value


def _read(field, path):
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise _error(field, f"{field}: cannot read '{path}' ({e.strerror})") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise _error(field, f"{field}: '{path}' is not UTF-8 text") from None


def _number_text(field, x):
    if isinstance(x, bool) or not isinstance(x, (numbers.Real, np.integer, np.floating)):
        raise TypeError(f"{field}: expects numbers, not {type(x).__name__}")
    x = float(x)
    if not math.isfinite(x):
        raise _error(field, f"{field}: {x} is not a finite number")
    return repr(x)  # the shortest text that reads back to the same double


def _schedule_text(schedule):
    """A schedule as the CSV text armsim_simulate takes: the text itself (a str with a
    line break), a path (str or os.PathLike, no line break), rows [[t, p...], ...] (an
    optional first row of names), or columns {"t": [...], "p1": [...], ...}."""
    if isinstance(schedule, (str, os.PathLike)):
        s = os.fspath(schedule)
        if isinstance(s, bytes):
            raise TypeError("schedule: expects a str path or CSV text, not bytes")
        return s if ("\n" in s or "\r" in s) else _read("schedule", s)
    if isinstance(schedule, dict):
        names = list(schedule)
        if not names or not all(isinstance(k, str) for k in names):
            raise TypeError("schedule: a dict of columns keyed by their names (t, p1, p2, ...)")
        cols = [np.asarray(schedule[k]) if not isinstance(schedule[k], (str, bytes)) else None for k in names]
        if any(c is None or c.ndim != 1 for c in cols):
            raise TypeError("schedule: each column a sequence of numbers")
        n = len(cols[0])
        if any(len(c) != n for c in cols):
            raise _error("schedule", "schedule: columns of different lengths")
        for k in names:
            if not k or any(ch in k for ch in ",\n\r#"):
                raise _error("schedule", f"schedule: column name {k!r} holds a separator")
        lines = [",".join(names)]
        lines += [",".join(_number_text("schedule", c[i]) for c in cols) for i in range(n)]
        return "\n".join(lines) + "\n"
    if isinstance(schedule, np.ndarray) or isinstance(schedule, (list, tuple)):
        rows = list(schedule)
        lines = []
        for i, row in enumerate(rows):
            if isinstance(row, (str, bytes)) or not hasattr(row, "__len__"):
                raise TypeError(f"schedule: row {i + 1}: expects a sequence [t, p...]")
            if i == 0 and len(row) and all(isinstance(x, str) for x in row):
                for k in row:
                    if not k or any(ch in k for ch in ",\n\r#"):
                        raise _error("schedule", f"schedule: column name {k!r} holds a separator")
                lines.append(",".join(row))
                continue
            lines.append(",".join(_number_text("schedule", x) for x in row))
        return "\n".join(lines) + "\n"
    raise TypeError(f"schedule: expects CSV text, a path, rows or columns, not {type(schedule).__name__}")


# armsim_track's fields as the CLI spells them, and track()'s keywords
_TRACK_FIELDS = {"control-rate": "control_rate", "sensor-noise": "sensor_noise", "sensor-delay": "sensor_delay"}


class Model:
    """An arm: armsim's constant model (armsim_model) and one persistent state (an
    armsim_data) that step(), set_pressures() and the properties work on.

    Model(arm=None, preset="consistent", modules=None, params=None, scene=None,
          sections=None, gravity=None)

    laid over one another in the CLI's order: the preset, the scene (--world: a shipped
    world's name such as "wall_octarm", or a path), params (--params: a dict in the
    parameter document's form, or a path to one), arm (--arm: "planar", "section",
    "octarm"; None keeps the preset's planar arm or what the scene or params name),
    sections (--sections), modules (--modules, every section's), gravity (--gravity:
    True hanging, False none)."""

    def __init__(self, arm=None, preset="consistent", modules=None, params=None, scene=None, sections=None,
                 gravity=None):
        p = _armsim.Params(None if preset is None else _text("preset", preset))
        self._scene_pressures = None
        if scene is not None:
            world = p.load_world(_text("scene", scene))
            self._scene_pressures = np.array(world, dtype=float) if world else None
        if params is not None:
            if isinstance(params, dict):
                p.apply_json(_dumps("params", params))
            elif isinstance(params, (str, os.PathLike)):
                p.load_file(_text("params", params))
            else:
                raise TypeError(f"params: expects a dict (the parameter document) or a path, not {type(params).__name__}")
        if arm is not None:
            p.set_arm(_text("arm", arm))
        if sections is not None:
            p.set_sections(sections)
        if modules is not None:
            p.set_modules(modules)
        if gravity is not None:
            if not isinstance(gravity, (bool, np.bool_)):
                raise TypeError(f"gravity: expects True or False, not {type(gravity).__name__}")
            p.set_gravity(bool(gravity))
        self._c = _armsim.Model(p)
        c = self._c
        self.npressures = c.npressures
        self.ncoords = c.ncoords
        self.nmodules = c.nmodules
        self.nsections = c.nsections
        self.pressure_names = c.pressure_names
        self.coordinate_names = c.coordinate_names
        self.rate_names = c.rate_names
        self.columns = c.columns
        self.p_min, self.p_max, self.p_atm = c.pressure_range
        if self._scene_pressures is not None and len(self._scene_pressures) != self.npressures:
            raise _error("scene", f"scene: pressures: {len(self._scene_pressures)} given, this arm has {self.npressures}")
        self._d = None

    # --- what the model is ----------------------------------------------------------

    @property
    def params(self):
        """the resolved parameter document (`armsim params`), a new dict each time"""
        return json.loads(self._c.params_json())

    @property
    def arm(self):
        return self.params.get("arm", "planar")

    @property
    def scene_pressures(self):
        """the pressures the scene is shown at (kPa), or None"""
        return None if self._scene_pressures is None else self._scene_pressures.copy()

    def __repr__(self):
        return (f"armsim.Model({self.arm!r}, {self.nsections} section(s), {self.nmodules} modules, "
                f"{self.npressures} pressures)")

    def _pressures(self, pressures, p1, p2, field="pressures"):
        """the pressure vector from pressures= (a sequence, or a dict by name) or p1=, p2=;
        None for neither"""
        if p1 is not None or p2 is not None:
            if pressures is not None:
                raise _error(field, f"{field}: give {field}= or p1=, p2=, not both")
            if self.npressures != 2:
                raise _error("p1", f"p1, p2: an arm of two pressures only; this arm has {self.npressures} "
                                   f"({field}=[{self.pressure_names[0]}, ..., {self.pressure_names[-1]}])")
            for name, v in (("p1", p1), ("p2", p2)):
                if v is None:
                    raise _error(name, f"{name} is required (kPa absolute in [{self.p_min:g}, {self.p_max:g}])")
            return [p1, p2]
        if isinstance(pressures, dict):
            unknown = [k for k in pressures if k not in self.pressure_names]
            if unknown:
                raise _error(field, f"{field}: {unknown[0]!r} is not one of {', '.join(self.pressure_names)}")
            missing = [k for k in self.pressure_names if k not in pressures]
            if missing:
                raise _error(missing[0], f"{missing[0]} is required (kPa absolute in [{self.p_min:g}, {self.p_max:g}])")
            return [pressures[k] for k in self.pressure_names]
        return pressures

    def _resolve(self, pressures, p1, p2):
        """pressures given, else the persistent state's (the scene's at first, else p_atm)"""
        p = self._pressures(pressures, p1, p2)
        return self.pressures if p is None else p

    # --- statics ----------------------------------------------------------------------

    def equilibrium(self, pressures=None, p1=None, p2=None):
        """The steady state at the pressures (kPa absolute; default: the persistent
        state's), as `armsim equilibrium --format json` prints it, `q` a NumPy array."""
        doc = json.loads(self._c.equilibrium_json(self._resolve(pressures, p1, p2)))
        doc["q"] = np.array(doc["q"], dtype=float)
        return doc

    def modes(self, pressures=None, p1=None, p2=None):
        """The modes linearized at the steady state (`armsim modes --format json`)."""
        return json.loads(self._c.modes_json(self._resolve(pressures, p1, p2)))

    def inverse(self, tip=None, s=None, kappa=None, phi=None, section=None, theta=None):
        """Inverse statics (`armsim inverse --format json`), one target:
        inverse(tip=[x, y, z]) (m), inverse(s=, kappa=, phi=0, section=1) (m, 1/m, deg),
        or inverse(s=, theta=) (m, deg; an arm of two pressures)."""
        if tip is not None:
            if any(v is not None for v in (s, kappa, phi, section, theta)):
                raise _error("tip", "tip: give tip= alone (or s= with kappa= or theta=)")
            text = self._c.inverse_tip_json(tip)
        elif s is not None and theta is not None:
            if any(v is not None for v in (kappa, phi, section)):
                raise _error("theta", "theta: s=, theta= take no kappa, phi or section")
            text = self._c.inverse_bend_json(s, theta)
        elif s is not None and kappa is not None:
            text = self._c.inverse_section_json(1 if section is None else section, s, kappa, 0.0 if phi is None else phi)
        else:
            raise _error("target", "target: inverse(tip=[x, y, z]), inverse(s=, kappa=[, phi=, section=]) "
                                   "or inverse(s=, theta=)")
        doc = json.loads(text)
        if "q" in doc:
            doc["q"] = np.array(doc["q"], dtype=float)
        return doc

    def tip_of(self, q):
        """the tip (x, y, z) m at coordinates q"""
        return self._c.tip(q)

    def rest_state(self):
        return self._c.rest_state()

    # --- trajectories -----------------------------------------------------------------

    def simulate(self, pressures=None, p1=None, p2=None, schedule=None, t_end=2.0, dt=0.01, q0=None, qd0=None,
                 loads=None, rtol=1e-6, atol=1e-9):
        """A trajectory as `armsim simulate` makes it, on a fresh state: from q0, qd0
        (default straight at rest), rows every dt s to t_end (and one at t_end), under
        the pressures (default the persistent state's: the scene's, else p_atm, unless
        set) and the schedule's steps
        (CSV text, a path, rows or columns), loads (the document's list) replacing the
        model's. A dict of NumPy arrays keyed by the table's columns, each a view of one
        table (rows x columns) the C library made: no copies."""
        d = _armsim.Data(self._c)
        d.set_pressures(self._resolve(pressures, p1, p2))
        if q0 is not None or qd0 is not None:
            d.set_state(q0, qd0)
        if loads is not None:
            d.set_loads_json(_dumps("loads", loads if isinstance(loads, dict) else {"loads": loads}))
        d.set_tolerances(rtol, atol)
        try:
            rows = d.simulate(t_end, dt, None if schedule is None else _schedule_text(schedule))
        except Error as e:
            if not e.field and str(e).startswith("schedule"):
                e.field = "schedule"  # the C API names a schedule's line, not a field
            raise
        return {name: rows[:, j] for j, name in enumerate(self.columns)}

    # --- closed loops -------------------------------------------------------------------

    @property
    def track_columns(self):
        """the columns of track()'s rows: t, target_x/y/z, tip_x/y/z (m), the commands
        (p1_cmd, p_cmd_J_A) and the chambers' pressures (p1, p_J_A; kPa)"""
        return self._c.track_columns

    def _shape_header(self):
        if self._c.ntip == 2:
            return ["t", "s", "theta_deg"]
        return ["t"] + [f"{k}_{j + 1}" for j in range(self.nsections) for k in ("s", "kappa", "phi_deg")]

    def _path_text(self, path):
        """a path as the CSV text armsim_track takes: the text itself (a str with a line
        break), a file (a str without one, or an os.PathLike), or an array of rows, (n, 4)
        t, x, y, z (s, m) or (n, K) a shape path's (t, then the shape columns)"""
        if isinstance(path, (str, os.PathLike)):
            s = os.fspath(path)
            if isinstance(s, bytes):
                raise TypeError("path: expects a str path or CSV text, not bytes")
            return s if ("\n" in s or "\r" in s) else _read("path", s)
        if isinstance(path, (np.ndarray, list, tuple)):
            try:
                a = np.asarray(path)
            except ValueError:
                raise _error("path", "path: rows of different lengths; want an (n, 4) array of t, x, y, z") from None
            if a.dtype.kind not in "fiu":
                raise TypeError(f"path: expects numbers, not an array of dtype {a.dtype}")
            shape = self._shape_header()
            if a.ndim != 2 or a.shape[0] < 1 or a.shape[1] not in (4, len(shape)):
                raise _error("path", f"path: an array of shape {a.shape}; want (n, 4) rows of t, x, y, z (s, m), "
                                     f"or (n, {len(shape)}) of {','.join(shape)}, n >= 1")
            header = ["t", "x", "y", "z"] if a.shape[1] == 4 else shape
            lines = [",".join(header)]
            lines += [",".join(_number_text("path", x) for x in row) for row in a]
            return "\n".join(lines) + "\n"
        raise TypeError(f"path: expects a file, CSV text or an (n, 4) array, not {type(path).__name__}")

    def track(self, path, controller="tip", control_rate=100, sensor_noise=0, sensor_delay=0, seed=1, kp=None,
              ki=None, dt=0.01, rtol=1e-4, atol=1e-7):
        """A closed loop along a path, as `armsim track` runs it (docs/control.md), on a
        fresh state at rest at p_atm (the persistent one is left alone).

        path: a path file, its CSV text (a str with a line break) or an array of rows:
        (n, 4) t, x, y, z (s, m, base frame; the planar arm's y 0), or a shape path's.
        controller: "tip" or "shape" (the built-in laws), a callable
        law(t, q, qd, tip, p) -> p_cmd called at every control tick with the (delayed,
        noisy) measurement as new NumPy arrays (q, qd the view's coordinates, named by
        coordinate_names; tip (3,) m; p (npressures,) the chambers' kPa), returning
        npressures commanded pressures (kPa absolute, clamped to [p_min, p_max] after),
        or a ctypes function pointer with armsim_controller_fn's C signature (called
        with ctx NULL). An exception raised in the law stops the run and is raised
        again here. control_rate (Hz, (0, 10000]), sensor_noise (m, [0, 1]),
        sensor_delay (s, [0, 10]), seed (0..4294967295), kp, ki (the built-in PI's gains;
        None: 0.2 and 1 1/s), dt (the rows' interval, s), rtol, atol: `armsim track`'s
        options.

        Returns a dict: "columns" (track_columns), "rows" (a NumPy array (nrows,
        columns) over the library's buffer), "rms_error_m", "max_error_m",
        "final_error_m" (|tip - target| over the ticks), "rms_error_settled_m" (after
        the first second), "ticks"."""
        import ctypes

        text = self._path_text(path)
        c_law = None
        if isinstance(controller, ctypes._CFuncPtr):
            c_law = ctypes.cast(controller, ctypes.c_void_p).value
            if not c_law:
                raise _error("controller", "controller: a NULL C function pointer")
        elif isinstance(controller, str):
            controller = _text("controller", controller)
        elif not callable(controller):
            raise TypeError(f"controller: expects \"tip\", \"shape\" or a callable law(t, q, qd, tip, p), "
                            f"not {type(controller).__name__}")
        d = _armsim.Data(self._c)
        try:
            rows, (rms, mx, final, settled, ticks) = d.track(text, controller, control_rate, sensor_noise,
                                                             sensor_delay, seed, kp, ki, dt, rtol, atol, c_law)
        except Error as e:
            # the C API names its options as the CLI spells them: here the keywords'
            name = _TRACK_FIELDS.get(getattr(e, "field", ""))
            if name is None or not str(e).startswith(e.field):
                raise
            raise _error(name, name + str(e)[len(e.field):]) from None
        return {"columns": self.track_columns, "rows": rows, "rms_error_m": rms, "max_error_m": mx,
                "final_error_m": final, "rms_error_settled_m": settled, "ticks": ticks}

    # --- the persistent state, for control loops --------------------------------------

    @property
    def _data(self):
        if self._d is None:
            self._d = _armsim.Data(self._c)
            if self._scene_pressures is not None:
                self._d.set_pressures(self._scene_pressures)
        return self._d

    def reset(self):
        """back to t = 0, straight at rest, the model's loads and obstacles, the scene's
        pressures (else p_atm)"""
        self._data.reset()
        if self._scene_pressures is not None:
            self._data.set_pressures(self._scene_pressures)

    def step(self, dt):
        """integrate the persistent state dt s on (the GIL released)"""
        self._data.step(dt)

    def integrate(self, t_end):
        """integrate the persistent state to time t_end s"""
        self._data.integrate(t_end)

    def set_pressures(self, pressures=None, p1=None, p2=None):
        """the pressures in force from now on (kPa absolute, each in [p_min, p_max])"""
        p = self._pressures(pressures, p1, p2)
        if p is None:
            raise _error("pressures", f"pressures is required ({self.npressures} values, kPa absolute in "
                                      f"[{self.p_min:g}, {self.p_max:g}])")
        self._data.set_pressures(p)

    @property
    def pressures(self):
        """the chambers' pressures now (kPa), a new array: under `supply: "ideal"` the
        commands at once, under "valve" lagging them (pressures_cmd are the commands);
        assigning sets the commands (set_pressures)"""
        return self._data.pressures()

    @pressures.setter
    def pressures(self, value):
        self.set_pressures(value)

    @property
    def pressures_cmd(self):
        """the commanded pressures (kPa), a new array: what set_pressures set (read-only)"""
        return self._data.pressures_cmd()

    def set_loads(self, loads):
        """the loads from now on: the document's list (or {"loads": [...]}); [] for none"""
        self._data.set_loads_json(_dumps("loads", loads if isinstance(loads, dict) else {"loads": loads}))

    def set_obstacles(self, obstacles):
        """the obstacles from now on: the document's list (or {"obstacles": [...]})"""
        self._data.set_obstacles_json(
            _dumps("obstacles", obstacles if isinstance(obstacles, dict) else {"obstacles": obstacles}))

    @property
    def world(self):
        """the persistent state's loads, obstacles and objects (objects at their poses now)"""
        return json.loads(self._data.world_json())

    def set_tolerances(self, rtol=1e-6, atol=1e-9):
        self._data.set_tolerances(rtol, atol)

    @property
    def state(self):
        """(q, qd): the coordinates (coordinate_names) and their rates, new arrays;
        assign (q, qd) to set them (either may be None to keep it)"""
        return self._data.state()

    @state.setter
    def state(self, value):
        if isinstance(value, dict):
            q, qd = value.get("q"), value.get("qd")
        else:
            try:
                q, qd = value
            except (TypeError, ValueError):
                raise TypeError("state: expects (q, qd) or {'q': ..., 'qd': ...}") from None
        self._data.set_state(q, qd)

    @property
    def tip(self):
        """the tip (x, y, z) m; y = 0 for the planar arm"""
        return self._data.tip()

    @property
    def t(self):
        """the persistent state's time, s"""
        return self._data.time()

    @property
    def row(self):
        """the persistent state as one row of the trajectory table, a dict by column"""
        r = self._data.row()
        return dict(zip(self.columns, r.tolist()))

    @property
    def stats(self):
        """(steps, right-hand sides, Newton matrices) since the integrator's last restart"""
        return self._data.stats()

    # --- frames -----------------------------------------------------------------------

    def render_now(self, width=640, height=480, camera=None, labels=True):
        """A frame of the persistent state as it is now (uint8 (height, width, 3)): its
        coordinates, time, pressures, and its world's obstacles, free objects where they
        are and contact forces, as `armsim render --t T` draws a run to T."""
        if isinstance(labels, (bool, np.bool_)) is False:
            raise TypeError(f"labels: expects True or False, not {type(labels).__name__}")
        return _renderer().render_data(self._data, width, height, camera, bool(labels))

    def render(self, q=None, width=640, height=480, camera=None, labels=True, pressures=None):
        """A frame as `armsim render` draws it, a uint8 array (height, width, 3): the arm
        at coordinates q (None: the steady state of the pressures, as `armsim render`
        draws it) under the pressures (default the persistent state's); camera None for
        render's framing, else (azimuth deg, elevation deg, distance m)."""
        p = self.pressures if pressures is None else self._pressures(pressures, None, None)
        if isinstance(labels, (bool, np.bool_)) is False:
            raise TypeError(f"labels: expects True or False, not {type(labels).__name__}")
        return _renderer().render(self._c, q, p, width, height, camera, bool(labels))
