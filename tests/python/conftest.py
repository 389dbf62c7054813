"""Shared by the Python tests: where the build is, the CLI to compare with, and the
suite's closing line for tests/run.sh."""
import json
import os
import subprocess
import sys
import zlib
import struct

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD = os.environ.get("ARMSIM_BUILD", os.path.join(ROOT, "build"))
if os.path.join(BUILD, "python") not in sys.path:
    sys.path.insert(0, os.path.join(BUILD, "python"))
ARMSIM = os.path.join(BUILD, "armsim")
PYTHON = "/usr/bin/python3"  # Debian's: the one python3-numpy installs into

os.environ.setdefault("ARMSIM_CACHE", "off")


def cli(*args, check=True):
    """build/armsim ARGS: (exit code, stdout, stderr)"""
    r = subprocess.run([ARMSIM, *map(str, args)], capture_output=True, text=True, timeout=600)
    if check and r.returncode != 0:
        raise AssertionError(f"armsim {' '.join(map(str, args))}: exit {r.returncode}: {r.stderr}")
    return r.returncode, r.stdout, r.stderr


def cli_json(*args):
    return json.loads(cli(*args)[1])


def read_png(path):
    """(width, height, rows of RGB bytes) of an 8-bit RGB or RGBA PNG, non-interlaced,
    decoded with zlib and struct alone; RGBA drops its alpha"""
    with open(path, "rb") as f:
        data = f.read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, ihdr = 8, [], None
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    w, h, depth, ctype, _, _, interlace = ihdr
    assert depth == 8 and ctype in (2, 6) and interlace == 0, f"PNG kind {ihdr} not handled"
    bpp = 3 if ctype == 2 else 4
    raw = zlib.decompress(b"".join(idat))
    stride = w * bpp
    prev = bytearray(stride)
    out = bytearray()
    for y in range(h):
        ft = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if ft == 1:
            for i in range(bpp, stride):
                line[i] = (line[i] + line[i - bpp]) & 255
        elif ft == 2:
            for i in range(stride):
                line[i] = (line[i] + prev[i]) & 255
        elif ft == 3:
            for i in range(stride):
                left = line[i - bpp] if i >= bpp else 0
                line[i] = (line[i] + ((left + prev[i]) >> 1)) & 255
        elif ft == 4:
            for i in range(stride):
                a = line[i - bpp] if i >= bpp else 0
                b = prev[i]
                c = prev[i - bpp] if i >= bpp else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pred) & 255
        else:
            assert ft == 0, f"PNG filter {ft}"
        prev = line
        if bpp == 4:
            del line[3::4]
        out += line
    return w, h, bytes(out)


@pytest.fixture(scope="session")
def armsim():
    import armsim as mod
    return mod


def pytest_terminal_summary(terminalreporter):
    """the closing line tests/run.sh reads: "python: N passed, N failed" (errors count
    as failures)"""
    st = terminalreporter.stats
    passed = len([r for r in st.get("passed", []) if getattr(r, "when", "call") == "call"])
    failed = len(st.get("failed", [])) + len(st.get("error", []))
    # a skip (the thread ratios on a machine others keep busy) is neither: named here,
    # on its own line, so that it shows in make test's log instead of vanishing
    for r in st.get("skipped", []):
        reason = r.longrepr[2] if isinstance(r.longrepr, tuple) else str(r.longrepr)
        terminalreporter.write_line(f"python: SKIPPED {r.nodeid}: {reason}")
    terminalreporter.write_line(f"python: {passed} passed, {failed} failed")
