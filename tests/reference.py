#!/usr/bin/env python3
"""Today's outputs, held: every case below ran on the model as it stood before the
one-chain rewrite (commit 5d94605) and its output is stored in tests/reference/today.json.
`make test` runs each case again and compares.

  static  equilibria, validation, parameters, inverse statics, sweeps: every number
          within 1e-9 of its own size (the derived bending dampers: DAMPERS_TOL below) (KINSOL stops at a residual
          of 1e-11 N, 1e-13 of the springs' forces, so a rounding change in the model moves
          a steady state by far less)
  modes   eigenvalues by central differences of the dynamics; see MODES_TOL below
  traj    trajectories at rtol 1e-10: every value within 1e-7 of its column's largest (a
          rounding change moves an adaptive integrator's path by about its tolerance)

The text around the numbers (column names, units, words) must be the same exactly; a
JSON document must have every key it had (new keys may join, in any order). Keys that
report the solver's own work, not the model (iterations, continuation steps, the
residual), are compared only for being there.

Usage: tests/reference.py [--capture] [--only SUBSTRING] ARMSIM
"""
import json
import math
import os
import re
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
STORE = os.path.join(HERE, "reference", "today.json")
SCHEDULE = os.path.join(HERE, "reference", "schedule_planar.csv")
SCHEDULE_OCTARM = os.path.join(HERE, "reference", "schedule_octarm.csv")

STATIC_TOL = 1e-9
TRAJ_TOL = 1e-7
# The modes come from central differences of qdd with a step of 1e-6 of each
# coordinate (1e-8 rad for a bend near 0): a change in the last bit of qdd moves an
# entry of the linearization by eps |qdd| / h, and the slow modes' eigenvalues by up to
# ~1e-8 of themselves. Held to 1e-9 of the largest eigenvalue's size plus 1e-7 of each.
MODES_TOL_REL = 1e-7
MODES_TOL_SCALE = 1e-9
SOLVER_KEYS = {"iterations", "continuation_steps", "residual"}
# The bending dampers' derived default is where the followed bend pair meets its partner
# (a double eigenvalue) or where the slowest bend decays fastest (a kink): two
# backward-stable eigenvalue solvers (GSL's QR, LAPACK's dgeev for the large arms) put
# it 5e-11 (N = 30), 6e-9 (N = 100, Octarm 3 x 20) and 5e-7 (N = 200) of itself apart.
# Held to 1e-6; the trajectories they damp are held as above.
DAMPERS_TOL = 1e-6
# The inverse statics stop where the least squares' steps fall below their tolerance
# (GSL's xtol 1e-8 on the pressures' transformed coordinates): a rounding change moves the
# answer within it, ~1e-7 of each pressure measured; held to 1e-6
INVERSE_TOL = 1e-6

P_EQ = "--p1 206.841 --p2 103.421"
OCT9 = "--pressures 300,101.325,101.325,101.325,250,101.325,101.325,101.325,200"


