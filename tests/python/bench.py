#!/usr/bin/env python3
"""make bench (make bench-python): the Python bindings' speed, printed, not asserted.

Usage: /usr/bin/python3 tests/python/bench.py [BUILD_DIR] [--quick]

  Env.step, planar, dt 0.05 s, a new random action every step     target >= 10,000 steps/s
  Env.step, Octarm VI, 3 modules per section, dt 0.05 s, random    target >= 1,000 steps/s
  VecEnv(64), Octarm VI, on 2 threads                              steps/s (printed)
  Python's share of a model.step call                              us (printed)

Where a target is missed it says so, and where the time goes: the C step alone (the
same pressures and steps in a C loop, _time_steps) against what Python adds."""
import os
import sys
import time

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.dirname(os.path.dirname(here))
args = [a for a in sys.argv[1:] if not a.startswith("--")]
QUICK = "--quick" in sys.argv
build = args[0] if args else "build"
build = build if os.path.isabs(build) else os.path.join(root, build)
sys.path.insert(0, os.path.join(build, "python"))
os.chdir(root)

import numpy as np  # noqa: E402

import armsim  # noqa: E402
from armsim import _armsim  # noqa: E402

SCALE = 0.2 if QUICK else 1.0


def best_of(fn, repeats=3):
    """the fastest of a few runs: the machine is shared, and the others' load only slows"""
    return min(fn() for _ in range(repeats))


def best_pair(f, g, repeats=5):
    """the fastest of each of two runs taken in turn, so that a spell of load from others
    falls on both alike"""
    a, b = [], []
    for _ in range(repeats):
        a.append(f())
        b.append(g())
    return min(a), min(b)


def _busy():
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    return (v[0] + v[1] + v[2] + v[5] + v[6] + v[7]) / os.sysconf("SC_CLK_TCK")


def _ours():
    t = os.times()
    return t.user + t.system


def env_rate(arm, steps, **kw):
    """Env.step steps/s under a new random action each step (drawn beforehand: the
    action's making is the caller's, not Env's); no episode ends in the window"""
    env = armsim.Env(arm, max_episode_steps=10**12, **kw)
    m = env.model
    acts = np.random.default_rng(0).uniform(m.p_min, m.p_max, size=(steps, m.npressures))

    def run():
        env.reset(seed=0)
        t = time.perf_counter()
        for a in acts:
            env.step(a)
        return time.perf_counter() - t

    # the same actions and steps in a C loop, at the Env's tolerances: the C step alone
    d = _armsim.Data(m._c)
    d.set_tolerances(env._rtol, env._atol)
    s, c = best_pair(run, lambda: (d.reset(), d._time_steps(acts, env.dt))[1])
    return steps / s, s / steps * 1e6, c / steps * 1e6, python_share(arm)


def python_share(arm, n=20000):
    """what Env.step costs beyond its C step: Env.step where C does next to nothing (the
    same action each time, so no restart, and dt 1e-9 s: CVODE's interpolant), less that
    C call timed in a C loop. More exact than the difference of two noisy totals"""
    n = int(n * SCALE)
    env = armsim.Env(arm, dt=1e-9, max_episode_steps=10**12)
    m = env.model
    a = np.full(m.npressures, 0.5 * (m.p_min + m.p_max))
    env.reset(seed=0)
    env.step(a)
    env.step(a)

    def run():
        t = time.perf_counter()
        for _ in range(n):
            env.step(a)
        return time.perf_counter() - t

    d = env._data
    acts = np.tile(a, (n, 1))
    s, c = best_pair(run, lambda: d._time_steps(acts, 1e-9))
    return (s - c) / n * 1e6


def tip_error(arm, steps=400):
    """the Env's tip against an rtol 1e-9 run under the same random actions: max (mm)"""
    acts = None
    tips = []
    for tol in ({}, {"rtol": 1e-9, "atol": 1e-12}):
        env = armsim.Env(arm, max_episode_steps=10**12, target=[0.0, 0.0, 0.0], **tol)
        m = env.model
        if acts is None:
            acts = np.random.default_rng(1).uniform(m.p_min, m.p_max, size=(steps, m.npressures))
        env.reset(seed=0)
        k = 2 * m.ncoords
        tips.append(np.array([env.step(a)[0][k:k + env._ntip] for a in acts]))
    return 1e3 * np.max(np.linalg.norm(tips[0] - tips[1], axis=1))


