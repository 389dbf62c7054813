"""armsim.Env and armsim.VecEnv: the reaching task with the Gymnasium API (docs/python.md).

The task: the arm starts straight at rest at p_atm; each step the action (every
actuator's pressure, kPa absolute) is clipped into [p_min, p_max] and held for dt s;
reward = - the tip's distance to the target (m); terminated when that distance is below
`tolerance` (m), truncated after `max_episode_steps` steps. The observation is one
float64 vector: q (ncoords), qd (ncoords), the tip, the target (x, z for the planar arm;
x, y, z otherwise), m, rad, m/s, rad/s."""

import numpy as np

from . import _armsim
from ._model import Model, _error

try:  # Gymnasium when it is there (it is no Debian 12 package): its Env and Box
    import gymnasium as _gym
    from gymnasium.spaces import Box as _GymBox
except ImportError:
    _gym = None
    _GymBox = None

__all__ = ["Env", "VecEnv", "Box"]


class _Box:
    """A Box space without Gymnasium: low, high, shape, dtype, sample(), seed(),
    contains(), as gymnasium.spaces.Box has them."""

    def __init__(self, low, high, shape=None, dtype=np.float64, seed=None):
        self.dtype = np.dtype(dtype)
        shape = tuple(shape) if shape is not None else np.shape(low)
        self.shape = shape
        self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), shape).copy()
        self._rng = np.random.default_rng(seed)

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)
        return [seed]

    @property
    def np_random(self):
        return self._rng

    def sample(self):
        """uniform within finite bounds, normal where both are infinite, exponential from
        a finite bound (Gymnasium's rule)"""
        lo, hi = self.low, self.high
        out = np.empty(self.shape, dtype=self.dtype)
        both = np.isfinite(lo) & np.isfinite(hi)
        out[both] = self._rng.uniform(lo[both], hi[both])
        none = ~np.isfinite(lo) & ~np.isfinite(hi)
        out[none] = self._rng.normal(size=int(none.sum()))
        below = np.isfinite(lo) & ~np.isfinite(hi)
        out[below] = lo[below] + self._rng.exponential(size=int(below.sum()))
        above = ~np.isfinite(lo) & np.isfinite(hi)
        out[above] = hi[above] - self._rng.exponential(size=int(above.sum()))
        return out

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == self.shape and bool(np.all(x >= self.low) and np.all(x <= self.high))

    __contains__ = contains

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


def Box(low, high, shape=None, dtype=np.float64, seed=None):
    """gymnasium.spaces.Box when Gymnasium is importable, else armsim's own"""
    if _GymBox is not None:
        return _GymBox(low=low, high=high, shape=shape, dtype=dtype, seed=seed)
    return _Box(low, high, shape, dtype, seed)


class _PlainEnv:
    """what gymnasium.Env gives an environment besides its methods, without Gymnasium"""

    spec = None

    @property
    def unwrapped(self):
        return self

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


_Base = _gym.Env if _gym is not None else _PlainEnv

_MODEL_KEYS = ("preset", "modules", "params", "scene", "sections", "gravity")


def _check_positive_int(field, v, hi):
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
        raise TypeError(f"{field}: expects a whole number, not {type(v).__name__}")
    if not 1 <= v <= hi:
        raise _error(field, f"{field}: {v} is outside 1..{hi}")
    return int(v)


def _check_positive(field, v, hi):
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise TypeError(f"{field}: expects a number, not {type(v).__name__}")
    v = float(v)
    if not (v > 0 and v <= hi):
        raise _error(field, f"{field}: {v:g} is outside (0, {hi:g}]")
    return v


