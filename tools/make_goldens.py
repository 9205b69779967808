"""Regenerate the golden PNGs in ``tests/golden/`` (then look at them before committing).

SDL_VIDEODRIVER=dummy python tools/make_goldens.py
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

import pygame  # noqa: E402
from golden import scenes  # noqa: E402


def main() -> int:
    pygame.display.init()
    pygame.font.init()
    pygame.display.set_mode((64, 64))
    for tile in scenes.PANEL_TILES:
        path = scenes.panel_path(tile)
        pygame.image.save(scenes.render_panel(tile), str(path))
        print(f"wrote {path}")
    app, surface = scenes.render_window()
    pygame.image.save(surface, str(scenes.window_path()))
    print(
        f"wrote {scenes.window_path()} "
        f"(step {app.snapshot.step}, merges {len(app.snapshot.merges)})"
    )
    app.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
