#!/usr/bin/env python3
"""make mutate: apply each deliberate fault of tests/mutations.txt to a scratch copy of
the tree, one at a time, rebuild, run the tests the fault names, and report which faults
the tests missed. Exit 1 when any survived, did not apply, or did not build.

Usage: tools/mutate.py [--list FILE] [ID ...]   (IDs: run only those faults)

A fault is a block:
    [id]
    file: model/model.c
    find: one exact line fragment, present exactly once in the file
    replace: what it becomes
    tests: c "filter" "filter" | fuzz TARGET | page | layers | symbols | install | mpi [PART]
           | reference [CASE]
           (several joined by ';'),
           or `build`: the fault must break the build (a call against the layers)
    breaks: what the fault breaks, in words
"""
import os
import shlex
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCRATCH = os.path.join(ROOT, "build", "mutate")
TEST_TIMEOUT_S = 600  # a fault that makes a test hang is caught by this


def parse(path):
    faults, cur = [], None
    with open(path) as f:
        for n, line in enumerate(f, 1):
            line = line.rstrip("\n")
            if not line.strip() or line.lstrip().startswith("#"):
                continue
            if line.startswith("[") and line.endswith("]"):
                cur = {"id": line[1:-1], "line": n}
                faults.append(cur)
                continue
            key, sep, value = line.partition(": ")
            if cur is None or not sep or key not in ("file", "find", "replace", "tests", "breaks"):
                sys.exit(f"mutate: {path}:{n}: expected '[id]' or 'file|find|replace|tests|breaks: ...'")
            cur[key] = value
    for f in faults:
        missing = [k for k in ("file", "find", "replace", "tests", "breaks") if k not in f]
        if missing:
            sys.exit(f"mutate: {path}:{f['line']}: [{f['id']}] lacks {', '.join(missing)}")
    ids = [f["id"] for f in faults]
    if len(set(ids)) != len(ids):
        sys.exit("mutate: a fault id appears twice")
    return faults


def run(cmd, cwd, timeout=None, quiet=True):
    out = subprocess.DEVNULL if quiet else None
    try:
        return subprocess.run(cmd, cwd=cwd, stdout=out, stderr=out, timeout=timeout).returncode
    except subprocess.TimeoutExpired:
        return "timeout"


def scratch_tree():
    """A copy of the tracked tree, sharing the built SUNDIALS and web/node_modules."""
    if os.path.isdir(SCRATCH):
        shutil.rmtree(SCRATCH)
    files = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=ROOT, check=True,
                           capture_output=True).stdout.decode().split("\0")
    for rel in filter(None, files):
        src, dst = os.path.join(ROOT, rel), os.path.join(SCRATCH, rel)
        if not os.path.isfile(src):
            continue  # deleted in the work tree
        os.makedirs(os.path.dirname(dst), exist_ok=True)
        shutil.copy2(src, dst)
    os.makedirs(os.path.join(SCRATCH, "build"), exist_ok=True)
    shutil.copy2(os.path.join(ROOT, "build", "config.mk"), os.path.join(SCRATCH, "build", "config.mk"))
    os.symlink(os.path.join(ROOT, "build", "sundials"), os.path.join(SCRATCH, "build", "sundials"))
    os.symlink(os.path.join(ROOT, "web", "node_modules"), os.path.join(SCRATCH, "web", "node_modules"))


def test_commands(spec):
    """'c "a" "b"; fuzz set; page' -> argv lists run in the scratch tree"""
    cmds = []
    if spec.strip() == "build":
        return []
    for part in spec.split(";"):
        words = shlex.split(part)
        if not words:
            continue
        kind, args = words[0], words[1:]
        if kind == "c" and args:
            cmds.append(["build/test_armsim", "--armsim", "build/armsim"] + args)
        elif kind == "fuzz" and len(args) == 1:
            cmds.append([f"build/fuzz_replay_{args[0]}", f"tests/fuzz/{args[0]}"])
        elif kind == "page" and not args:
            cmds.append(["node", "tests/page.test.mjs", "build/armsim"])
        elif kind in ("layers", "symbols", "install") and not args:
            cmds.append(["bash", f"tests/{kind}.sh", "build"])
        elif kind == "mpi" and len(args) <= 1:
            cmds.append(["bash", "tests/mpi.sh", "build"] + args)
        elif kind == "reference" and len(args) <= 1:
            cmds.append(["python3", "tests/reference.py", "build/armsim"] + (["--only", args[0]] if args else []))
        else:
            raise ValueError(f"tests: '{part.strip()}' is not c FILTER..., fuzz TARGET, page, layers, symbols, install, mpi [PART] or reference [CASE]")
    return cmds


def main():
    os.environ["ARMSIM_CACHE"] = "off"  # the dampers' default searched, not read from disk
    args = sys.argv[1:]
    path = os.path.join(ROOT, "tests", "mutations.txt")
    if args[:1] == ["--list"]:
        path, args = args[1], args[2:]
    faults = parse(path)
    if args:
        unknown = set(args) - {f["id"] for f in faults}
        if unknown:
            sys.exit(f"mutate: no fault named {', '.join(sorted(unknown))}")
        faults = [f for f in faults if f["id"] in args]
    for f in faults:
        test_commands(f["tests"])  # refuse a bad list before the slow part
    print(f"mutate: {len(faults)} faults from {os.path.relpath(path, ROOT)}, in {os.path.relpath(SCRATCH, ROOT)}/")
    scratch_tree()
    # warnings stay warnings: a fault may leave a variable unused, which is not the point
    make = ["make", "-j2", "--no-print-directory", "WERROR=", "test-bins"]
    if run(make, SCRATCH) != 0:
        run(make, SCRATCH, quiet=False)
        sys.exit("mutate: the unchanged tree does not build")
    results = []
    for f in faults:
        t0 = time.monotonic()
        target = os.path.join(SCRATCH, f["file"])
        if not os.path.isfile(target):
            results.append((f, "not applied (no such file)"))
            print(f"  {f['id']:28s} NOT APPLIED: no file {f['file']}")
            continue
        with open(target) as fh:
            original = fh.read()
        count = original.count(f["find"])
        if count != 1:
            results.append((f, f"not applied (found {count} times)"))
            print(f"  {f['id']:28s} NOT APPLIED: 'find' occurs {count} times in {f['file']}")
            continue
        with open(target, "w") as fh:
            fh.write(original.replace(f["find"], f["replace"]))
        try:
            if f["tests"].strip() == "build":
                verdict = "caught (no build)" if run(make, SCRATCH) != 0 else "survived"
            elif run(make, SCRATCH) != 0:
                verdict = "did not build"
            else:
                verdict = "survived"
                for cmd in test_commands(f["tests"]):
                    rc = run(cmd, SCRATCH, timeout=TEST_TIMEOUT_S)
                    if rc != 0:
                        verdict = "caught" if rc != "timeout" else "caught (timeout)"
                        break
        finally:
            with open(target, "w") as fh:
                fh.write(original)
        results.append((f, verdict))
        print(f"  {f['id']:28s} {verdict:18s} {time.monotonic() - t0:6.1f} s  {f['breaks']}")
        sys.stdout.flush()
    run(make, SCRATCH)  # leave the scratch build matching the tree
    caught = sum(1 for _, v in results if v.startswith("caught"))
    bad = [(f, v) for f, v in results if not v.startswith("caught")]
    for f, v in bad:
        print(f"mutate: [{f['id']}] {v}: {f['file']}: {f['breaks']}")
    print(f"mutate: {caught} of {len(results)} faults caught")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
