"""Model's persistent state for control loops, its properties, and the GIL released in
every long call."""
import threading
import time

import numpy as np
import pytest

from conftest import cli, cli_json


def test_step_continues_as_one_integration(armsim):
    # stepping 0.05 s at a time under constant pressures lands where simulate's rows are:
    # the same integration, stopped at each row (CVODE keeps going between them). Within
    # 1e-6 m / rad: the interpolated rows and the stops differ by the integrator's error
    # at rtol 1e-6, not by more
    m = armsim.Model()
    run = m.simulate(p1=300, p2=150, t_end=1.0, dt=0.05)
    m.set_pressures(p1=300, p2=150)
    qs = []
    for _ in range(20):
        m.step(0.05)
        qs.append(m.state[0])
    assert m.t == pytest.approx(1.0, abs=1e-12)
    got = np.array(qs)
    want = np.column_stack([run[c][1:] for c in m.coordinate_names])
    assert np.max(np.abs(got - want)) < 1e-6


def test_state_tip_pressures_reset(armsim):
    m = armsim.Model()
    q, qd = m.state
    assert q.shape == qd.shape == (m.ncoords,) and not qd.any()
    assert np.allclose(q, m.rest_state())
    assert m.tip.shape == (3,) and m.tip[1] == 0 and m.tip[2] == pytest.approx(0.3937)
    assert m.pressures.tolist() == [m.p_atm, m.p_atm]
    m.pressures = [250, 150]
    assert m.pressures.tolist() == [250, 150]
    m.step(0.5)
    q1, qd1 = m.state
    assert m.t == pytest.approx(0.5) and qd1.any()
    # the tip is the model's tip of the state
    assert np.array_equal(m.tip, m.tip_of(q1))
    # a state set is the state read back, the integrator restarting there
    m.state = (q1 * 1.01, None)
    assert np.allclose(m.state[0], q1 * 1.01) and np.array_equal(m.state[1], qd1)
    m.reset()
    assert m.t == 0 and np.allclose(m.state[0], m.rest_state()) and m.pressures.tolist() == [m.p_atm] * 2


def test_equilibrium_is_where_a_long_step_settles(armsim):
    # the steady state is the dynamics' limit: 30 s of stepping from rest ends within
    # 1e-6 (m, rad) of it (the bend's slowest mode decays far faster than 30 s)
    m = armsim.Model()
    m.set_pressures(p1=300, p2=150)
    m.step(30.0)
    eq = m.equilibrium()  # the pressures in force
    assert eq["p1"] == 300 and np.max(np.abs(m.state[0] - eq["q"])) < 1e-6


def test_loads_between_steps(armsim):
    # a tip force along +x moves the tip toward +x; [] takes it away again, and after
    # 20 s the arm is back within 1e-5 m (its slowest bend decays in a few seconds)
    m = armsim.Model()
    m.set_pressures(p1=200, p2=200)
    m.step(5.0)
    x0 = m.tip[0]
    m.set_loads([{"module": "tip", "force": [1.0, 0, 0]}])
    m.step(5.0)
    x1 = m.tip[0]
    m.set_loads([])
    m.step(20.0)
    assert x1 > x0 + 0.01 and abs(m.tip[0] - x0) < 1e-5
    assert m.world["loads"] == []


def test_world_scene_and_obstacles(armsim):
    m = armsim.Model(scene="wall_octarm")
    assert m.arm == "octarm" and m.scene_pressures is not None and len(m.scene_pressures) == 9
    assert m.pressures.tolist() == m.scene_pressures.tolist()  # the scene's, as the CLI shows it
    assert m.world["obstacles"], "the wall"
    m.step(0.2)
    m.reset()
    assert m.pressures.tolist() == m.scene_pressures.tolist()


def test_row_and_stats(armsim):
    m = armsim.Model()
    m.set_pressures(p1=300, p2=150)
    m.step(0.1)
    row = m.row
    assert list(row) == list(m.columns) and row["t"] == pytest.approx(0.1) and row["p1"] == 300
    steps, rhs, jac = m.stats
    assert steps > 0 and rhs >= steps


def test_render_of_a_state_and_the_steady_state(armsim):
    m = armsim.Model()
    m.set_pressures(p1=344.735, p2=137.894)
    steady = m.render(labels=False)
    eq = m.equilibrium()
    at_q = m.render(q=eq["q"], labels=False)
    rest = m.render(q=m.rest_state(), labels=False)
    assert steady.shape == (480, 640, 3)
    # the steady state drawn at its own coordinates is the same frame; the rest state is not
    assert np.array_equal(steady, at_q) and not np.array_equal(steady, rest)


