"""Bad input anywhere raises ValueError (armsim.Error, naming the field and its range as
the CLI words it) or TypeError for the wrong type, and never crashes the interpreter.
The fuzzers' own seeds (tests/fuzz/*/) go through the same doors."""
import glob
import json
import math
import os
import subprocess

import numpy as np
import pytest

from conftest import PYTHON, ROOT

NAN, INF = float("nan"), float("inf")


def raises(fn, *args, field=None, words=None, **kw):
    """fn(*args, **kw) must refuse: armsim.Error (a ValueError) with field and words in its
    message, or TypeError; returns the exception"""
    import armsim
    with pytest.raises((ValueError, TypeError)) as e:
        fn(*args, **kw)
    if isinstance(e.value, armsim.Error):
        assert str(e.value), "a refusal says why"
        if field is not None:
            assert field in str(e.value), f"{field!r} not named in {str(e.value)!r}"
    if words is not None:
        assert words in str(e.value), f"{words!r} not in {str(e.value)!r}"
    return e.value


def test_error_is_a_value_error_with_the_field(armsim):
    assert issubclass(armsim.Error, ValueError)
    e = raises(armsim.Model().equilibrium, p1=500, p2=120)
    assert isinstance(e, armsim.Error) and e.field == "p1"
    # the CLI's own words for the same refusal
    from conftest import cli
    rc, _, err = cli("equilibrium", "--p1", 500, "--p2", 120, check=False)
    assert rc == 2 and str(e) in err


def test_model_refusals(armsim):
    M = armsim.Model
    raises(M, arm="bogus", field="arm")
    raises(M, arm=3)
    raises(M, arm=b"planar")
    raises(M, arm="plan\x00ar")
    raises(M, arm="\udcff")  # a lone surrogate: no UTF-8 for it
    raises(M, preset="nope", field="preset")
    raises(M, modules=0, field="modules")
    raises(M, modules=201, field="modules")
    raises(M, modules=10**30, field="modules")
    raises(M, modules=-(10**30), field="modules")
    raises(M, modules=3.5)
    raises(M, modules="3")
    raises(M, modules=True)
    raises(M, "octarm", sections=9, field="sections")
    raises(M, gravity="off")
    raises(M, params=[1, 2])
    raises(M, params={"modules": "x"}, field="modules")
    raises(M, params={"stiffness": {"k0": NAN}}, field="params")
    raises(M, params={"stiffness": {"k0": INF}}, field="params")
    raises(M, params={"bogus_key": 1}, field="bogus_key")
    raises(M, params={"modules": object()})
    deep = {}
    for _ in range(100000):
        deep = {"a": deep}
    raises(M, params=deep, field="params")
    raises(M, params="/nonexistent/params.json", field="params")
    raises(M, scene="no_such_world", field="world")
    raises(M, scene="../../etc/passwd", field="world")
    raises(M, scene="x" * 100000, field="world")
    raises(M, scene="wall\x00octarm")
    raises(M, scene=42)


def test_pressure_refusals(armsim):
    m = armsim.Model()
    for bad in ([500, 120], [50, 120], [NAN, 120], [INF, 120], [-INF, 120]):
        raises(m.equilibrium, pressures=bad, field="p")
    raises(m.equilibrium, pressures=[200], words="2 finite numbers")
    raises(m.equilibrium, pressures=[200, 100, 100], words="2 finite numbers")
    raises(m.equilibrium, pressures=[[200, 100]])
    raises(m.equilibrium, pressures=np.zeros((2, 2)))
    raises(m.equilibrium, pressures=["200", "100"])
    raises(m.equilibrium, pressures=[None, 100])
    raises(m.equilibrium, pressures=[True, 100])
    raises(m.equilibrium, pressures=[200j, 100])
    raises(m.equilibrium, pressures="200,100")
    raises(m.equilibrium, pressures=200)
    raises(m.equilibrium, pressures=np.array(["a", "b"]))
    raises(m.equilibrium, pressures=[10**400, 100], field="pressures")
    raises(m.equilibrium, pressures={"p1": 200}, field="p2")
    raises(m.equilibrium, pressures={"p1": 200, "p2": 100, "p3": 1}, field="pressures")
    raises(m.equilibrium, p1=200, field="p2")
    raises(m.equilibrium, p1=200, p2=100, pressures=[200, 100])
    raises(armsim.Model("octarm").equilibrium, p1=200, p2=100, field="p1")
    raises(m.set_pressures, [200, NAN])
    raises(m.set_pressures, [449, 200], field="p1")
    raises(m.modes, pressures=[200, 1e9], field="p2")
    # a refusal changes nothing
    m.set_pressures([200, 150])
    raises(m.set_pressures, [200, 1e9])
    assert m.pressures.tolist() == [200, 150]