def cases():
    out = []

    def add(name, kind, args):
        out.append((name, kind, args))

    for preset in ("consistent", "paper"):
        for kin in ("paper", "arc"):
            for act in ("paper", "work"):
                for rot in ("paper", "abs"):
                    tag = f"{preset}-k{kin}-a{act}-r{rot}"
                    sw = f"--preset {preset} --set kinematics={kin} --set actuation={act} --set rotation={rot}"
                    add(f"params {tag}", "static", f"params {sw}")
                    add(f"equilibrium {tag}", "static", f"equilibrium {sw} {P_EQ}")
                    add(f"equilibrium big {tag}", "static", f"equilibrium {sw} --p1 448.15 --p2 101.325 --gravity off")
                    add(f"validate {tag}", "static", f"validate {sw} --format json")
                    add(f"modes {tag}", "modes", f"modes {sw} {P_EQ} --format json")
                    add(f"simulate {tag}", "traj",
                        f"simulate {sw} --p1 300 --p2 150 --t-end 1 --dt 0.05 --rtol 1e-10 --atol 1e-12")
    for n in (1, 2, 7, 30, 100):
        add(f"equilibrium N={n}", "static", f"equilibrium --modules {n} {P_EQ}")
        add(f"params N={n}", "static", f"params --modules {n}")
    for n in (1, 7, 20):
        add(f"simulate N={n}", "traj", f"simulate --modules {n} --p1 350 --p2 120 --t-end 0.6 --dt 0.03 --rtol 1e-10 --atol 1e-12")
        add(f"modes N={n}", "modes", f"modes --modules {n} {P_EQ} --format json")
    add("simulate schedule", "traj",
        f"simulate --schedule {SCHEDULE} --t-end 1.5 --dt 0.05 --rtol 1e-10 --atol 1e-12")
    add("simulate q0 qd0", "traj",
        "simulate --p1 101.325 --p2 101.325 --q0 0.14,0.13,0.12,0.1,-0.2,0.3 --qd0 0,0.1,0,1,0,-1 "
        "--t-end 0.5 --dt 0.025 --rtol 1e-10 --atol 1e-12")
    add("simulate json", "traj", "simulate --p1 250 --p2 120 --t-end 0.3 --dt 0.05 --rtol 1e-10 --atol 1e-12 --format json")
    add("simulate no bending dampers", "traj",
        "simulate --set bending_damping_ratio=0 --p1 300 --p2 101.325 --t-end 1 --dt 0.05 --rtol 1e-10 --atol 1e-12")
    add("simulate half ratio", "traj",
        "simulate --set bending_damping_ratio=0.5 --set damping_ratio=0.3 --p1 300 --p2 101.325 --t-end 1 --dt 0.05 --rtol 1e-10 --atol 1e-12")
    add("params half ratio", "static", "params --set bending_damping_ratio=0.5 --set damping_ratio=0.3")
    add("equilibrium csv", "static", f"equilibrium {P_EQ} --format csv")
    add("equilibrium given lists", "static",
        f"equilibrium --set masses=0.1,0.2,0.3 --set inertias=1e-5,2e-5,3e-5 --set rod_length=0.03 {P_EQ}")
    add("inverse planar", "inverse", "inverse --s 0.42 --theta 40 --format json")
    add("inverse planar paper", "inverse", "inverse --preset paper --s 0.43 --theta 25 --format json")
    add("inverse planar reached", "inverse", "inverse --s 0.4315 --theta 21.7 --format json")
    add("inverse planar reached text", "inverse", "inverse --s 0.4315 --theta 21.7")
    add("inverse planar paper reached", "inverse", "inverse --preset paper --s 0.432 --theta 4.9 --format json")
    add("sweep planar", "static", "sweep --grid 4")
    add("sweep planar json", "static", "sweep --grid 3 --format json --preset paper")
    # the spatial arms
    add("params section", "static", "params --arm section")
    add("equilibrium section", "static", "equilibrium --arm section --pressures 300,200,101.325 --format json")
    add("modes section", "modes", "modes --arm section --pressures 300,200,101.325 --format json")
    add("simulate section", "traj",
        "simulate --arm section --modules 4 --pressures 350,200,101.325 --t-end 0.8 --dt 0.04 --rtol 1e-10 --atol 1e-12")
    for a in (2, 4):
        pr = "300,150" if a == 2 else "300,150,101.325,200"
        sw = f"--arm section --set sections.1.actuators={a}"
        add(f"params section A={a}", "static", f"params {sw}")
        add(f"equilibrium section A={a}", "static", f"equilibrium {sw} --pressures {pr} --format json")
        add(f"modes section A={a}", "modes", f"modes {sw} --pressures {pr} --format json")
        add(f"simulate section A={a}", "traj",
            f"simulate {sw} --pressures {pr} --t-end 0.6 --dt 0.03 --rtol 1e-10 --atol 1e-12")
    add("params octarm", "static", "params --arm octarm")
    add("equilibrium octarm", "static", f"equilibrium --arm octarm {OCT9} --format json")
    add("modes octarm", "modes", f"modes --arm octarm {OCT9} --format json")
    add("simulate octarm", "traj",
        f"simulate --arm octarm {OCT9} --t-end 0.6 --dt 0.03 --rtol 1e-10 --atol 1e-12")
    add("simulate octarm schedule", "traj",
        f"simulate --arm octarm --schedule {SCHEDULE_OCTARM} --t-end 1 --dt 0.05 --rtol 1e-10 --atol 1e-12")
    add("equilibrium octarm 5", "static", f"equilibrium --arm octarm --modules 5 {OCT9} --format json")
    add("equilibrium octarm tilted", "static",
        f"equilibrium --arm octarm --set gravity_vector=3,-2,9 {OCT9} --format json")
    add("simulate octarm tilted", "traj",
        f"simulate --arm octarm --set gravity_vector=3,-2,9 {OCT9} --t-end 0.4 --dt 0.04 --rtol 1e-10 --atol 1e-12")
    add("equilibrium octarm no gravity", "static", f"equilibrium --arm octarm --gravity off {OCT9} --format json")
    add("equilibrium octarm 2 sections", "static",
        "equilibrium --arm octarm --sections 2 --pressures 300,101.325,101.325,101.325,250,101.325 --format json")
    add("equilibrium octarm 20", "static", f"equilibrium --arm octarm --modules 20 {OCT9} --format json")
    add("inverse section", "inverse", "inverse --arm section --s 0.45 --kappa 1 --phi 30 --format json")
    add("inverse octarm", "inverse", "inverse --arm octarm --tip 0.02,0.01,1.33 --format json")
    add("sweep section", "static", "sweep --arm section --grid 3")
    add("equilibrium section csv", "static", "equilibrium --arm section --pressures 300,200,101.325 --format csv")
    add("equilibrium octarm csv", "static", f"equilibrium --arm octarm {OCT9} --format csv")
    add("modes planar text", "modes", f"modes {P_EQ}")
    add("modes octarm text", "modes", f"modes --arm octarm {OCT9}")
    # the paper's preset on the spatial arms: its constants, the consistent chain
    add("params section paper", "static", "params --arm section --preset paper")
    add("equilibrium section paper", "static", "equilibrium --preset paper --arm section --pressures 300,200,101.325 --format json")
    add("equilibrium octarm paper", "static", f"equilibrium --arm octarm --preset paper {OCT9} --format json")
    add("simulate section paper", "traj",
        "simulate --preset paper --arm section --pressures 350,200,101.325 --t-end 0.6 --dt 0.03 --rtol 1e-10 --atol 1e-12")
    return out


