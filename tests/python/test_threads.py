"""Threads: two Python threads simulating at once run at least 1.6x faster than one
after the other (the GIL released, the model shared), and VecEnv(16) on 2 threads steps
at least 1.6x the throughput of 16 Envs stepped in a Python loop.

These are ratios of wall-clock times on the same machine a moment apart: load from
others shows in both halves, but a core taken away for the whole measurement caps the
ratio near 1, so each measures up to three times and keeps the best ratio. They need
two cores: with fewer they are skipped, saying so.

The machine may be shared: while others' processes run, a core is not ours and no
ratio can reach 2. Each measurement therefore also reads /proc/stat and the process's
own CPU time: a measurement during which other processes took more than a fifth of a
core is taken again (up to 8 times, two seconds apart), and when none was free of them
the test is skipped, saying what it saw. A GIL held or threads that serialize leave a
core idle instead, which that check does not excuse: they fail."""
import os
import threading
import time

import numpy as np
import pytest

from armsim import _armsim

P9 = [300, 101.325, 101.325, 101.325, 250, 101.325, 101.325, 101.325, 200]
SCHEDULE = "".join(f"{t},{','.join(str(p) for p in np.roll(P9, t))}\n" for t in range(0, 400, 2))

pytestmark = pytest.mark.skipif(_armsim.cores() < 2, reason="needs 2 cores")


def _busy_ticks():
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    return (v[0] + v[1] + v[2] + v[5] + v[6] + v[7]) / os.sysconf("SC_CLK_TCK")  # all but idle, iowait


def _ours():
    t = os.times()
    return t.user + t.system


def _best_ratio(measure, tries=8, want=1.6):
    """measure() -> (ratio, wall s); the best ratio of those measured while the machine
    was ours, and what each try saw"""
    seen, best = [], None
    for k in range(tries):
        b0, o0, w0 = _busy_ticks(), _ours(), time.perf_counter()
        ratio = measure()
        wall = time.perf_counter() - w0
        others = max(0.0, (_busy_ticks() - b0) - (_ours() - o0)) / wall  # cores others used
        seen.append(f"{ratio:.2f} (others {others:.2f} cores)")
        if others <= 0.2:
            best = ratio if best is None else max(best, ratio)
            if best >= want:
                break
        time.sleep(2.0)
    if best is None:
        # never ours: no measurement can tell a ratio here. Skipped, saying so (the
        # suite's line counts it neither way); on a machine of its own (CI) it counts
        pytest.skip(f"the machine was never ours: others took a core in every try: {seen}")
    return best, seen


def test_two_threads_simulate_concurrently(armsim):
    m = armsim.Model("octarm")

    def run(t_end):
        m.simulate(schedule=SCHEDULE, t_end=t_end, dt=1.0)

    # a workload of about 1 s on this machine (scaled from a short run)
    t = time.perf_counter()
    run(20.0)
    per_s = (time.perf_counter() - t) / 20.0
    t_end = min(398.0, max(20.0, 1.0 / per_s))

    def measure():
        t0 = time.perf_counter()
        run(t_end)
        run(t_end)
        serial = time.perf_counter() - t0
        ths = [threading.Thread(target=run, args=(t_end,)) for _ in range(2)]
        t0 = time.perf_counter()
        for th in ths:
            th.start()
        for th in ths:
            th.join()
        return serial / (time.perf_counter() - t0)

    best, ratios = _best_ratio(measure)
    print(f"two threads simulating / one after the other: {ratios}")  # seen with -s
    assert best >= 1.6, f"2 threads / serial speed-ups {ratios} (t_end {t_end:.0f} s)"


def test_vecenv_16_beats_16_envs_in_a_loop(armsim):
    n, steps = 16, 40
    rng = np.random.default_rng(1)
    # random actions, no episode ends in the window (its resets would time the targets)
    acts = rng.uniform(101.325, 448.15, size=(steps, n, 9))
    envs = [armsim.Env("octarm", max_episode_steps=10**6) for _ in range(n)]
    vec = armsim.VecEnv(n, arm="octarm", threads=2, max_episode_steps=10**6)

    def measure():
        for i, e in enumerate(envs):
            e.reset(seed=i)
        t0 = time.perf_counter()
        for k in range(steps):
            for i, e in enumerate(envs):
                e.step(acts[k, i])
        loop = time.perf_counter() - t0
        vec.reset(seed=0)
        t0 = time.perf_counter()
        for k in range(steps):
            vec.step(acts[k])
        return loop / (time.perf_counter() - t0)

    best, ratios = _best_ratio(measure)
    print(f"VecEnv(16) on 2 threads / 16 Envs in a loop: {ratios}")  # seen with -s
    assert best >= 1.6, f"VecEnv(16) on 2 threads / 16 Envs in a loop: {ratios}"