def test_simulate_refusals(armsim):
    m = armsim.Model()
    s = m.simulate
    raises(s, p1=200, p2=150, t_end=-1, field="t_end")
    raises(s, p1=200, p2=150, t_end=0, field="t_end")
    raises(s, p1=200, p2=150, t_end=NAN, field="t_end")
    raises(s, p1=200, p2=150, t_end=1e7, field="t_end")
    raises(s, p1=200, p2=150, dt=0, field="dt")
    raises(s, p1=200, p2=150, dt=-0.1, field="dt")
    raises(s, p1=200, p2=150, dt="0.1")
    raises(s, p1=200, p2=150, t_end=1e6, dt=1e-6, field="dt")  # 1e12 rows: refused before memory is asked
    raises(s, p1=200, p2=150, rtol=0, field="rtol")
    raises(s, p1=200, p2=150, rtol=1, field="rtol")
    raises(s, p1=200, p2=150, atol=-1, field="atol")
    raises(s, p1=200, p2=150, q0=[0.1] * 5, field="q0")
    raises(s, p1=200, p2=150, q0=[-0.1, 0.1, 0.1, 0, 0, 0], field="q")
    raises(s, p1=200, p2=150, qd0=[NAN] * 6, field="qd0")
    raises(s, p1=200, p2=150, loads=[{"module": 99, "force": [1, 0, 0]}], field="module")
    raises(s, p1=200, p2=150, loads=[{"module": "tip", "force": [0, 1, 0]}])  # y on the planar arm
    raises(s, p1=200, p2=150, loads=[{"module": "tip", "force": [NAN, 0, 0]}], field="loads")
    raises(s, p1=200, p2=150, loads=[{"module": "tip", "force": np.array([1e9, 0, 0])}])
    raises(s, p1=200, p2=150, loads="tip")
    raises(s, p1=200, p2=150, loads=[object()])
    raises(s, schedule="0,900,100\n", field="p1")
    raises(s, schedule=[[0, 200, 100], [0, 300, 100]])
    raises(s, schedule=[[0, NAN, 100]], field="schedule")
    raises(s, schedule=[["0", 200, 100], [1, 2, 3]])
    raises(s, schedule={"t": [0, 1], "p1": [200]}, field="schedule")
    raises(s, schedule={"t,p1": [0]}, field="schedule")
    raises(s, schedule="/nonexistent.csv", field="schedule")
    raises(s, schedule=42)
    raises(s, schedule=b"0,200,100\n")
    raises(s, schedule="0,200,100\n\x00")


def test_render_refusals(armsim):
    m = armsim.Model()
    raises(m.render, width=10, field="width")
    raises(m.render, height=5000, field="height")
    raises(m.render, width=10**12, field="width")
    raises(m.render, width=64.5)
    raises(m.render, camera=(30, 20), field="camera")
    raises(m.render, camera=(30, 100, 1), field="camera")
    raises(m.render, camera=(30, 20, 1000), field="camera")
    raises(m.render, camera=(NAN, 20, 1), field="camera")
    raises(m.render, q=[0.1] * 5, field="q")
    raises(m.render, q=[NAN] * 6, field="q")
    raises(m.render, labels="yes")
    raises(m.render, pressures=[1e6, 100], field="p1")


def test_inverse_and_state_refusals(armsim):
    m = armsim.Model()
    raises(m.inverse, field="target")
    raises(m.inverse, tip=[0, 0], field="tip")
    raises(m.inverse, tip=[NAN, 0, 0.4], field="tip")
    raises(m.inverse, s=0.45, theta=NAN, field="theta")
    raises(m.inverse, s=0.45, kappa=1, section=0, field="section")
    raises(m.inverse, s=0.45, kappa=1, section=10**20, field="section")
    raises(m.inverse, s=5, theta=30)  # out of reach
    raises(m.step, 0, field="dt")
    raises(m.step, -1, field="dt")
    raises(m.step, NAN, field="dt")
    raises(m.step, "0.1")
    raises(setattr, m, "state", ([0.1] * 6,))
    raises(setattr, m, "state", ([0.1] * 7, None))
    raises(setattr, m, "state", ([0.0] * 6, None), field="q")
    raises(m.set_loads, [{"module": "tip", "force": [0, 0, 1e9]}])
    raises(m.set_obstacles, [{"type": "sphere"}])
    raises(m.set_obstacles, {"obstacles": "x"})
    raises(m.set_tolerances, 0, 1e-9, field="rtol")
    assert m.t == 0.0  # nothing above stepped it