NUM = re.compile(r"(?<![A-Za-z_0-9.])[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?![A-Za-z_0-9])")


def skeleton(text):
    return NUM.sub("#", text), [float(x) for x in NUM.findall(text)], NUM.findall(text)


def run(armsim, args):
    cmd = [armsim] + args.split()
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    return r.returncode, r.stdout, r.stderr


def compare_json(a, b, path, kind, scale, errs):
    if isinstance(a, dict):
        # every key of today's document is there (in any order); new keys may join it
        missing = [k for k in a if not isinstance(b, dict) or k not in b]
        if missing:
            errs.append(f"{path}: keys {missing} are gone")
            return
        for k in a:
            if k in SOLVER_KEYS:
                continue
            compare_json(a[k], b[k], f"{path}.{k}", kind, scale, errs)
    elif isinstance(a, list):
        if not isinstance(b, list) or len(a) != len(b):
            errs.append(f"{path}: length {len(a)} vs {len(b) if isinstance(b, list) else b}")
            return
        for i, (x, y) in enumerate(zip(a, b)):
            compare_json(x, y, f"{path}[{i}]", kind, scale, errs)
    elif isinstance(a, (int, float)) and not isinstance(a, bool):
        if not isinstance(b, (int, float)) or isinstance(b, bool):
            errs.append(f"{path}: {a} vs {b}")
            return
        if not close(a, b, "dampers" if kind == "static" and ".bending_damping[" in path else kind, scale):
            errs.append(f"{path}: {a!r} vs {b!r} (diff {abs(a - b):.3g})")
    elif a != b:
        errs.append(f"{path}: {a!r} vs {b!r}")


def close(a, b, kind, scale):
    if a == b:
        return True
    if kind == "modes":
        tol = MODES_TOL_REL * max(abs(a), abs(b)) + MODES_TOL_SCALE * scale
    elif kind == "inverse":
        tol = INVERSE_TOL * max(abs(a), abs(b)) + 1e-12
    elif kind == "dampers":
        tol = DAMPERS_TOL * max(abs(a), abs(b))
    else:
        tol = STATIC_TOL * max(abs(a), abs(b)) + 1e-15
    return abs(a - b) <= tol


def max_abs(doc):
    if isinstance(doc, dict):
        return max([max_abs(v) for v in doc.values()] + [0])
    if isinstance(doc, list):
        return max([max_abs(v) for v in doc] + [0])
    if isinstance(doc, (int, float)) and not isinstance(doc, bool):
        return abs(doc)
    return 0


def eigen_scale(doc):
    try:
        return max(math.hypot(*m["eigenvalue"]) for m in doc["modes"])
    except (KeyError, TypeError, ValueError):
        return max_abs(doc)


