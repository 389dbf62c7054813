"""The bindings against the CLI: the same steady states (exactly), trajectories (to the
CSV's 12 printed digits), frames (pixel for pixel), modes and inverse documents."""
import os

import numpy as np
import pytest

from conftest import ARMSIM, cli, cli_json, read_png

P9 = [300, 101.325, 101.325, 101.325, 250, 101.325, 101.325, 101.325, 200]

EQUILIBRIA = [
    ("planar", None, [206.841, 103.421]),
    ("planar", None, [344.735, 137.894]),
    ("planar", None, [101.325, 448.15]),
    ("planar", 10, [250, 150]),
    ("section", None, [300, 200, 101.325]),
    ("section", None, [350, 101.325, 448.15]),
    ("octarm", None, P9),
    ("octarm", None, [101.325, 400, 101.325, 200, 200, 200, 448.15, 101.325, 101.325]),
]


def _pressure_args(p):
    return ["--p1", p[0], "--p2", p[1]] if len(p) == 2 else ["--pressures", ",".join(map(str, p))]


def _model_args(arm, modules):
    return ["--arm", arm] + (["--modules", modules] if modules else [])


@pytest.mark.parametrize("arm,modules,p", EQUILIBRIA)
def test_equilibrium_equals_cli_json(armsim, arm, modules, p):
    # exact: both are armsim_equilibrium_json's numbers, printed and read back by JSON
    want = cli_json("equilibrium", *_model_args(arm, modules), *_pressure_args(p), "--format", "json")
    m = armsim.Model(arm=arm, modules=modules)
    got = m.equilibrium(pressures=p) if len(p) != 2 else m.equilibrium(p1=p[0], p2=p[1])
    assert isinstance(got["q"], np.ndarray) and got["q"].dtype == np.float64
    got["q"] = got["q"].tolist()
    assert got == want


def test_equilibrium_of_a_world_equals_cli(armsim):
    # a shipped world by name, at its own pressures (the CLI's --world FILE without pressures)
    want = cli_json("equilibrium", "--world", "data/worlds/wall_octarm.json", "--format", "json")
    got = armsim.Model(scene="wall_octarm").equilibrium()
    got["q"] = got["q"].tolist()
    assert got == want


def _csv(text):
    lines = text.strip().split("\n")
    return lines[0].split(","), [line.split(",") for line in lines[1:]]


def _formatted(run, columns):
    n = len(run[columns[0]])
    return [["%.12g" % run[c][i] for c in columns] for i in range(n)]


SIMULATIONS = [
    ("planar", None, [206.841, 103.421], 2.0, 0.05, []),
    ("planar", None, [101.325, 101.325], 0.5, 0.01, ["--q0", "0.14,0.13,0.12,0.1,-0.2,0.3"]),
    ("section", None, [350, 200, 101.325], 1.0, 0.01, ["--rtol", "1e-8"]),
    ("octarm", None, P9, 1.0, 0.02, []),
]


@pytest.mark.parametrize("arm,modules,p,t_end,dt,extra", SIMULATIONS)
def test_simulate_equals_cli_csv(armsim, arm, modules, p, t_end, dt, extra):
    # to the CSV's 12 significant digits: each value formatted as the CLI prints it
    # ('%.12g', the same characters as printf's) must be the CLI's text exactly
    _, out, _ = cli("simulate", *_model_args(arm, modules), *_pressure_args(p), "--t-end", t_end, "--dt", dt, *extra)
    header, rows = _csv(out)
    m = armsim.Model(arm=arm, modules=modules)
    kw = {}
    if "--q0" in extra:
        kw["q0"] = [float(x) for x in extra[extra.index("--q0") + 1].split(",")]
    if "--rtol" in extra:
        kw["rtol"] = float(extra[extra.index("--rtol") + 1])
    run = m.simulate(pressures=p, t_end=t_end, dt=dt, **kw)
    assert list(run) == header == list(m.columns)
    assert all(isinstance(v, np.ndarray) and v.shape == (len(rows),) for v in run.values())
    assert _formatted(run, header) == rows