def test_env_refusals(armsim):
    raises(armsim.Env, dt=0, field="dt")
    raises(armsim.Env, dt=NAN, field="dt")
    raises(armsim.Env, max_episode_steps=0, field="max_episode_steps")
    raises(armsim.Env, tolerance=-1, field="tolerance")
    raises(armsim.Env, target=[0, 0.1, 0.4], field="target")  # y on the planar arm
    raises(armsim.Env, target=[0, 0.4, 1, 2], field="target")
    raises(armsim.Env, bogus=1)
    raises(armsim.Env, render_mode="human", field="render_mode")
    env = armsim.Env()
    env.reset(seed=0)
    raises(env.step, [200], field="action")
    raises(env.step, [NAN, 200], field="action")
    raises(env.step, ["a", 200])
    raises(env.step, None)
    env.step([1e9, -1e9])  # out of range is clipped, not refused (the action space's bounds)
    raises(armsim.VecEnv, 0, field="n")
    raises(armsim.VecEnv, 2, threads=-1, field="threads")
    v = armsim.VecEnv(2)
    with pytest.raises(RuntimeError):
        v.step(np.zeros((2, 2)))  # before reset
    v.reset(seed=0)
    raises(v.step, np.zeros((3, 2)), field="actions")
    raises(v.step, np.full((2, 2), NAN), field="actions")
    raises(v.step, np.zeros(4), field="actions")
    raises(v.reset, seed=[1, 2, 3], field="seed")


# --- the fuzzers' seeds --------------------------------------------------------------

def _seeds(target):
    files = sorted(glob.glob(os.path.join(ROOT, "tests", "fuzz", target, "*")))
    assert files, f"no seeds in tests/fuzz/{target}"
    for f in files:
        with open(f, "rb") as fh:
            yield os.path.basename(f), fh.read().decode("utf-8", "replace")


def _refused_or_fine(fn, *args, **kw):
    """it either works or refuses with a message (and, for armsim.Error, a field: the
    fuzzers ask it of every refusal but the schedule's, whose lines are their field)"""
    import armsim
    try:
        fn(*args, **kw)
    except armsim.Error as e:
        assert str(e) and e.field, f"a refusal names its field: {e!r} field={e.field!r}"
    except (ValueError, TypeError) as e:
        assert str(e)


def test_fuzz_params_json_seeds(armsim):
    from armsim import _armsim
    for name, text in _seeds("params_json"):
        # the fuzzer's way: the text laid over a preset, then a model made
        p = _armsim.Params("consistent")
        try:
            p.apply_json(text)
            _armsim.Model(p)
        except armsim.Error as e:
            assert str(e) and e.field, name
        # the Python way: the document as a dict, when it is JSON
        try:
            doc = json.loads(text)
        except ValueError:
            continue
        _refused_or_fine(armsim.Model, params=doc) if isinstance(doc, dict) else raises(armsim.Model, params=doc)


def test_fuzz_set_seeds(armsim):
    from armsim import _armsim
    for name, text in _seeds("set"):
        key, sep, value = text.strip("\n").partition("=")
        if not sep:
            continue
        p = _armsim.Params("paper")
        try:
            p.set(key, value)
            _armsim.Model(p)
        except armsim.Error as e:
            assert str(e) and e.field, f"{name}: {e!r}"
        # and as a document key when the key is one: {"key": value} through params=
        if key and "." not in key and "[" not in key:
            try:
                v = json.loads(value)
            except ValueError:
                v = value
            _refused_or_fine(armsim.Model, preset="paper", params={key: v})


def test_fuzz_schedule_seeds(armsim):
    m = armsim.Model()
    for name, text in _seeds("schedule"):
        _refused_or_fine(m.simulate, schedule=text + ("\n" if "\n" not in text else ""), t_end=2.0, dt=0.1)


def test_fuzz_pressures_seeds(armsim):
    m = armsim.Model()
    env = armsim.Env()
    env.reset(seed=0)
    for name, text in _seeds("pressures"):
        try:
            doc = json.loads(text)  # 1e999 reads as inf, a duplicate key as its last value
        except ValueError:
            continue
        _refused_or_fine(m.equilibrium, pressures=doc)
        _refused_or_fine(m.set_pressures, doc)
        if isinstance(doc, list):
            _refused_or_fine(env.step, doc)


def test_hostile_values_in_a_fresh_interpreter():
    # the worst of the above once more in a process of its own: a crash there (a signal)
    # shows as a negative exit code instead of taking this suite down unseen
    code = r"""
import math, numpy as np, armsim
from armsim import _armsim
m = armsim.Model("octarm")
bad = ["x", [], [1e308] * 9, [math.nan] * 9, np.zeros(9, dtype=np.complex128), np.zeros((9, 1)),
       np.zeros(9)[::2], np.zeros(18)[::2], [[1]] * 9, 10**1000, object()]
n = 0
for b in bad:
    for f in (m.equilibrium, m.set_pressures, m.modes):
        try:
            f(b)
        except (ValueError, TypeError, OverflowError):
            n += 1
for obj in (_armsim.Data, _armsim.Model, _armsim.Batch, _armsim.Renderer().render):
    try:
        obj(None)
    except (ValueError, TypeError):
        n += 1
try:
    _armsim.Batch([])
except (ValueError, TypeError):
    n += 1
d = _armsim.Data(m._c)
try:
    _armsim.Batch([d, d])
except (ValueError, TypeError):
    n += 1
print("refused", n, "of", 3 * len(bad) + 6)
"""
    r = subprocess.run([PYTHON, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    words = r.stdout.split()
    assert words[0] == "refused" and words[1] == words[3], r.stdout + r.stderr
