"""Model.track: closed loops as `armsim track` runs them (docs/control.md), a law of
one's own as a Python callable or a C function (ctypes), the refusals, and
Model.pressures_cmd beside the chambers' pressures."""
import ctypes
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT, cli_json
from test_errors import raises

CIRCLE = os.path.join(ROOT, "data", "paths", "circle.csv")

# a static target for the planar arm (near the steady state of 250, 150 kPa: x 28 mm,
# z 443 mm), held 3 s
PLANAR_PATH = "t,x,y,z\n0,0.03,0,0.44\n3,0.03,0,0.44\n"

# One law written twice, in C and in Python, the same operations in the same order: a
# PI on the tip's error toward (0.03, 0.44) through constant gains, with small terms in
# q, qd and the chambers' p so that every input counts. Its integral lives in the law
# and starts again at t = 0 (a run's first tick).
LAW_C = r"""
static double ix, iz, t_last;
int law(void *ctx, double t, const double *q, const double *qd, const double *tip, const double *p, double *p_cmd) {
  (void)ctx;
  if (t == 0) { ix = 0; iz = 0; t_last = 0; }
  const double ex = 0.03 - tip[0], ez = 0.44 - tip[2];
  const double dt = t - t_last;
  t_last = t;
  ix = ix + ex * dt;
  iz = iz + ez * dt;
  const double u = 1000.0 * ex + 4000.0 * ix, w = 2000.0 * ez + 8000.0 * iz;
  p_cmd[0] = 200.0 + u + w + 0.5 * q[0] - 0.01 * qd[0] + 0.001 * (p[0] - 101.325);
  p_cmd[1] = 200.0 - u + w - 0.5 * q[0] + 0.01 * qd[1] + 0.001 * (p[1] - 101.325);
  return 0;
}
"""


def make_law_py():
    st = {"ix": 0.0, "iz": 0.0, "t_last": 0.0}

    def law(t, q, qd, tip, p):
        if t == 0:
            st["ix"], st["iz"], st["t_last"] = 0.0, 0.0, 0.0
        ex, ez = 0.03 - tip[0], 0.44 - tip[2]
        dt = t - st["t_last"]
        st["t_last"] = t
        st["ix"] = st["ix"] + ex * dt
        st["iz"] = st["iz"] + ez * dt
        u, w = 1000.0 * ex + 4000.0 * st["ix"], 2000.0 * ez + 8000.0 * st["iz"]
        return [200.0 + u + w + 0.5 * q[0] - 0.01 * qd[0] + 0.001 * (p[0] - 101.325),
                200.0 - u + w - 0.5 * q[0] + 0.01 * qd[1] + 0.001 * (p[1] - 101.325)]

    return law


@pytest.fixture(scope="module")
def law_so(tmp_path_factory):
    """LAW_C built with the system's cc into a shared object, loaded with ctypes (ISO
    C11, no contraction into fused multiply-adds: the same rounding as Python's)"""
    cc = shutil.which("cc")
    if not cc:
        pytest.skip("no C compiler (cc) to build the C law")
    d = tmp_path_factory.mktemp("law")
    src, so = d / "law.c", d / "law.so"
    src.write_text(LAW_C)
    subprocess.run([cc, "-std=c11", "-O2", "-ffp-contract=off", "-fPIC", "-shared", "-o", str(so), str(src)],
                   check=True, capture_output=True)
    return ctypes.CDLL(str(so))


def test_python_law_equals_the_same_law_in_c(armsim, law_so):
    # the test: a Python controller gives the same trajectory as the same law in
    # C. The C law is passed as a ctypes function pointer (armsim_controller_fn); every
    # row (targets, tips, commands, chambers) is equal bit for bit, and the errors
    m = armsim.Model()
    c = m.track(PLANAR_PATH, controller=law_so.law, dt=0.05)
    py = m.track(PLANAR_PATH, controller=make_law_py(), dt=0.05)
    assert c["columns"] == py["columns"] == m.track_columns
    assert c["rows"].shape == py["rows"].shape == (61, 7 + 2 * 2)
    assert np.array_equal(c["rows"], py["rows"]), np.max(np.abs(c["rows"] - py["rows"]))
    for k in ("rms_error_m", "max_error_m", "final_error_m", "rms_error_settled_m", "ticks"):
        assert c[k] == py[k], k
    # and the law does something: the tip ends near its target (measured 0.14 mm), the
    # commands moving
    assert py["final_error_m"] < 1e-3
    assert py["rows"][:, 7].std() > 1
    # a second run is the same run (the law restarts at t = 0)
    again = m.track(PLANAR_PATH, controller=law_so.law, dt=0.05)
    assert np.array_equal(again["rows"], c["rows"])


