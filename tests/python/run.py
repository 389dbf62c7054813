#!/usr/bin/env python3
"""The Python suite (make test: tests/run.sh's `python` suite), on Debian's python3 with
its python3-pytest. Usage: /usr/bin/python3 tests/python/run.py [BUILD_DIR] [pytest args]

It imports the package from BUILD_DIR/python (make python builds it) and closes with
one line, "python: N passed, N failed", which tests/run.sh adds to its totals."""
import os
import sys

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.dirname(os.path.dirname(here))
build = sys.argv[1] if len(sys.argv) > 1 else "build"
build = build if os.path.isabs(build) else os.path.join(root, build)
skipped = os.path.join(build, "python", "SKIPPED")
if os.path.exists(skipped) and not os.path.isdir(os.path.join(build, "python", "armsim")):
    with open(skipped) as f:
        print(f"python: skipped: {f.read().strip()}")
    print("python: 0 passed, 0 failed")
    sys.exit(0)
if not os.path.isdir(os.path.join(build, "python", "armsim")):
    print(f"python: {build}/python/armsim is missing (make python builds it)")
    print("python: 0 passed, 1 failed")
    sys.exit(1)
try:
    import pytest
except ImportError:
    print("python: pytest is missing (apt-get install python3-pytest)")
    print("python: 0 passed, 1 failed")
    sys.exit(1)

os.environ["ARMSIM_BUILD"] = build
os.environ.setdefault("ARMSIM_CACHE", "off")  # as tests/run.sh: the dampers' default searched
os.environ["PYTHONPATH"] = os.path.join(build, "python") + os.pathsep + os.environ.get("PYTHONPATH", "")
sys.path.insert(0, os.path.join(build, "python"))
os.chdir(root)
rc = pytest.main(["-q", "-p", "no:cacheprovider", "--rootdir", here] + (sys.argv[2:] or [here]))
sys.exit(int(rc))
