"""``python -m cslam_game``: the interactive game (same options as ``cslam-game``)."""

from __future__ import annotations

import os
import sys

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

from .entry import game  # noqa: E402  (imports the game inside its Ctrl-C handler)

if __name__ == "__main__":
    sys.exit(game())