def test_builtin_tip_loop_matches_the_cli(armsim):
    # Model.track(controller="tip") on the shipped circle is `armsim track --format json`
    m = armsim.Model("octarm")
    got = m.track(CIRCLE, controller="tip")
    want = cli_json("track", "--arm", "octarm", "--path", CIRCLE, "--format", "json")
    assert abs(got["rms_error_settled_m"] - want["rms_error_settled_m"]) < 1e-9
    for k in ("rms_error_m", "max_error_m", "final_error_m"):
        assert abs(got[k] - want[k]) < 1e-9, k
    assert got["ticks"] == want["ticks"] == 1201
    rows = got["rows"]
    assert rows.shape == (1201, 7 + 2 * 9) and rows[-1, 0] == pytest.approx(12)
    # the commands within the working range, the chambers equal to them (ideal supply)
    cmd, ch = rows[:, 7:16], rows[:, 16:]
    assert cmd.min() >= m.p_min and cmd.max() <= m.p_max
    assert np.array_equal(cmd[1:], ch[1:])


def test_path_forms_run_alike(armsim, tmp_path):
    # a file, its text and an (n, 4) array of its rows are the same path (numbers as
    # repr: the same doubles as the text's)
    m = armsim.Model()
    f = tmp_path / "p.csv"
    f.write_text(PLANAR_PATH)
    a = np.array([[0, 0.03, 0, 0.44], [3, 0.03, 0, 0.44]])
    runs = [m.track(x, dt=0.1) for x in (str(f), f, PLANAR_PATH, a, a.tolist())]
    for r in runs[1:]:
        assert np.array_equal(r["rows"], runs[0]["rows"])
    assert runs[0]["final_error_m"] < 1e-3  # the built-in tip loop reaches it


def test_shape_loop_and_a_law_on_a_shape_path(armsim):
    # a planar shape path (t, s, theta_deg) as an (n, 3) array, reached by the built-in
    # shape loop; a Python law on the same path runs too (its targets the path's)
    m = armsim.Model()
    eq = m.equilibrium(p1=250, p2=150)
    path = np.array([[0, eq["s"], eq["theta_deg"]], [6, eq["s"], eq["theta_deg"]]])
    r = m.track(path, controller="shape", dt=0.5)
    assert r["final_error_m"] < 1e-3
    held = m.track(path, controller=lambda t, q, qd, tip, p: [250, 150], dt=0.5)
    assert held["rows"][-1, 7:9].tolist() == [250, 150]
    assert np.allclose(held["rows"][-1, 1:4], r["rows"][-1, 1:4])  # the same target tip
    raises(m.track, path, controller="tip", field="controller", words="tip path")


def test_the_law_sees_the_measurement(armsim):
    # each tick: t at the control rate; q, qd the view's coordinates (new arrays each
    # time), the tip (3,), the chambers' pressures; sequences, tuples and arrays returned
    m = armsim.Model("octarm")
    seen = []

    def law(t, q, qd, tip, p):
        seen.append((t, q, qd, tip, p))
        return np.full(9, 180.0) if len(seen) % 2 else tuple([180.0] * 9)

    path = "t,x,y,z\n0,0,0,1.3\n0.2,0,0,1.3\n"
    r = m.track(path, controller=law, control_rate=50, dt=0.1)
    assert [s[0] for s in seen] == pytest.approx([k * 0.02 for k in range(11)])
    t0, q, qd, tip, p = seen[0]
    assert q.shape == qd.shape == (m.ncoords,) and tip.shape == (3,) and p.shape == (9,)
    # track starts at rest at p_atm: the steady state there, hanging under gravity
    hanging = m.equilibrium(pressures=[m.p_atm] * 9)["q"]
    assert np.allclose(q, hanging, rtol=0, atol=1e-12) and not qd.any() and np.all(p == m.p_atm)
    assert np.allclose(tip, m.tip_of(q))
    assert seen[-1][1] is not seen[-2][1] and not np.array_equal(seen[-1][1], seen[0][1])
    assert np.all(seen[-1][4] == 180.0)  # the chambers at the commands (ideal supply)
    assert np.all(r["rows"][-1, 7:16] == 180.0)
    # commands beyond the range are clamped into it, not refused
    r = m.track(path, controller=lambda *a: [1e4] * 9, dt=0.1)
    assert np.all(r["rows"][-1, 7:16] == m.p_max)