class _Task:
    """what Env and VecEnv share: the model, the spaces, targets"""

    def _setup(self, arm, dt, target, max_episode_steps, tolerance, model_kw):
        # CVODE's tolerances: 1e-4 and 1e-7 by default, not simulate's 1e-6 and 1e-9: a
        # new pressure every step restarts the integrator, and at 1e-4 the tip stays
        # within 0.01 mm of a converged run over 20 s of random pressures
        # (make bench prints it: 0.003 mm planar, 0.006 mm Octarm VI) for half the steps;
        # rtol=1e-6 for simulate's accuracy
        self._rtol = model_kw.pop("rtol", 1e-4)
        self._atol = model_kw.pop("atol", 1e-7)
        unknown = [k for k in model_kw if k not in _MODEL_KEYS]
        if unknown:
            raise TypeError(f"unexpected keyword argument {unknown[0]!r} (Model's: {', '.join(_MODEL_KEYS)})")
        self.model = Model(arm=arm, **model_kw)
        m = self.model
        self.dt = _check_positive("dt", dt, 1e6)
        self.max_episode_steps = _check_positive_int("max_episode_steps", max_episode_steps, 10**12)
        self.tolerance = _check_positive("tolerance", tolerance, 1e3)
        self._ntip = m._c.ntip
        self._k = 2 * m.ncoords + 2 * self._ntip
        self._fixed = None if target is None else self._target_arg(target)
        self.observation_space = Box(-np.inf, np.inf, (self._k,), np.float64)
        self.action_space = Box(m.p_min, m.p_max, (m.npressures,), np.float64)
        tipn = ["tip_x", "tip_z"] if self._ntip == 2 else ["tip_x", "tip_y", "tip_z"]
        self.observation_names = (list(m.coordinate_names) + list(m.rate_names) + tipn +
                                  [n.replace("tip", "target") for n in tipn])

    def _target_arg(self, target):
        """a target as the observation holds it: (x, z) for the planar arm, (x, y, z)
        otherwise; the planar arm takes (x, y, z) with y = 0 too"""
        t = np.asarray(_armsim_vec(target, "target"), dtype=float)
        if self._ntip == 2 and t.shape == (3,):
            if t[1] != 0:
                raise _error("target", f"target: y = {t[1]:g}; the planar arm's tip stays at y = 0")
            t = t[[0, 2]]
        if t.shape != (self._ntip,) or not np.all(np.isfinite(t)):
            raise _error("target", f"target: expects {self._ntip} finite numbers (m: "
                                   f"{'x, z' if self._ntip == 2 else 'x, y, z'})")
        return t

    def _random_pressures(self, rng):
        m = self.model
        return rng.uniform(m.p_min, m.p_max, size=m.npressures)

    def _targets(self, rngs, threads=1):
        """a reachable target per generator: the tip of the steady state of uniformly
        random pressures (drawn again, at most 20 times, where a steady state fails)"""
        n = len(rngs)
        out = np.empty((n, self._ntip))
        todo = list(range(n))
        for _ in range(20):
            p = np.array([self._random_pressures(rngs[i]) for i in todo])
            tips, ok = self.model._c.equilibrium_tips(p, threads)
            left = []
            for j, i in enumerate(todo):
                if ok[j]:
                    out[i] = tips[j, [0, 2]] if self._ntip == 2 else tips[j]
                else:
                    left.append(i)
            todo = left
            if not todo:
                return out
        raise _error("target", "target: no steady state found for 20 random pressure sets")


def _armsim_vec(v, field):
    if isinstance(v, (str, bytes)) or not hasattr(v, "__len__"):
        raise TypeError(f"{field}: expects a sequence of numbers, not {type(v).__name__}")
    for x in v:
        if isinstance(x, (str, bytes, bool)) or x is None:
            raise TypeError(f"{field}: expects numbers, not {type(x).__name__}")
    return v


