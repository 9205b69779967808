"""cslam-game: cooperative multi-robot map building (C-SLAM) in grid worlds.

Public API::

    from cslam_game import SimConfig, simulate
    result = simulate(SimConfig(map="map1", robots=5, ws=5, ap=80, seed=0))
    result.to_dict()
"""

from __future__ import annotations

from .config import SimConfig
from .core.result import MergeRecord, RunResult
from .core.simulation import Simulation, simulate

__all__ = ["SimConfig", "simulate", "Simulation", "RunResult", "MergeRecord"]
__version__ = "0.1.0"