def compare_table(old_rows, new_rows, errs, tol=TRAJ_TOL, digits=None, columns=None):
    """rows of numbers (lists); each value within tol of its column's largest (and of
    half the last digit today's text printed, digits: a row of decimal places). With the
    column names: the solver's residual is not compared, nor the direction phi_deg_J of
    a section that does not bend (kappa_J 0 to rounding: the angle of a zero vector)"""
    if len(old_rows) != len(new_rows):
        errs.append(f"rows: {len(old_rows)} vs {len(new_rows)}")
        return
    ncol = len(old_rows[0]) if old_rows else 0
    colmax = [max(abs(r[c]) for r in old_rows) for c in range(ncol)]
    for i, (ro, rn) in enumerate(zip(old_rows, new_rows)):
        if len(ro) != len(rn):
            errs.append(f"row {i}: {len(ro)} vs {len(rn)} values")
            return
        for c in range(ncol):
            name = columns[c] if columns else ""
            if name == "residual":
                continue
            if name.startswith("phi_deg_"):
                k = columns.index("kappa_" + name[8:])
                if abs(ro[k]) <= 1e-9 * max(colmax[k], 1e-300):
                    continue
            printed = 0.5 * 10 ** -digits[i][c] if digits else 0
            if abs(ro[c] - rn[c]) > max(tol * colmax[c], printed) + 1e-15:
                errs.append(f"row {i} col {c}: {ro[c]!r} vs {rn[c]!r} (diff {abs(ro[c] - rn[c]):.3g}, column max {colmax[c]:.3g})")


# what the one-chain model changed on purpose, case by case: the old output as the new
# model must reproduce it
def expected(name, kind, doc):
    if name == "modes section A=2":
        # a two-actuator section's by is no coordinate now: today's modes of the held by
        # (eigenvalues 0 up to 1e-8, from its identity rows) are gone; the others stay
        doc["modes"] = [m for m in doc["modes"] if not m["coordinate"].startswith("by_")]
    return doc


# The one layout every arm's tables have now (pressures, readouts, residual,
# coordinates) is the planar arm's; the spatial arms' had others. These cases alone may
# list the same columns in another order; every other table keeps its order exactly.
REORDERED = {"sweep section", "equilibrium section csv", "equilibrium octarm csv"}
CASE = [""]  # the case being compared


# simulate's tables gained energy and dissipated at their end (the arm-in-a-world issue);
# the old columns must come first, as they were, and are compared alone
ADDED = ("energy", "dissipated")


def drop_added(cols_old, cols_new, rows_new):
    """the new table without the columns added at its end since the old was held"""
    k = len(cols_new)
    while k > 0 and cols_new[k - 1] in ADDED and cols_new[k - 1] not in cols_old:
        k -= 1
    if k == len(cols_new):
        return cols_new, rows_new
    return cols_new[:k], [r[:k] for r in rows_new]


def by_name(cols_old, cols_new, rows_new):
    """the new table's columns in the old order, for the cases in REORDERED"""
    if cols_old == cols_new or sorted(cols_old) != sorted(cols_new) or CASE[0] not in REORDERED:
        return rows_new
    idx = [cols_new.index(c) for c in cols_old]
    return [[r[i] for i in idx] for r in rows_new]


# `modes`' text opens with one line for every arm now, naming every pressure and readout
# (today's said p1, p2, s and theta for the planar arm, the tip for the others): that
# line must still open the same way; the table under it is compared as it stands
HEADER_CHANGED = {"modes planar text", "modes octarm text"}
HEADER = "linearized at the steady state of "


