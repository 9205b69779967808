"""The GIF recorder writes each frame as it comes and the file shows them back exactly."""

from __future__ import annotations

import os
from pathlib import Path

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

import numpy as np  # noqa: E402
import pygame  # noqa: E402
import pytest  # noqa: E402

from cslam_game.errors import CslamError  # noqa: E402
from cslam_game.ui.record import LAST_FRAME_MS, GifRecorder  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def flat_frame(seed: int, size=(320, 200)) -> pygame.Surface:
    """A game-like frame: a few flat colours in blocks."""
    rng = np.random.default_rng(seed)
    colours = rng.integers(0, 256, (6, 3))
    blocks = rng.integers(0, 6, (size[1] // 10, size[0] // 10))
    pixels = colours[np.kron(blocks, np.ones((10, 10), int))]  # h x w x 3
    return pygame.surfarray.make_surface(pixels.transpose(1, 0, 2).astype(np.uint8))


def touched(surface: pygame.Surface, seed: int) -> pygame.Surface:
    """The frame with one small block recoloured (a robot moved)."""
    out = surface.copy()
    x, y = (int(v) for v in np.random.default_rng(seed).integers(0, 18, 2) * 10)
    was = out.get_at((x, y))
    out.fill((255 - was.r, 255 - was.g, 255 - was.b), pygame.Rect(x, y, 10, 10))
    return out


def pixels_of(surface: pygame.Surface) -> np.ndarray:
    return pygame.surfarray.array3d(surface).transpose(1, 0, 2)


def frames_read(path) -> list[tuple[np.ndarray, int]]:
    """Every frame of a GIF as a viewer shows it (the canvas so far), and its duration."""
    from PIL import Image

    out = []
    with Image.open(path) as gif:
        for k in range(gif.n_frames):
            gif.seek(k)
            out.append((np.asarray(gif.convert("RGB")), gif.info["duration"]))
    return out


def test_frames_come_back_as_recorded(tmp_path):
    recorder = GifRecorder(tmp_path / "run.gif", frame_ms=100)
    surfaces = [flat_frame(0)]
    for seed in range(1, 6):  # small changes (a rectangle each) and whole new pictures
        surfaces.append(touched(surfaces[-1], seed) if seed % 2 else flat_frame(seed))
    for surface in surfaces:
        recorder.add(surface)
    recorder.save()
    got = frames_read(tmp_path / "run.gif")
    assert len(got) == len(surfaces) == recorder.count
    for (image, _), surface in zip(got, surfaces):
        assert np.array_equal(image, pixels_of(surface))
    assert [d for _, d in got] == [100] * 5 + [LAST_FRAME_MS]
    assert [p.name for p in tmp_path.iterdir()] == ["run.gif"]  # no temporary left


def test_a_repeated_picture_lengthens_the_frame_before(tmp_path):
    recorder = GifRecorder(tmp_path / "run.gif", frame_ms=100)
    a, b = flat_frame(1), flat_frame(2)
    for surface in (a, a, a, b, b):
        recorder.add(surface)
    recorder.save()
    got = frames_read(tmp_path / "run.gif")
    assert recorder.count == 5 and len(got) == 2
    assert got[0][1] == 300 and got[1][1] == max(200, LAST_FRAME_MS)
    assert np.array_equal(got[1][0], pixels_of(b))


def test_a_changed_rectangle_is_all_a_frame_stores(tmp_path):
    """A robot's move costs its rectangle, not the frame: the file grows by far less
    than a whole new frame costs."""
    base = flat_frame(3, (640, 400))
    whole, moves = GifRecorder(tmp_path / "whole.gif"), GifRecorder(tmp_path / "moves.gif")
    for seed in range(4, 14):
        whole.add(flat_frame(seed, (640, 400)))
        moves.add(base if seed == 4 else touched(base, seed))
    whole.save()
    moves.save()
    assert (tmp_path / "moves.gif").stat().st_size < (tmp_path / "whole.gif").stat().st_size / 5


RECORD_FRAMES = """
import os, resource, sys
os.environ["SDL_VIDEODRIVER"] = "dummy"
import numpy as np, pygame
from cslam_game.ui.record import GifRecorder
rng = np.random.default_rng(0)
frames = []
for seed in range(3):
    blocks = np.kron(rng.integers(0, 6, (40, 64)), np.ones((10, 10), int))
    pixels = rng.integers(0, 256, (6, 3))[blocks]
    frames.append(pygame.surfarray.make_surface(pixels.transpose(1, 0, 2).astype(np.uint8)))
recorder = GifRecorder(sys.argv[1])
for k in range(int(sys.argv[2])):
    recorder.add(frames[k % 3])
recorder.save()
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""


def test_memory_stays_one_frame_however_long_the_recording(tmp_path):
    """Peak memory of a process recording 10 and 130 frames of 640x400: Pillow's own
    writer held every frame until the end (a quarter of a megabyte each here, ~30 MB
    more for the longer one; Pillow's buffers are C memory, so the process's peak
    resident size is what is measured)."""
    import subprocess
    import sys

    def peak_kb(frames: int) -> int:
        out = subprocess.run(
            [sys.executable, "-c", RECORD_FRAMES, str(tmp_path / f"{frames}.gif"), str(frames)],
            capture_output=True, text=True, check=True, cwd=ROOT,
            env=dict(os.environ, PYTHONPATH=str(ROOT)),
        )  # fmt: skip
        return int(out.stdout.split()[-1])

    short, long = peak_kb(10), peak_kb(130)
    assert long - short < 10_000, (short, long)


def test_a_stopped_recording_leaves_the_old_file_and_no_part(tmp_path):
    out = tmp_path / "run.gif"
    out.write_bytes(b"old")
    recorder = GifRecorder(out)
    recorder.add(flat_frame(1))
    recorder.add(flat_frame(2))  # the first frame is on disk under the temporary name
    assert len(list(tmp_path.glob(".run.gif.*.tmp"))) == 1
    recorder.discard()
    assert out.read_bytes() == b"old" and sorted(os.listdir(tmp_path)) == ["run.gif"]


def test_nothing_recorded_is_an_error(tmp_path):
    with pytest.raises(CslamError, match="nothing to record"):
        GifRecorder(tmp_path / "run.gif").save()


class FullFile:
    """A file whose disk is full: every write and the close's flush fail."""

    def _full(self, *args):
        import errno

        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    write = writelines = flush = close = fileno = _full


def test_a_full_disk_is_one_error_and_leaves_the_old_file(tmp_path):
    out = tmp_path / "run.gif"
    out.write_bytes(b"old")
    recorder = GifRecorder(out)
    recorder.add(flat_frame(1))
    recorder.add(flat_frame(2))  # the first frame written
    recorder._file.close()
    recorder._file = FullFile()
    with pytest.raises(CslamError, match="cannot write .*run.gif: No space left on device"):
        recorder.add(flat_frame(3))
    recorder.discard()  # (what the game does on its way out; nothing left to drop)
    assert out.read_bytes() == b"old" and [p.name for p in tmp_path.iterdir()] == ["run.gif"]


def test_two_recordings_of_one_name_at_once_both_finish_whole(tmp_path):
    out = tmp_path / "run.gif"
    first, second = GifRecorder(out, 100), GifRecorder(out, 100)
    for seed in range(3):
        first.add(flat_frame(seed))
        second.add(flat_frame(10 + seed))
    first.save()
    second.save()  # the last one finished is the file
    got = frames_read(out)
    assert len(got) == 3 and np.array_equal(got[0][0], pixels_of(flat_frame(10)))
    assert [p.name for p in tmp_path.iterdir()] == ["run.gif"]


def test_a_picture_held_past_a_frames_longest_duration(tmp_path):
    """A GIF frame lasts at most 655.35 s (16 bits of hundredths): a picture repeated
    longer is held by extra one-pixel frames, not an overflow."""
    from cslam_game.ui.record import MAX_FRAME_MS

    recorder = GifRecorder(tmp_path / "run.gif", frame_ms=MAX_FRAME_MS)
    a, b = flat_frame(1), flat_frame(2)
    for surface in (a, a, a, b):
        recorder.add(surface)
    recorder.save()
    got = frames_read(tmp_path / "run.gif")
    assert [d for _, d in got] == [MAX_FRAME_MS] * 4
    assert all(np.array_equal(image, pixels_of(a)) for image, _ in got[:3])
    assert np.array_equal(got[3][0], pixels_of(b))


@pytest.mark.parametrize("frame_ms, stored", [(10, 10), (14, 10), (15, 20), (25, 30), (199, 200)])
def test_frame_times_are_rounded_to_hundredths(tmp_path, frame_ms, stored):
    recorder = GifRecorder(tmp_path / "run.gif", frame_ms=frame_ms)
    recorder.add(flat_frame(1))
    recorder.add(flat_frame(2))
    recorder.save()
    assert frames_read(tmp_path / "run.gif")[0][1] == stored


def gradient(inverted: bool = False) -> pygame.Surface:
    """Thousands of colours: each frame's palette is full."""
    y, x = np.mgrid[0:120, 0:160]
    pixels = np.stack([x * 255 // 159, y * 255 // 119, (x + y) * 255 // 278], axis=2)
    pixels = (255 - pixels if inverted else pixels).astype(np.uint8)
    return pygame.surfarray.make_surface(pixels.transpose(1, 0, 2))


def test_a_full_palette_never_shows_through_to_the_frame_before(tmp_path):
    """After the first frame one palette index means "unchanged" (transparent): no real
    colour may take it, or those pixels would show the frame before."""
    recorder = GifRecorder(tmp_path / "run.gif")
    first, second = gradient(), gradient(inverted=True)
    recorder.add(first)
    recorder.add(second)
    recorder.save()
    got = frames_read(tmp_path / "run.gif")
    for (image, _), surface in zip(got, (first, second)):
        error = np.abs(image.astype(int) - pixels_of(surface).astype(int))
        assert error.mean() < 8 and error.max() < 64  # quantized, never the other frame


def test_a_name_as_long_as_the_file_system_allows_is_written(tmp_path):
    """The temporary name beside it must fit too (a pid, a count and a suffix more)."""
    out = tmp_path / ("r" * 251 + ".gif")  # 255 bytes: NAME_MAX
    recorder = GifRecorder(out)
    recorder.add(flat_frame(1))
    recorder.save()
    assert [p.name for p in tmp_path.iterdir()] == [out.name] and frames_read(out)


def test_a_frame_of_another_size_is_refused(tmp_path):
    recorder = GifRecorder(tmp_path / "run.gif")
    recorder.add(flat_frame(1))
    with pytest.raises(CslamError, match="keeps its first frame's size, not 640x400"):
        recorder.add(flat_frame(2, (640, 400)))
    recorder.discard()
    assert list(tmp_path.iterdir()) == []
