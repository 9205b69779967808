"""Animated GIF of a run, one frame per step, written as the run goes on.

pygame cannot write GIFs, so this uses Pillow (installed with matplotlib, a
project dependency). Pillow's own multi-frame writer holds every frame until it
writes the file (about a megabyte a frame at 1280x800), so a long recording grew
without bound; here each frame is written when the next one arrives, with
Pillow's frame encoder (``GifImagePlugin.getheader``/``getdata``), and memory
stays one frame whatever the length. As Pillow does, a frame stores only the
rectangle that changed since the one before (the rest stays on the canvas),
with the pixels inside it that did not change transparent; a frame equal to the
one before lengthens it instead, and each frame carries its own palette.

The file is written beside the target under a temporary name of its own
(``files.temp_beside``) and renamed over it only when the run ends, so an
interrupted recording never leaves half a GIF (nor destroys the old one).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pygame

from ..errors import CslamError
from ..files import drop_temp, temp_beside

#: the last frame is held at least this long, so the end can be read
LAST_FRAME_MS = 2000
#: a GIF frame's longest duration: 65535 hundredths of a second
MAX_FRAME_MS = 655_350
#: the palette index of "as in the frame before" (transparent); a frame's colours are
#: the other 255
UNCHANGED = 255


class GifRecorder:
    def __init__(self, path: str | Path, frame_ms: int = 200):
        try:
            from PIL import Image  # noqa: F401
        except ImportError:  # pragma: no cover - Pillow comes with matplotlib
            raise CslamError("--record needs Pillow (pip install pillow)") from None
        self.path = Path(path)
        self.frame_ms = frame_ms
        self.count = 0  #: frames added
        self._tmp: Path | None = None  #: the file being written (``files.temp_beside``)
        self._file = None
        self._previous: np.ndarray | None = None  #: the last frame's pixels (h, w), RGBX
        #: the last frame, not yet written (its duration grows while frames repeat it)
        self._pending: list | None = None

    def add(self, surface: pygame.Surface) -> None:
        w, h = surface.get_size()  # one 32-bit word a pixel: a pixel compares in one
        if self._previous is not None and self._previous.shape != (h, w):
            raise CslamError(f"{self.path}: a GIF keeps its first frame's size, not {w}x{h}")
        pixels = np.frombuffer(pygame.image.tobytes(surface, "RGBX"), np.uint32).reshape(h, w)
        box = _changed_box(self._previous, pixels)
        self.count += 1
        if box is None:  # the same picture: show the last frame longer
            if self._pending[2] + self.frame_ms > MAX_FRAME_MS:  # (a GIF's longest frame)
                self._write_pending()
                self._pending = [_hold_image(), (0, 0), 0]
            self._pending[2] += self.frame_ms
            return
        self._write_pending()
        image = _palette_image(pixels, box, self._previous)
        self._previous = pixels
        self._pending = [image, box[:2], self.frame_ms]

    def save(self) -> None:
        """Write the last frame, then put the file in place (the loop runs forever)."""
        if self._pending is None:
            raise CslamError("nothing to record")
        self._pending[2] = max(self._pending[2], LAST_FRAME_MS)
        self._write_pending()
        self._guarded(self._finish)

    def discard(self) -> None:
        """Drop what was written (a stopped run saves nothing)."""
        if self._file is not None:
            try:
                self._file.close()  # (on a full disk, flushing what is buffered fails)
            except OSError:
                pass
            self._file = None
        if self._tmp is not None:
            drop_temp(self._tmp)
            self._tmp = None

    def _write_pending(self) -> None:
        if self._pending is not None:
            self._guarded(self._write_frame, *self._pending)
            self._pending = None

    def _write_frame(self, image, offset: tuple[int, int], duration: int) -> None:
        from PIL import GifImagePlugin

        params = {"duration": 10 * int(duration / 10 + 0.5), "disposal": 1}  # (hundredths)
        if self._file is None:  # the first frame: the file's header, its palette global
            fd, self._tmp = temp_beside(self.path)
            self._file = os.fdopen(fd, "wb")
            header, _ = GifImagePlugin.getheader(image, info={"loop": 0})
            self._file.writelines(header)
        else:
            params.update(include_color_table=True, transparency=UNCHANGED)
        self._file.writelines(GifImagePlugin.getdata(image, offset, **params))

    def _finish(self) -> None:
        self._file.write(b";")  # the GIF trailer
        self._file.flush()
        os.fsync(self._file.fileno())
        self._file.close()
        self._file = None
        os.replace(self._tmp, self.path)
        self._tmp = None

    def _guarded(self, write, *args) -> None:
        try:
            write(*args)
        except OSError as err:
            self.discard()
            raise CslamError(f"cannot write {self.path}: {err.strerror or err}") from None


def _changed_box(before: np.ndarray | None, now: np.ndarray) -> tuple[int, int, int, int] | None:
    """(left, top, right, bottom) of the pixels that differ (all of them for a first
    frame), or None when none does."""
    h, w = now.shape
    if before is None:
        return 0, 0, w, h
    differs = before != now
    rows, cols = np.flatnonzero(differs.any(axis=1)), np.flatnonzero(differs.any(axis=0))
    if len(rows) == 0:
        return None
    return int(cols[0]), int(rows[0]), int(cols[-1]) + 1, int(rows[-1]) + 1


def _hold_image():
    """One transparent pixel: a frame that only holds the picture longer (a frame's
    duration has 16 bits)."""
    from PIL import Image

    image = Image.new("P", (1, 1), UNCHANGED)
    image.putpalette([0] * 3 * 256)
    return image


def _palette_image(pixels: np.ndarray, box: tuple[int, int, int, int], before=None):
    """The box of the frame reduced to a palette. After the first frame (``before``: the
    frame before) its colours are 255 and the pixels that did not change are the
    transparent ``UNCHANGED`` (the canvas shows them through, and runs of one index cost
    next to nothing to compress)."""
    from PIL import Image

    left, top, right, bottom = box
    part = np.ascontiguousarray(pixels[top:bottom, left:right])
    rgb = Image.frombytes("RGB", (right - left, bottom - top), part.tobytes(), "raw", "RGBX")
    if before is None:
        return rgb.quantize(colors=256, method=Image.Quantize.FASTOCTREE)
    image = rgb.quantize(colors=UNCHANGED, method=Image.Quantize.FASTOCTREE)
    palette = (image.getpalette() or [])[: 3 * UNCHANGED]
    index = np.array(image)
    index[before[top:bottom, left:right] == part] = UNCHANGED
    image = Image.fromarray(index, "P")
    image.putpalette(palette + [0] * (3 * 256 - len(palette)))
    return image
