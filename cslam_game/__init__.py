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

from .config import SimConfig  # noqa: E402
from .core.result import MergeRecord, RunResult  # noqa: E402
from .core.simulation import Simulation, simulate  # noqa: E402

__all__ = ["SimConfig", "simulate", "Simulation", "RunResult", "MergeRecord"]
__version__ = "0.1.0"
