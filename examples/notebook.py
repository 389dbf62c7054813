# %% [markdown]
# # armsim from Python: a step response and a rendered frame
#
# Cells as `# %%` (VS Code, Jupytext, Spyder run them one by one; `python3` runs the
# whole). Run with Debian's python3 and the package built by `make python`:
#
#     PYTHONPATH=build/python /usr/bin/python3 examples/notebook.py
#
# It writes `step_response.png` (matplotlib) or `step_response.csv` (without it) and
# `frame.png` into `$ARMSIM_NOTEBOOK_OUT` (default: the working directory).

# %%
import os
import struct
import zlib

import numpy as np

import armsim

out = os.environ.get("ARMSIM_NOTEBOOK_OUT", ".")
model = armsim.Model("planar")  # the paper's section: two actuators, p1 and p2 (kPa absolute)
print(model, "columns:", ", ".join(model.columns[:8]), "...")

# %% [markdown]
# ## A step response with a pressure change
# From the straight rest state: p1 = 300, p2 = 150 kPa at t = 0, then swapped at 1.5 s.
# `simulate` returns the CLI's table as NumPy arrays keyed by its column names.

# %%
run = model.simulate(schedule=[["t", "p1", "p2"], [0, 300, 150], [1.5, 150, 300]], t_end=3.0, dt=0.01)
t, tip_x, theta = run["t"], run["tip_x"], run["theta_deg"]
print(f"tip x at 1.5 s: {np.interp(1.5, t, tip_x) * 1000:.1f} mm, at 3 s: {tip_x[-1] * 1000:.1f} mm; "
      f"bend at 3 s {theta[-1]:.2f} deg")

# %%
try:
    import matplotlib

    matplotlib.use("Agg")  # no screen needed; a notebook shows the figure inline anyway
    import matplotlib.pyplot as plt
except ImportError:
    plt = None

if plt is not None:
    fig, ax = plt.subplots(2, 1, sharex=True, figsize=(6, 5))
    ax[0].plot(t, tip_x * 1000)
    ax[0].set_ylabel("tip x (mm)")
    ax[1].plot(t, theta)
    ax[1].set_ylabel("bend (deg)")
    ax[1].set_xlabel("t (s)")
    fig.suptitle("planar arm: p1, p2 = 300, 150 kPa, swapped at 1.5 s")
    fig.savefig(os.path.join(out, "step_response.png"), dpi=100)
    print("wrote", os.path.join(out, "step_response.png"))
else:
    path = os.path.join(out, "step_response.csv")
    cols = ["t", "tip_x", "tip_z", "theta_deg", "p1", "p2"]
    np.savetxt(path, np.column_stack([run[c] for c in cols]), delimiter=",", header=",".join(cols), comments="",
               fmt="%.12g")
    print(f"matplotlib is not installed (apt-get install python3-matplotlib): wrote the step response as {path}")

# %% [markdown]
# ## A rendered frame
# `render()` draws the steady state of the pressures in force, as `armsim render` does:
# a uint8 array (height, width, 3).

# %%
model.set_pressures(p1=344.735, p2=137.894)
frame = model.render(width=640, height=480)
print("frame", frame.shape, frame.dtype)


def write_png(path, rgb):
    """an RGB uint8 array as a PNG, with zlib alone (filter 0 on every row)"""
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))


if plt is not None:
    plt.imsave(os.path.join(out, "frame.png"), frame)
else:
    write_png(os.path.join(out, "frame.png"), frame)
print("wrote", os.path.join(out, "frame.png"))

# %%
try:  # shown inline in a notebook
    from IPython.display import Image, display

    display(Image(filename=os.path.join(out, "frame.png")))
except ImportError:
    pass
