"""Animated GIF of a run, one frame per step.

pygame cannot write GIFs, so this uses Pillow (installed with matplotlib, a
project dependency). Each frame is reduced to a 256-colour palette as it
arrives, so a frame costs one byte a pixel until the file is written.
"""

from __future__ import annotations

from pathlib import Path

import pygame

from ..errors import CslamError


class GifRecorder:
    def __init__(self, path: str | Path, frame_ms: int = 200):
        try:
            from PIL import Image  # noqa: F401
        except ImportError:  # pragma: no cover - Pillow comes with matplotlib
            raise CslamError("--record needs Pillow (pip install pillow)") from None
        self.path = Path(path)
        self.frame_ms = frame_ms
        self.frames: list = []

    def add(self, surface: pygame.Surface) -> None:
        from PIL import Image

        rgb = Image.frombytes("RGB", surface.get_size(), pygame.image.tobytes(surface, "RGB"))
        self.frames.append(rgb.quantize(colors=256, method=Image.Quantize.FASTOCTREE))

    def save(self) -> None:
        """Write the GIF (looping); the last frame is held longer so the end can be read."""
        if not self.frames:
            raise CslamError("nothing to record")
        durations = [self.frame_ms] * len(self.frames)
        durations[-1] = max(self.frame_ms, 2000)
        try:
            self.frames[0].save(
                self.path,
                save_all=True,
                append_images=self.frames[1:],
                duration=durations,
                loop=0,
                disposal=1,
            )
        except (OSError, ValueError) as err:  # ValueError: a name Pillow has no format for
            raise CslamError(
                f"cannot write {self.path}: {getattr(err, 'strerror', None) or err}"
            ) from None
