"""The reaching task: Env and VecEnv with Gymnasium's API."""
import os
import subprocess
import textwrap

import numpy as np
import pytest

from conftest import BUILD, PYTHON


def test_spaces_and_observation(armsim):
    env = armsim.Env()
    m = env.model
    a, o = env.action_space, env.observation_space
    assert a.shape == (2,) and a.dtype == np.float64
    assert np.all(a.low == m.p_min) and np.all(a.high == m.p_max)
    assert o.shape == (2 * m.ncoords + 4,) and np.all(np.isinf(o.low))
    obs, info = env.reset(seed=3)
    assert obs.shape == o.shape and obs.dtype == np.float64
    # q, qd, tip (x, z), target (x, z)
    q, qd = m.state
    assert np.array_equal(obs[:6], q) and np.array_equal(obs[6:12], qd)
    assert obs[12] == m.tip[0] and obs[13] == m.tip[2]
    assert np.array_equal(obs[14:], info["target"])
    assert env.observation_names[12:] == ["tip_x", "tip_z", "target_x", "target_z"]
    assert info["distance"] == pytest.approx(np.hypot(*(obs[12:14] - obs[14:16])))
    s = a.sample()
    assert s.shape == (2,) and a.contains(s)


def test_random_target_is_reachable(armsim):
    # the target is a steady state's tip: the inverse statics reach it (to 1 mm)
    env = armsim.Env()
    _, info = env.reset(seed=11)
    x, z = info["target"]
    inv = env.model.inverse(tip=[x, 0.0, z])
    assert np.hypot(inv["tip"][0] - x, inv["tip"][-1] - z) < 1e-3


def test_step_reward_and_the_end_of_an_episode(armsim):
    env = armsim.Env(max_episode_steps=5)
    env.reset(seed=0)
    for k in range(1, 6):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert reward == -info["distance"] and reward <= 0
        tip, target = obs[12:14], obs[14:16]
        assert info["distance"] == pytest.approx(np.hypot(*(tip - target)), abs=1e-15)
        assert truncated == (k == 5)
    # a fixed target at the steady state's tip of some pressures: holding them ends there
    m = armsim.Model()
    tip = m.equilibrium(p1=300, p2=150)["tip"]
    env = armsim.Env(target=tip, tolerance=1e-3, max_episode_steps=400)
    env.reset()
    for k in range(400):
        _, reward, terminated, truncated, _ = env.step([300, 150])
        if terminated:
            break
    assert terminated and -reward < 1e-3 and not truncated


def test_random_policy_1000_steps(armsim):
    for arm in ("planar", "octarm"):
        env = armsim.Env(arm)
        env.action_space.seed(5)
        obs, _ = env.reset(seed=5)
        episodes = 0
        for _ in range(1000):
            obs, r, term, trunc, _ = env.step(env.action_space.sample())
            assert np.all(np.isfinite(obs)) and np.isfinite(r)
            if term or trunc:
                obs, _ = env.reset()
                episodes += 1
        assert episodes >= 4  # 200 steps an episode


def _run(env, seed, steps=300):
    env.action_space.seed(seed)
    obs, info = env.reset(seed=seed)
    out = [obs]
    for _ in range(steps):
        obs, r, term, trunc, _ = env.step(env.action_space.sample())
        out.append(obs)
        if term or trunc:
            obs, _ = env.reset()
            out.append(obs)
    return np.array(out)


def test_seeded_runs_are_identical(armsim):
    a = _run(armsim.Env(), 42)
    b = _run(armsim.Env(), 42)
    c = _run(armsim.Env(), 43)
    assert np.array_equal(a, b)  # bit for bit
    assert not np.array_equal(a, c)


