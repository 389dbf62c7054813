"""armsim: a lumped-element pneumatic continuum arm (the paper's section and Octarm VI),
simulated and rendered, from Python. docs/python.md is the reference.

    import armsim
    m = armsim.Model("octarm")
    eq = m.equilibrium(pressures=[300, 101.325, 101.325, 101.325, 250, 101.325, 101.325, 101.325, 200])
    run = m.simulate(p1=..., ...)          # a dict of NumPy arrays, keyed by the CSV's columns
    env = armsim.Env("planar")             # the reaching task, Gymnasium's API
"""

from ._armsim import Error, build_info as _build_info, version as _version
from ._env import Box, Env, VecEnv
from ._model import Model

__version__ = _version()
build_info = _build_info()

__all__ = ["Model", "Env", "VecEnv", "Box", "Error", "__version__", "build_info"]
