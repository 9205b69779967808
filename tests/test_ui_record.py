"""The GIF recorder keeps frames compressed and writes them back exactly."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

import numpy as np  # noqa: E402
import pygame  # noqa: E402

from cslam_game.ui.record import GifRecorder  # noqa: E402


def flat_frame(seed: int) -> pygame.Surface:
    """A game-like frame: a few flat colours in blocks."""
    rng = np.random.default_rng(seed)
    colours = rng.integers(0, 256, (6, 3))
    blocks = rng.integers(0, 6, (20, 32))
    pixels = colours[np.kron(blocks, np.ones((10, 10), int))]  # 200 x 320 x 3
    return pygame.surfarray.make_surface(pixels.transpose(1, 0, 2).astype(np.uint8))


def test_frames_come_back_as_recorded_and_are_kept_small(tmp_path):
    from PIL import Image

    recorder = GifRecorder(tmp_path / "run.gif", frame_ms=100)
    surfaces = [flat_frame(seed) for seed in range(4)]
    for surface in surfaces:
        recorder.add(surface)
    kept = sum(len(pixels) for _, _, pixels in recorder.frames)
    assert kept < 4 * 320 * 200 // 10  # flat colours: a tenth of a byte a pixel or less
    recorder.save()
    with Image.open(tmp_path / "run.gif") as gif:
        assert gif.n_frames == 4
        for k, surface in enumerate(surfaces):
            gif.seek(k)
            got = np.asarray(gif.convert("RGB"))
            want = pygame.surfarray.array3d(surface).transpose(1, 0, 2)
            assert np.array_equal(got, want)