class Env(_Task, _Base):
    """The reaching task on one arm, with the Gymnasium API:

    Env(arm="planar", dt=0.05, target=None, max_episode_steps=200, tolerance=0.01,
        render_mode="rgb_array", rtol=1e-4, atol=1e-7, **Model's keywords: preset,
        modules, params, scene, sections, gravity)

    target None: a new reachable target at each reset (the tip of the steady state of
    uniformly random pressures); else a fixed one (x, z or x, y, z, m).
    reset(seed=None, options=None) -> (obs, info); options={"target": [...]} sets this
    episode's. step(action) -> (obs, reward, terminated, truncated, info)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(self, arm="planar", dt=0.05, target=None, max_episode_steps=200, tolerance=0.01,
                 render_mode="rgb_array", **model_kw):
        self._setup(arm, dt, target, max_episode_steps, tolerance, model_kw)
        if render_mode not in (None, "rgb_array"):
            raise _error("render_mode", f"render_mode: {render_mode!r} is not one of None, 'rgb_array'")
        self.render_mode = render_mode
        self.metadata = dict(self.metadata, render_fps=1.0 / self.dt)
        self._data = self.model._data
        self._data.set_tolerances(self._rtol, self._atol)  # kept by every reset
        self._obs = np.zeros(self._k)
        self._target = np.zeros(self._ntip)
        self._steps = 0
        self._np_random = None  # Gymnasium's attribute: its np_random property reads it
        self._reach_step = self._data.reach_step  # bound once: a step is a few microseconds

    @property
    def np_random(self):
        if self._np_random is None:
            self._np_random = np.random.default_rng()
        return self._np_random

    @np_random.setter
    def np_random(self, rng):
        self._np_random = rng

    @property
    def target(self):
        return self._target.copy()

    def reset(self, *, seed=None, options=None):
        # what is refused is refused before anything changes: the target, then the seed
        target = None if not options else options.get("target")
        given = None if target is None else self._target_arg(target)
        rng = None if seed is None else np.random.default_rng(seed)
        if rng is not None:
            self._np_random = rng
        self._data.reset()
        if given is not None:
            self._target = given
        elif self._fixed is not None:
            self._target = self._fixed.copy()
        else:
            self._target = self._targets([self.np_random])[0]
        self._steps = 0
        dist = self._data.observe(self._target, self._obs)
        return self._obs.copy(), {"distance": dist, "target": self._target.copy()}

    def step(self, action):
        dist = self._reach_step(action, self.dt, self._target, self._obs)
        self._steps += 1
        return (self._obs.copy(), -dist, dist < self.tolerance, self._steps >= self.max_episode_steps,
                {"distance": dist})

    def render(self):
        """the frame of the arm as it is now: its state, time, pressures, and its world's
        obstacles, objects and contact forces, as `armsim render --t` draws a run"""
        if self.render_mode is None:
            return None
        return self.model.render_now()

    def close(self):
        pass


class VecEnv(_Task):
    """n reaching tasks stepped in one call on C threads (armsim_step_many):

    VecEnv(n, arm="planar", dt=0.05, target=None, threads=0, max_episode_steps=200,
           tolerance=0.01, rtol=1e-4, atol=1e-7, **Model's keywords)

    threads 0: one per core. step(actions (n, npressures)) -> obs (n, k), rewards (n,),
    terminated (n,), truncated (n,), infos; an environment that finishes is reset at
    once, as Gymnasium's vector environments do (same-step autoreset): its row of obs is
    the new episode's first, infos["final_observation"][i] the last one of the old
    (infos["_final_observation"] marks which)."""

    def __init__(self, n, arm="planar", dt=0.05, target=None, threads=0, max_episode_steps=200, tolerance=0.01,
                 **model_kw):
        n = _check_positive_int("n", n, 100000)
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or not 0 <= threads <= 256:
            raise _error("threads", f"threads: {threads!r} is outside 0..256 (0: one per core)")
        self._setup(arm, dt, target, max_episode_steps, tolerance, model_kw)
        self.num_envs = n
        self.threads = int(threads)
        self.single_observation_space = self.observation_space
        self.single_action_space = self.action_space
        m = self.model
        self.observation_space = Box(-np.inf, np.inf, (n, self._k), np.float64)
        self.action_space = Box(np.full((n, m.npressures), m.p_min), np.full((n, m.npressures), m.p_max),
                                (n, m.npressures), np.float64)
        self._datas = [_armsim.Data(m._c) for _ in range(n)]
        for d in self._datas:
            d.set_tolerances(self._rtol, self._atol)  # kept by every reset
        self._batch = _armsim.Batch(self._datas)
        self._obs = np.zeros((n, self._k))
        self._dist = np.zeros(n)
        self._targets_now = np.zeros((n, self._ntip))
        self._steps = np.zeros(n, dtype=np.int64)
        self._rngs = [np.random.default_rng() for _ in range(n)]
        self._fresh = False

    def _reset_some(self, idx):
        for i in idx:
            self._datas[i].reset()
        if self._fixed is not None:
            self._targets_now[idx] = self._fixed
        else:
            self._targets_now[idx] = self._targets([self._rngs[i] for i in idx], self.threads)
        for i in idx:
            self._dist[i] = self._datas[i].observe(self._targets_now[i], self._obs[i])
        self._steps[idx] = 0

    def reset(self, *, seed=None, options=None):
        """seed: an int (environment i gets seed + i, so that it runs as Env(...).reset(
        seed=seed + i) does) or a list of n seeds"""
        if seed is not None:
            seeds = list(seed) if isinstance(seed, (list, tuple)) else [seed + i for i in range(self.num_envs)]
            if len(seeds) != self.num_envs:
                raise _error("seed", f"seed: {len(seeds)} seeds for {self.num_envs} environments")
            self._rngs = [np.random.default_rng(s) for s in seeds]
        self._reset_some(np.arange(self.num_envs))
        self._fresh = True
        return self._obs.copy(), {"distance": self._dist.copy(), "target": self._targets_now.copy()}

    @property
    def targets(self):
        return self._targets_now.copy()

    def step(self, actions):
        if not self._fresh:
            raise RuntimeError("VecEnv.step before reset()")
        failures = self._batch.reach_step(actions, self.dt, self.threads, self._targets_now, self._obs, self._dist)
        if failures:
            # the others have stepped; the episode's counts and autoreset have not: the
            # caller resets (every failure listed, the first named as the field)
            i, field, message = failures[0]
            more = f" (and {len(failures) - 1} more: environments {', '.join(str(f[0]) for f in failures[1:])})" if len(failures) > 1 else ""
            self._fresh = False
            raise _error(field, f"environment {i}: {message}{more}; reset() before the next step")
        self._steps += 1
        rewards = -self._dist
        terminated = self._dist < self.tolerance
        truncated = self._steps >= self.max_episode_steps
        done = terminated | truncated
        infos = {"distance": self._dist.copy()}
        if done.any():
            idx = np.flatnonzero(done)
            final = np.empty(self.num_envs, dtype=object)
            final_info = np.empty(self.num_envs, dtype=object)
            for i in idx:
                final[i] = self._obs[i].copy()
                final_info[i] = {"distance": float(self._dist[i])}
            infos.update(final_observation=final, _final_observation=done.copy(), final_info=final_info,
                         _final_info=done.copy())
            self._reset_some(idx)
        return self._obs.copy(), rewards, terminated, truncated, infos

    def close(self):
        pass
