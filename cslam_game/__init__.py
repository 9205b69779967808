"""cslam-game: cooperative multi-robot map building (C-SLAM) in grid worlds.

Public API::

    from cslam_game import SimConfig, simulate
    result = simulate(SimConfig(map="map1", robots=5, ws=5, ap=80, seed=0))
    result.to_dict()
"""

from __future__ import annotations

import os

# Matching scores window pairs as many small float32 matrix products; BLAS threads on them
# only contend with each other (and with the experiment runner's worker processes), which
# made 100-robot runs 4x slower. Applies when cslam_game is imported before numpy.
for _var in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

__all__ = ["SimConfig", "simulate", "Simulation", "RunResult", "MergeRecord"]
__version__ = "0.1.0"

#: the public names, imported when first asked for (``entry``: the console scripts
#: import the package before they can catch a Ctrl-C, so it must import nothing heavy)
_PUBLIC = {
    "SimConfig": ".config",
    "simulate": ".core.simulation",
    "Simulation": ".core.simulation",
    "RunResult": ".core.result",
    "MergeRecord": ".core.result",
}


def __getattr__(name: str):
    if name not in _PUBLIC:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(_PUBLIC[name], __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_PUBLIC])
