"""``python -m cslam_game``: the interactive game (same options as ``cslam-game``)."""

from __future__ import annotations

import os
import sys

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

from .ui.app import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