def test_an_exception_in_the_law_propagates(armsim):
    # the law's own exception, with a note of the tick's time; nothing leaked (the law's
    # references as before), the model usable after
    m = armsim.Model()

    class Boom(Exception):
        pass

    def law(t, q, qd, tip, p):
        if t > 0.25:
            raise Boom("at the limit")
        return [200, 200]

    before = sys.getrefcount(law)
    for _ in range(3):
        with pytest.raises(Boom, match="at the limit") as e:
            m.track(PLANAR_PATH, controller=law)
        assert any("t = 0.26 s" in n for n in getattr(e.value, "__notes__", []))
    del e
    assert sys.getrefcount(law) == before
    # KeyboardInterrupt too (a Ctrl-C inside the law stops the run, not the process)
    with pytest.raises(KeyboardInterrupt):
        m.track(PLANAR_PATH, controller=lambda *a: (_ for _ in ()).throw(KeyboardInterrupt()))
    assert m.track(PLANAR_PATH)["final_error_m"] < 1e-3
    m.step(0.01)


def test_a_wrong_return_raises_naming_controller(armsim):
    m = armsim.Model()
    for bad, kind in (([200], ValueError), ([200, 200, 200], ValueError), ([200, float("nan")], ValueError),
                      ([200, float("inf")], ValueError), (np.zeros((2, 2)), ValueError), (None, TypeError),
                      ("200,200", TypeError), ([200, "x"], TypeError), (5.0, TypeError)):
        with pytest.raises(kind) as e:
            m.track(PLANAR_PATH, controller=lambda *a, bad=bad: bad)
        assert "controller" in str(e.value), (bad, str(e.value))
        if isinstance(e.value, armsim.Error):
            assert e.value.field == "controller"
    e = raises(m.track, PLANAR_PATH, controller=lambda *a: [200], field="controller", words="1 given")
    assert "2 finite numbers" in str(e)
    # a law of the wrong arity: Python's TypeError, as raised
    with pytest.raises(TypeError):
        m.track(PLANAR_PATH, controller=lambda t: [200, 200])
    assert m.track(PLANAR_PATH)["ticks"] == 301