def test_schedule_forms_equal_cli(armsim, tmp_path):
    path = "tests/reference/schedule_planar.csv"
    _, out, _ = cli("simulate", "--schedule", path, "--t-end", 1.5, "--dt", 0.05)
    header, rows = _csv(out)
    m = armsim.Model()
    with open(path) as f:
        text = f.read()
    data_rows = [[float(x) for x in line.split(",")] for line in text.split("\n")
                 if line.strip() and not line.startswith("#") and not line[0].isalpha()]
    forms = {
        "path": path,
        "text": text,
        "rows": data_rows,
        "rows with names": [["t", "p1", "p2"]] + data_rows,
        "columns": {"t": [r[0] for r in data_rows], "p1": [r[1] for r in data_rows], "p2": [r[2] for r in data_rows]},
        "array": np.array(data_rows),
    }
    for name, sched in forms.items():
        run = m.simulate(schedule=sched, t_end=1.5, dt=0.05)
        assert _formatted(run, header) == rows, name


def test_simulate_with_loads_equals_cli(armsim):
    _, out, _ = cli("simulate", "--p1", 250, "--p2", 150, "--tip-force", "0.5,0,0", "--t-end", 1, "--dt", 0.05)
    header, rows = _csv(out)
    run = armsim.Model().simulate(p1=250, p2=150, t_end=1, dt=0.05, loads=[{"module": "tip", "force": [0.5, 0, 0]}])
    assert _formatted(run, header) == rows


def test_simulate_octarm_schedule_equals_cli(armsim):
    path = "tests/reference/schedule_octarm.csv"
    _, out, _ = cli("simulate", "--arm", "octarm", "--schedule", path, "--t-end", 1, "--dt", 0.05)
    header, rows = _csv(out)
    run = armsim.Model("octarm").simulate(schedule=path, t_end=1, dt=0.05)
    assert _formatted(run, header) == rows


def test_simulate_columns_are_views_of_one_table(armsim):
    # no copies: every column a strided view of the one table armsim_simulate made
    run = armsim.Model().simulate(p1=300, p2=150, t_end=0.2, dt=0.01)
    cols = list(run.values())
    table = cols[0].base
    assert isinstance(table, np.ndarray) and table.shape == (len(cols[0]), len(cols))
    assert all(c.base is table and not c.flags.owndata for c in cols)
    assert cols[1].strides[0] == 8 * len(cols)
    # the table itself owns no NumPy memory: it is the C library's buffer, freed with it
    assert not table.flags.owndata and table.base is not None


FRAMES = [
    ("planar", [344.735, 137.894], {}, []),
    ("section", [350, 200, 101.325], {"width": 320, "height": 240}, ["--width", 320, "--height", 240]),
    ("octarm", P9, {"labels": False, "camera": (35, 20, 1.6)}, ["--no-labels", "--camera", "35,20,1.6"]),
]


@pytest.mark.parametrize("arm,p,kw,args", FRAMES)
def test_render_equals_cli_png(armsim, tmp_path, arm, p, kw, args):
    out = tmp_path / "frame.png"
    cli("render", "--arm", arm, *_pressure_args(p), *args, "--out", out)
    w, h, rgb = read_png(out)
    m = armsim.Model(arm)
    m.set_pressures(p)
    img = m.render(**kw)
    assert img.dtype == np.uint8 and img.shape == (h, w, 3)
    assert img.tobytes() == rgb, f"{int((np.frombuffer(rgb, np.uint8).reshape(h, w, 3) != img).any(axis=2).sum())} pixels differ"


def test_render_a_world_equals_cli_png(armsim, tmp_path):
    out = tmp_path / "wall.png"
    cli("render", "--world", "data/worlds/wall_planar.json", "--p1", 300, "--p2", 101.325, "--out", out)
    w, h, rgb = read_png(out)
    img = armsim.Model(scene="data/worlds/wall_planar.json").render(pressures=[300, 101.325])
    assert img.shape == (h, w, 3) and img.tobytes() == rgb


