"""make python-install / python-uninstall into a scratch DESTDIR: the package lands in
PREFIX/lib/python3/dist-packages/armsim, imports from there with the library beside it
in PREFIX/lib (the extension's second $ORIGIN rpath), and uninstall removes exactly
what install put there."""
import os
import shutil
import subprocess

from conftest import BUILD, PYTHON, ROOT


def _files(top):
    return sorted(os.path.relpath(os.path.join(d, f), top) for d, _, fs in os.walk(top) for f in fs)


def _make(*args):
    r = subprocess.run(["make", "-s", "--no-print-directory", f"BUILD={BUILD}", *args], cwd=ROOT,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    return r


def test_install_import_uninstall(tmp_path):
    dest = tmp_path / "dest"
    _make("python-install", f"DESTDIR={dest}", "PREFIX=/usr")
    site = dest / "usr" / "lib" / "python3" / "dist-packages" / "armsim"
    sources = sorted(f for f in os.listdir(os.path.join(ROOT, "python", "armsim")) if f.endswith(".py"))
    ext = [f for f in os.listdir(os.path.join(BUILD, "python", "armsim")) if f.startswith("_armsim.")]
    assert len(ext) == 1
    want = sorted(f"usr/lib/python3/dist-packages/armsim/{f}" for f in sources + ext)
    assert _files(dest) == want
    # the library where `make install` puts it, PREFIX/lib: found through the rpath
    lib = dest / "usr" / "lib"
    soname = [f for f in os.listdir(BUILD) if f.startswith("libarmsim.so.") and f.count(".") == 2][0]
    shutil.copy(os.path.join(BUILD, soname), lib / soname)
    code = ("import armsim, os; m = armsim.Model(); print(os.path.dirname(armsim.__file__)); "
            "print(m.equilibrium(p1=206.841, p2=103.421)['s'])")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "LD_LIBRARY_PATH")}
    env["PYTHONPATH"] = str(site.parent)
    r = subprocess.run([PYTHON, "-c", code], capture_output=True, text=True, env=env, cwd=tmp_path, timeout=120)
    assert r.returncode == 0, r.stderr
    where, s = r.stdout.split()
    assert where == str(site) and abs(float(s) - 0.4315) < 1e-4
    # the library it loaded is the installed copy, not the build tree's
    r = subprocess.run([PYTHON, "-c", "import armsim, sys; print(open('/proc/self/maps').read())"],
                       capture_output=True, text=True, env=env, cwd=tmp_path, timeout=120)
    assert str(lib / soname) in r.stdout
    os.remove(lib / soname)
    # importing wrote bytecode beside the sources: uninstall takes that too, then the directory
    _make("python-uninstall", f"DESTDIR={dest}", "PREFIX=/usr")
    assert not site.exists() and _files(dest) == []