def test_track_refusals(armsim):
    # each bad option: armsim.Error naming the keyword and its range, or TypeError; the
    # model usable after each
    m = armsim.Model()
    P = PLANAR_PATH
    raises(m.track, P, control_rate=0, field="control_rate", words="(0, 10000]")
    raises(m.track, P, control_rate=-5, field="control_rate")
    raises(m.track, P, control_rate=1e5, field="control_rate")
    raises(m.track, P, control_rate=float("nan"), field="control_rate")
    raises(m.track, P, sensor_noise=-1e-3, field="sensor_noise", words="[0, 1]")
    raises(m.track, P, sensor_delay=11, field="sensor_delay", words="[0, 10]")
    raises(m.track, P, kp=-1, field="kp")
    raises(m.track, P, ki=float("inf"), field="ki")
    raises(m.track, P, seed=-1, field="seed", words="0..4294967295")
    raises(m.track, P, seed=2**32, field="seed")
    raises(m.track, P, seed=1.5)
    raises(m.track, P, dt=0, field="dt")
    raises(m.track, P, rtol=1, field="rtol")
    raises(m.track, P, controller="pid", field="controller", words="tip, shape")
    raises(m.track, P, controller=42)
    raises(m.track, P, controller=None)
    raises(m.track, P, control_rate="100")
    # malformed paths: the line and column named
    raises(m.track, "t,x,y,z\n0,0,0,0.4\n1,zero,0,0.4\n", field="path", words="line 3, column x")
    raises(m.track, "t,x,y,z\n0,0,0.01,0.4\n1,0,0,0.4\n", field="path", words="column y")
    raises(m.track, "t,x,y,z\n1,0,0,0.4\n0.5,0,0,0.4\n", field="path", words="not after")
    raises(m.track, "a,b\n0,1\n", field="path", words="header")
    raises(m.track, "t,x,y,z\n", field="path", words="no rows")
    raises(m.track, "/nonexistent/path.csv", field="path")
    raises(m.track, np.zeros((3, 5)), field="path", words="(n, 4)")
    raises(m.track, np.zeros(4), field="path")
    raises(m.track, np.zeros((0, 4)), field="path")
    raises(m.track, [[0, 0, 0, 0.4], [1, 0, 0]], field="path")
    raises(m.track, np.array([[0, 0, 0, 0.4], [1, float("nan"), 0, 0.4]]), field="path")
    raises(m.track, np.array([["a", "b", "c", "d"]]))
    raises(m.track, b"t,x,y,z\n")
    raises(m.track, 5)
    raises(m.track, "t,x,y,z\n0,0,0,0.4\x00\n")
    assert m.track(P)["ticks"] == 301
    m.step(0.01)


def test_builtin_loop_releases_the_gil(armsim):
    # the built-in loop runs without the GIL (0.3-1 s of Octarm's circle): a Python loop
    # on another thread keeps going
    from test_model import _blocked
    m = armsim.Model("octarm")
    longest, took = _blocked(lambda: m.track(CIRCLE))
    assert took > 0.05
    assert longest < 0.5 * took, f"the loop stood still {longest:.3f} s of the call's {took:.3f} s"


def test_pressures_cmd_and_the_chambers(armsim):
    # pressures are the chambers', pressures_cmd the commands: equal under the ideal
    # supply, the chambers lagging behind under the valve's and reaching them
    ideal = armsim.Model("octarm")
    valve = armsim.Model("octarm", params={"supply": "valve"})
    p = [300, 101.325, 101.325, 101.325, 250, 101.325, 101.325, 101.325, 200]
    for m in (ideal, valve):
        assert np.all(m.pressures_cmd == m.p_atm) and np.all(m.pressures == m.p_atm)
        m.set_pressures(p)
        assert m.pressures_cmd.tolist() == p
    assert ideal.pressures.tolist() == p
    valve.step(0.01)
    lag = valve.pressures
    assert valve.pressures_cmd.tolist() == p
    assert lag[0] < 300 - 1 and lag[0] > valve.p_atm
    valve.step(5.0)
    assert np.allclose(valve.pressures, p, atol=0.5)
    with pytest.raises(AttributeError):
        valve.pressures_cmd = p  # read-only
    # the valve's loop tracks, its chambers behind its commands
    r = valve.track(CIRCLE, dt=0.5)
    assert r["rms_error_settled_m"] < 10e-3
    assert not np.array_equal(r["rows"][1:, 7:16], r["rows"][1:, 16:])


def test_no_memory_grows_over_tracks(armsim):
    # rows, the law's arrays and its exceptions are given back: 300 more rounds after
    # 100 leave the resident size within 256 KB
    import gc
    m = armsim.Model()
    short = "t,x,y,z\n0,0.03,0,0.44\n0.1,0.03,0,0.44\n"

    def rss_kb():
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * 4

    def boom(t, *a):
        if t > 0.05:
            raise RuntimeError("stop")
        return [200, 200]

    def rounds(k):
        for _ in range(k):
            m.track(short)
            m.track(short, controller=lambda *a: np.array([200.0, 200.0]))
            for law in (boom, lambda *a: [1]):
                try:
                    m.track(short, controller=law)
                except (RuntimeError, ValueError):
                    pass

    rounds(100)
    gc.collect()
    before = rss_kb()
    rounds(300)
    gc.collect()
    assert rss_kb() - before < 256