def _blocked(call):
    """(the longest a pure-Python loop on this thread stood still, the call's time) while
    another thread ran call() once: a call that holds the GIL stops the loop for all of
    itself; one that releases it, only for what the OS gives away (a few ms)"""
    go = threading.Event()
    took = []

    def work():
        go.wait()  # the loop below is running: it sees the whole call
        t = time.perf_counter()
        call()
        took.append(time.perf_counter() - t)

    th = threading.Thread(target=work)
    th.start()
    last = time.perf_counter()
    go.set()
    longest = 0.0
    while th.is_alive():
        now = time.perf_counter()
        longest = max(longest, now - last)
        last = now
    th.join()
    return longest, took[0]


def test_long_calls_release_the_gil(armsim):
    # each call takes 0.1-0.5 s (more on a loaded machine). Held, the GIL stops the loop
    # for the whole call; released, the loop stands still only while the OS runs another
    # thread on its core: a few ms, tens at worst with other builds on both cores (the
    # scheduler's slices). Asserted: the longest stop under half the call (and the call
    # long enough, 50 ms, for that to tell the two apart)
    p9 = [300, 101.325, 101.325, 101.325, 250, 101.325, 101.325, 101.325, 200]
    sched = "".join(f"{t * 0.5},{','.join(str(p) for p in np.roll(p9, t))}\n" for t in range(200))
    octarm = armsim.Model("octarm")
    long_arm = armsim.Model(modules=200)
    long_arm.set_pressures(p1=300, p2=150)
    long_octarm = armsim.Model("octarm", modules=60)
    inverse_arm = armsim.Model("octarm", modules=10)
    modes_arm = armsim.Model("octarm", modules=25)
    state = {"p": 150.0}

    def step():
        state["p"] = 450.0 - state["p"]  # a new pressure each time: a restart, a real step
        long_arm.set_pressures(p1=300, p2=state["p"])
        long_arm.step(2.0)

    for name, call in [("simulate", lambda: octarm.simulate(schedule=sched, t_end=60, dt=1.0)),
                       ("step", step),
                       ("equilibrium", lambda: long_octarm.equilibrium(pressures=p9)),
                       ("inverse", lambda: inverse_arm.inverse(tip=[0.02, 0.01, 1.33])),
                       ("modes", lambda: modes_arm.modes(pressures=p9)),
                       ("render", lambda: octarm.render(pressures=p9, width=3072, height=2304))]:
        longest, took = _blocked(call)
        assert took > 0.05, f"{name}: {took:.3f} s, too short to tell"
        assert longest < 0.5 * took, f"{name}: the loop stood still {longest:.3f} s of the call's {took:.3f} s"


def test_one_state_one_thread(armsim):
    # the persistent state belongs to one thread at a time: a second thread's call while
    # the first's step runs is refused (RuntimeError), not a data race. The main thread
    # tries for as long as the step runs (a step response of 3 x 30 modules: 0.3-2 s);
    # a call between the worker's start and its step goes through, as it may
    m = armsim.Model("octarm", modules=30)
    m.set_pressures([300] * 9)
    started = threading.Event()

    def long_step():
        started.set()
        m.step(5.0)

    th = threading.Thread(target=long_step)
    th.start()
    started.wait()
    refused = []
    while th.is_alive() and len(refused) < 2:
        for call in (lambda: m.step(0.01), lambda: m.set_pressures([200] * 9)):
            try:
                call()
            except RuntimeError as e:
                assert "another thread" in str(e)
                refused.append(call)
        time.sleep(0.001)
    th.join()
    assert len(refused) >= 2, "the step ended before a second thread's call was refused: make it longer"
    m.step(0.01)  # free again


def test_version(armsim):
    # the library's version is the headers' the extension was built with
    assert armsim.__version__ == armsim._armsim.VERSION_STRING
    assert "SUNDIALS" in armsim.build_info


def test_no_memory_grows_over_calls_and_refusals(armsim):
    # the extension's references and the C buffers (simulate's table, JSON texts, errors)
    # are all given back: 3,000 more rounds of calls and refusals after 1,000 leave the
    # resident size where it was, within 256 KB (the allocator's own slack; a leak of a
    # table a round would be megabytes)
    import gc
    m = armsim.Model()
    env = armsim.Env()
    env.reset(seed=0)

    def rss_kb():
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * 4

    def rounds(k):
        for _ in range(k):
            for bad in ([500, 120], [float("nan"), 1]):
                try:
                    m.equilibrium(pressures=bad)
                except armsim.Error:
                    pass
            try:
                m.simulate(schedule="0,900,100\n")
            except armsim.Error:
                pass
            m.simulate(p1=300, p2=150, t_end=0.05, dt=0.01)
            m.equilibrium(p1=300, p2=150)
            env.step([300, 150])

    rounds(1000)
    gc.collect()
    before = rss_kb()
    rounds(3000)
    gc.collect()
    assert rss_kb() - before < 256
