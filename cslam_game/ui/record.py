"""Animated GIF of a run, one frame per step.

pygame cannot write GIFs, so this uses Pillow (installed with matplotlib, a
project dependency). Each frame is reduced to a 256-colour palette as it
arrives and kept compressed while the run goes on (a game frame is mostly the same
flat colours: tens of kilobytes at 1280x800, where the palette image is a megabyte).
Pillow holds every frame unpacked again while it writes the file (about a megabyte a
frame at 1280x800), so a long run is still best recorded at a smaller ``--size``.
"""

from __future__ import annotations

import zlib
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
        #: per frame: (size, palette, the palette image's pixels compressed)
        self.frames: list[tuple[tuple[int, int], bytes, bytes]] = []

    def add(self, surface: pygame.Surface) -> None:
        from PIL import Image

        rgb = Image.frombytes("RGB", surface.get_size(), pygame.image.tobytes(surface, "RGB"))
        frame = rgb.quantize(colors=256, method=Image.Quantize.FASTOCTREE)
        palette = bytes(frame.getpalette() or [])
        self.frames.append((frame.size, palette, zlib.compress(frame.tobytes(), 1)))

    def frame(self, index: int):
        """Frame ``index`` as the palette image it was recorded as."""
        from PIL import Image

        size, palette, pixels = self.frames[index]
        image = Image.frombytes("P", size, zlib.decompress(pixels))
        image.putpalette(palette)
        return image

    def save(self) -> None:
        """Write the GIF (looping); the last frame is held longer so the end can be read."""
        if not self.frames:
            raise CslamError("nothing to record")
        durations = [self.frame_ms] * len(self.frames)
        durations[-1] = max(self.frame_ms, 2000)
        later = (self.frame(k) for k in range(1, len(self.frames)))
        try:
            self.frame(0).save(
                self.path,
                save_all=True,
                append_images=later,
                duration=durations,
                loop=0,
                disposal=1,
            )
        except (OSError, ValueError) as err:  # ValueError: a name Pillow has no format for
            raise CslamError(
                f"cannot write {self.path}: {getattr(err, 'strerror', None) or err}"
            ) from None