def test_a_refused_reset_changes_nothing(armsim):
    # a bad target refused before anything moves: the run, its steps, its generator
    env = armsim.Env("planar")
    env.reset(seed=3)
    for _ in range(5):
        env.step([300.0, 150.0])
    t, q, target = env.model.t, env.model.state[0].copy(), env.target
    draw = env.np_random.bit_generator.state
    for bad in ([np.nan, 0.3], [0.1, 0.2, 0.3, 0.4], "far"):
        with pytest.raises((ValueError, TypeError)):
            env.reset(seed=9, options={"target": bad})
    assert env.model.t == t and np.array_equal(env.model.state[0], q) and np.array_equal(env.target, target)
    assert env.np_random.bit_generator.state == draw
    obs, reward, *_ = env.step([300.0, 150.0])  # and it goes on
    assert env.model.t > t


def test_vecenv_runs_as_its_envs(armsim):
    # environment i of VecEnv(n).reset(seed=s) is Env().reset(seed=s + i): the same
    # targets, and under the same actions the same observations bit for bit (the same
    # C step on another thread), auto-reset included
    n, steps = 3, 12
    v = armsim.VecEnv(n, max_episode_steps=5, threads=2)
    envs = [armsim.Env(max_episode_steps=5) for _ in range(n)]
    obs, info = v.reset(seed=100)
    for i, e in enumerate(envs):
        o, inf = e.reset(seed=100 + i)
        assert np.array_equal(obs[i], o)
    rng = np.random.default_rng(0)
    for k in range(steps):
        acts = rng.uniform(101.325, 448.15, size=(n, 2))
        obs, rew, term, trunc, infos = v.step(acts)
        assert obs.shape == (n, v.single_observation_space.shape[0]) and rew.shape == (n,)
        for i, e in enumerate(envs):
            o, r, t, tr, _ = e.step(acts[i])
            assert r == rew[i] and t == term[i] and tr == trunc[i]
            if t or tr:
                assert infos["_final_observation"][i] and np.array_equal(infos["final_observation"][i], o)
                o, _ = e.reset()
            assert np.array_equal(obs[i], o), (k, i)
    assert trunc.dtype == np.bool_


def test_vecenv_octarm_spaces(armsim):
    v = armsim.VecEnv(4, arm="octarm")
    obs, _ = v.reset(seed=1)
    assert v.num_envs == 4 and v.single_action_space.shape == (9,) and v.action_space.shape == (4, 9)
    assert obs.shape == (4, 2 * 27 + 6)
    obs2, r, term, trunc, _ = v.step(np.full((4, 9), 250.0))
    assert obs2.shape == obs.shape and np.all(r < 0)


def test_render_returns_the_frame(armsim):
    env = armsim.Env()
    env.reset(seed=0)
    env.step([300, 120])
    frame = env.render()
    assert frame.shape == (480, 640, 3) and frame.dtype == np.uint8 and frame.std() > 0


def test_gymnasium_when_importable(tmp_path):
    # with a gymnasium importable, Env subclasses gymnasium.Env and its spaces are
    # gymnasium.spaces.Box (a stand-in package here: gymnasium is no Debian 12 package)
    pkg = tmp_path / "gymnasium"
    (pkg / "spaces").mkdir(parents=True)
    (pkg / "__init__.py").write_text("class Env:\n    pass\n")
    (pkg / "spaces" / "__init__.py").write_text(textwrap.dedent("""
        import numpy as np
        class Box:
            def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
                self.low, self.high, self.shape, self.dtype = low, high, shape, dtype
                self.rng = np.random.default_rng(seed)
            def sample(self):
                return self.rng.uniform(self.low, self.high, self.shape)
    """))
    code = textwrap.dedent("""
        import gymnasium, gymnasium.spaces, armsim
        env = armsim.Env()
        assert isinstance(env, gymnasium.Env), type(env).__mro__
        assert isinstance(env.action_space, gymnasium.spaces.Box)
        obs, info = env.reset(seed=1)
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        print("ok")
    """)
    env = dict(os.environ, PYTHONPATH=f"{tmp_path}{os.pathsep}{BUILD}/python")
    r = subprocess.run([PYTHON, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stderr