def test_modes_equal_cli(armsim):
    want = cli_json("modes", "--arm", "section", "--pressures", "300,200,101.325", "--format", "json")
    assert armsim.Model("section").modes(pressures=[300, 200, 101.325]) == want


def test_inverse_equals_cli(armsim):
    cases = [
        (["--s", 0.45, "--theta", 30], "planar", dict(s=0.45, theta=30)),
        (["--s", 0.42, "--kappa", 0.5], "planar", dict(s=0.42, kappa=0.5)),
        (["--arm", "section", "--s", 0.45, "--kappa", 1, "--phi", 30], "section", dict(s=0.45, kappa=1, phi=30)),
        (["--arm", "octarm", "--tip", "0.02,0.01,1.33"], "octarm", dict(tip=[0.02, 0.01, 1.33])),
    ]
    for args, arm, kw in cases:
        want = cli_json("inverse", *args, "--format", "json")
        got = armsim.Model(arm).inverse(**kw)
        if "q" in got:
            got["q"] = got["q"].tolist()
        assert got == want, args


def test_params_equal_cli(armsim):
    want = cli_json("params", "--arm", "octarm", "--modules", 4, "--set", "p_max=400")
    m = armsim.Model("octarm", modules=4, params={"p_max": 400})
    assert m.params == want


def test_inverse_out_of_reach_raises_as_the_cli_says(armsim):
    rc, _, err = cli("inverse", "--arm", "octarm", "--tip", "0.02,0.01,1.25", check=False)
    assert rc == 2
    with pytest.raises(armsim.Error) as e:
        armsim.Model("octarm").inverse(tip=[0.02, 0.01, 1.25])
    assert str(e.value) in err  # the CLI's line is "armsim inverse: " + the same message


def test_render_of_a_state_at_a_time_equals_cli_png(armsim, tmp_path):
    # `render --t 0.5`: the state of the step response at 0.5 s, drawn; the bindings step
    # there and draw that state. Without labels: the label's t has no argument in
    # armsim_render (it draws the steady state's text), so the text would differ
    out = tmp_path / "t.png"
    cli("render", "--p1", 300, "--p2", 150, "--t", 0.5, "--no-labels", "--out", out)
    w, h, rgb = read_png(out)
    m = armsim.Model()
    m.set_pressures(p1=300, p2=150)
    m.step(0.5)
    assert m.render(q=m.state[0], labels=False).tobytes() == rgb


def test_render_now_equals_cli_png_with_its_time(armsim, tmp_path):
    # the run drawn as it is (render_now, Env.render): `render --t`'s frame, its labels
    # and time too; in a world, the ball where the run has put it
    for args, kw in [(("--p1", 300, "--p2", 150), {}),
                     (("--world", "data/worlds/ball_planar.json"), {"scene": "data/worlds/ball_planar.json"})]:
        out = tmp_path / "now.png"
        cli("render", *args, "--t", 0.6, "--out", out)
        w, h, rgb = read_png(out)
        m = armsim.Model(**kw)
        if not kw:
            m.set_pressures(p1=300, p2=150)
        m.step(0.6)
        img = m.render_now()
        assert img.shape == (h, w, 3) and img.tobytes() == rgb, args


def test_simulate_in_a_world_equals_cli_csv(armsim):
    # the planar arm striking a free ball: contact and object columns, the world's pressures
    _, out, _ = cli("simulate", "--world", "data/worlds/ball_planar.json", "--t-end", 0.6, "--dt", 0.1)
    header, rows = _csv(out)
    run = armsim.Model(scene="ball_planar").simulate(t_end=0.6, dt=0.1)
    assert "object_1_x" in header and list(run) == header
    assert _formatted(run, header) == rows