def compare(kind, old, new, name=""):
    CASE[0] = name
    if name in HEADER_CHANGED:
        oa, nb = old["out"].split("\n", 1), new["out"].split("\n", 1)
        if len(oa) < 2 or len(nb) < 2 or not nb[0].startswith(HEADER):
            return [f"no '{HEADER}...' line: {new['out'][:80]!r}"]
        old = dict(old, out=oa[1].lstrip("\n"))
        new = dict(new, out=nb[1].split("\n", 1)[1].lstrip("\n") if nb[1].startswith(" ") else nb[1].lstrip("\n"))
    errs = []
    if old["rc"] != new["rc"]:
        errs.append(f"exit status {old['rc']} vs {new['rc']}")
    if old["err"] or new["err"]:  # messages: the same words, numbers as the kind's
        errs += [f"stderr: {e}" for e in compare_text("static", old["err"], new["err"])]
    a, b = old["out"], new["out"]
    try:
        ja, jb = json.loads(a), json.loads(b)
    except ValueError:
        ja = jb = None
    if ja is not None and jb is not None:
        ja = expected(name, kind, ja)
        if isinstance(ja, dict) and "columns" in ja and "rows" in ja:  # a table: by column
            if isinstance(jb, dict) and "columns" in jb and "rows" in jb:
                cols, rows = drop_added(ja["columns"], jb["columns"], jb["rows"])
                jb = dict(jb, columns=cols, rows=rows)
            if sorted(ja["columns"]) != sorted(jb.get("columns", [])) or (
                    ja["columns"] != jb.get("columns") and name not in REORDERED):
                errs.append(f"columns differ: {ja['columns'][:8]} vs {jb.get('columns', [])[:8]}")
            else:
                compare_table(ja["rows"], by_name(ja["columns"], jb["columns"], jb["rows"]), errs,
                              TRAJ_TOL if kind == "traj" else STATIC_TOL, None, ja["columns"])
        else:
            compare_json(ja, jb, "$", kind, eigen_scale(ja), errs)
        return errs
    if "\n" in a and "," in a.split("\n")[0] and not NUM.search(a.split("\n")[0]):
        return errs + compare_csv(kind, a, b)
    return errs + compare_text(kind, a, b)


def decimals(token):
    """decimal places a number's text shows (12.5e-3: 4)"""
    mant, _, exp = token.lower().partition("e")
    places = len(mant.split(".")[1]) if "." in mant else 0
    return places - (int(exp) if exp else 0)


def compare_csv(kind, a, b):
    """a CSV table: the same column names in the same order (REORDERED: any), each value within the kind's
    tolerance of its column's largest (and of the text's printed precision)"""
    la = [l for l in a.splitlines() if l]
    lb = [l for l in b.splitlines() if l]
    ca, cb = la[0].split(","), lb[0].split(",")
    cb, cut = drop_added(ca, cb, [l.split(",") for l in lb[1:]])
    lb = [",".join(cb)] + [",".join(r) for r in cut]
    if sorted(ca) != sorted(cb) or (ca != cb and CASE[0] not in REORDERED):
        return [f"columns differ: {la[0][:120]!r} vs {lb[0][:120]!r}"]
    ta = [l.split(",") for l in la[1:]]
    rows_a = [[float(x) for x in r] for r in ta]
    rows_b = by_name(ca, cb, [[float(x) for x in l.split(",")] for l in lb[1:]])
    errs = []
    compare_table(rows_a, rows_b, errs, TRAJ_TOL if kind == "traj" else STATIC_TOL,
                  [[decimals(x) for x in r] for r in ta], ca)
    return errs


def compare_text(kind, a, b):
    errs = []
    sa, na, ta = skeleton(a)
    sb, nb, _ = skeleton(b)
    if sa != sb:
        la, lb = sa.splitlines(), sb.splitlines()
        for i, (x, y) in enumerate(zip(la, lb)):
            if x != y:
                errs.append(f"text differs at line {i + 1}: {x[:120]!r} vs {y[:120]!r}")
                break
        else:
            errs.append(f"text differs: {len(la)} vs {len(lb)} lines")
        return errs
    if kind == "traj":
        lines = [l for l in a.splitlines()[1:] if l]
        ncol = len(lines[0].split(",")) if lines else 0
        compare_table([na[i:i + ncol] for i in range(0, len(na), ncol)],
                      [nb[i:i + ncol] for i in range(0, len(nb), ncol)], errs)
    else:
        scale = max([abs(x) for x in na] + [0])
        for i, (x, y) in enumerate(zip(na, nb)):
            if not close(x, y, kind, scale) and abs(x - y) > 0.5 * 10 ** -decimals(ta[i]):
                errs.append(f"number {i}: {x!r} vs {y!r} (diff {abs(x - y):.3g})")
    return errs


def shape(doc):
    """a JSON document's shape: keys in order, list lengths, value types"""
    if isinstance(doc, dict):
        return {k: shape(v) for k, v in doc.items()}
    if isinstance(doc, list):
        return [shape(v) for v in doc]
    if isinstance(doc, bool) or doc is None:
        return doc
    if isinstance(doc, (int, float)):
        return 0
    return "s"


def within(old, new):
    """old's shape is in new's: the same lists, every key (new ones may join)"""
    if isinstance(old, dict):
        return isinstance(new, dict) and all(k in new and within(v, new[k]) for k, v in old.items())
    if isinstance(old, list):
        return isinstance(new, list) and len(old) == len(new) and all(within(a, b) for a, b in zip(old, new))
    return old == new