def report_env(name, arm, target, steps, **kw):
    rate, per, c, py = env_rate(arm, steps, **kw)
    verdict = "met" if rate >= target else "MISSED"
    print(f"{name:58s} {rate:9,.0f} steps/s   target {target:,}: {verdict} (rtol 1e-4: the Env's default)")
    print(f"{'':4s}the tip within {tip_error(arm):.2g} mm of an rtol 1e-9 run over 400 random actions")
    print(f"{'':4s}per step {per:7.1f} us: the C step alone (set pressures + armsim_step, in a C loop) "
          f"{c:7.1f} us; Python's share of Env.step {py:.2f} us")
    if rate < target:
        print(f"{'':4s}missed: the C step alone allows {1e6 / c:,.0f} steps/s, Python's {py:.2f} us a step is "
              f"{100 * py / per:.1f}% of it: the integrator's restart at each new action is what misses it")
    return rate


def vecenv_rate(n, threads, steps):
    v = armsim.VecEnv(n, arm="octarm", threads=threads, max_episode_steps=10**12)
    m = v.model
    acts = np.random.default_rng(0).uniform(m.p_min, m.p_max, size=(steps, n, m.npressures))

    def run():
        v.reset(seed=0)
        t = time.perf_counter()
        for a in acts:
            v.step(a)
        return time.perf_counter() - t

    return n * steps / best_of(run)


def call_overhead():
    """a model.step that does no integration (dt 1e-9 under the same pressures: CVODE's
    interpolant, a few hundred ns in C), through Model and through the extension alone,
    against the C call in a C loop"""
    m = armsim.Model()
    m.set_pressures(p1=300, p2=150)
    m.step(1.0)  # the integrator running, its steps beyond
    n = int(200000 * SCALE)
    d = m._data

    def through_model():
        t = time.perf_counter()
        for _ in range(n):
            m.step(1e-9)
        return time.perf_counter() - t

    def through_extension():
        step = d.step
        t = time.perf_counter()
        for _ in range(n):
            step(1e-9)
        return time.perf_counter() - t

    acts = np.tile(m.pressures, (n, 1))
    c = best_of(lambda: d._time_steps(acts, 1e-9)) / n * 1e6
    return best_of(through_model) / n * 1e6, best_of(through_extension) / n * 1e6, c


def main():
    b0, o0, w0 = _busy(), _ours(), time.perf_counter()
    print(f"armsim {armsim.__version__} from {os.path.join(build, 'python')}, {_armsim.cores()} cores, "
          f"Python {sys.version.split()[0]}, NumPy {np.__version__}")
    report_env("Env.step, planar, dt 0.05 s, random actions", "planar", 10000, int(5000 * SCALE))
    report_env("Env.step, Octarm VI 3 modules a section, dt 0.05 s, random", "octarm", 1000, int(1000 * SCALE))
    steps = max(5, int(40 * SCALE))
    r2 = vecenv_rate(64, 2, steps)
    r1 = vecenv_rate(64, 1, steps)
    print(f"{'VecEnv(64), Octarm VI, 2 threads (1 thread)':58s} {r2:9,.0f} steps/s   ({r1:,.0f}: x{r2 / r1:.2f})")
    model_us, ext_us, c_us = call_overhead()
    print(f"{'Python call overhead per model.step (dt 1e-9 s, no step)':58s} {model_us - c_us:9.2f} us   "
          f"(Model.step {model_us:.2f} us, the extension's step {ext_us:.2f} us, the C call {c_us:.2f} us)")
    wall = time.perf_counter() - w0
    others = max(0.0, (_busy() - b0) - (_ours() - o0)) / wall
    print(f"other processes used {others:.2f} of the {_armsim.cores()} cores meanwhile"
          + (" (the figures above are slower than the machine's)" if others > 0.2 else ""))


if __name__ == "__main__":
    main()
