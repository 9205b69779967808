"""Write the tile sprites into ``assets/`` (run after changing ``cslam_game/ui/sprites.py``).

python tools/make_assets.py [--out assets]
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import pygame  # noqa: E402

from cslam_game.ui.sprites import assets_dir, codes, draw_sprite, sprite_name  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=assets_dir(), help="folder to write into")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    for code in codes():
        path = args.out / sprite_name(code)
        pygame.image.save(draw_sprite(code), str(path))
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