def server_shapes(armsim):
    """the server's documents for the planar arm and Octarm VI: their shapes (the numbers
    are the CLI cases' above; a session steps in real time, so its values drift)"""
    import socket
    import time
    import urllib.request
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    port = sock.getsockname()[1]
    sock.close()
    srv = subprocess.Popen([armsim, "serve", "--port", str(port), "--no-token", "--quiet"],
                           stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        srv.stdout.readline()
        base = f"http://127.0.0.1:{port}/api"

        def call(method, path, body=None):
            data = json.dumps(body).encode() if body is not None else None
            req = urllib.request.Request(base + path, data=data, method=method,
                                         headers={"Content-Type": "application/json"})
            try:
                with urllib.request.urlopen(req, timeout=30) as r:
                    return r.status, json.loads(r.read())
            except urllib.error.HTTPError as e:
                return e.code, json.loads(e.read())

        out = {}
        for arm, body, pressures in (("planar", {}, {"p1": 300, "p2": 150}),
                                     ("octarm", {"arm": "octarm"}, {"pressures": [300] + [101.325] * 8}),
                                     ("section", {"arm": "section", "modules": 4}, {"pressures": [300, 200, 101.325]})):
            st, doc = call("POST", "/sessions", body)
            sid = doc["id"]
            out[f"{arm} create"] = (st, shape(doc))
            out[f"{arm} pressures"] = call("POST", f"/sessions/{sid}/pressures", pressures)[0]
            st, doc = call("POST", f"/sessions/{sid}/equilibrium")
            out[f"{arm} equilibrium"] = (st, shape(doc))
            st, doc = call("GET", f"/sessions/{sid}/scene")
            out[f"{arm} scene"] = (st, shape(doc))
            st, doc = call("POST", f"/sessions/{sid}/pressures", {"p1": 1e9, "p2": 0} if arm == "planar"
                           else {"pressures": [1e9] + [101.325] * (len(pressures["pressures"]) - 1)})
            out[f"{arm} refused"] = (st, doc)
            if arm != "planar":
                st, doc = call("POST", f"/sessions/{sid}/inverse", {"section": 1, "s": 0.42, "kappa": 0.5, "phi_deg": 10})
                out[f"{arm} inverse"] = (st, shape(doc))
        return out
    finally:
        srv.terminate()
        srv.wait()


def main():
    os.environ["ARMSIM_CACHE"] = "off"  # the dampers' default searched, not read from disk
    args = sys.argv[1:]
    capture = "--capture" in args
    only = None
    if "--only" in args:
        only = args[args.index("--only") + 1]
        args = [a for a in args if a not in ("--only", only)]
    args = [a for a in args if a != "--capture"]
    armsim = args[0] if args else "build/armsim"
    todo = [c for c in cases() if only is None or only in c[0]]
    if capture:
        # --only adds its cases to the store; a full capture makes it anew
        store = {}
        if only is not None:
            with open(STORE) as f:
                store = json.load(f)
        for name, kind, cmdline in todo:
            rc, out, err = run(armsim, cmdline)
            store[name] = {"kind": kind, "args": cmdline.replace(HERE, "tests"), "rc": rc, "out": out, "err": err}
            print(f"captured {name} (exit {rc}, {len(out)} bytes)")
        if only is None:
            store["server shapes"] = json.loads(json.dumps(server_shapes(armsim)))
        with open(STORE, "w") as f:
            json.dump(store, f, indent=1, sort_keys=True)
        return 0
    with open(STORE) as f:
        store = json.load(f)
    passed = failed = 0
    for name, kind, cmdline in todo:
        old = store.get(name)
        if old is None:
            print(f"FAIL reference: {name}: not stored")
            failed += 1
            continue
        rc, out, err = run(armsim, cmdline)
        errs = compare(kind, old, {"rc": rc, "out": out, "err": err}, name)
        if errs:
            failed += 1
            print(f"FAIL reference: {name}: {len(errs)} differences; first: {errs[0]}")
            for e in errs[1:4]:
                print(f"    {e}")
        else:
            passed += 1
            print(f"PASS reference: {name}")
    if only is None:
        new = json.loads(json.dumps(server_shapes(armsim)))
        for k, v in store["server shapes"].items():
            if within(v, new.get(k)):
                passed += 1
                print(f"PASS reference: server {k}")
            else:
                failed += 1
                print(f"FAIL reference: server {k}: {json.dumps(new.get(k))[:300]} vs {json.dumps(v)[:300]}")
    print(f"reference: {passed} passed, {failed} failed")
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
