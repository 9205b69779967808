"""``python -m cslam_game.cli``: the headless commands."""

import sys

from . import main

sys.exit(main())
