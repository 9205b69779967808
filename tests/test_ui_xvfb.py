"""A real window under Xvfb, driven by real key presses (xdotool): Right, Left, Home, I, M, Q.

Each state is saved with P (the game's own screenshot of what it drew) and its
maps compared with the same steps drawn by a headless App in this process.
Needs Debian's ``xvfb`` and ``xdotool`` (``.ci/run`` installs them); without
them the test fails, it is never skipped.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pygame
import pytest
from golden import scenes

from cslam_game.config import SimConfig
from cslam_game.ui import layout

ROOT = Path(__file__).resolve().parents[1]
SIZE = (1280, 800)
CONFIG = SimConfig(map="map1", robots=5, seed=0)


def free_display() -> int:
    for n in range(91, 200):
        if not Path(f"/tmp/.X{n}-lock").exists() and not Path(f"/tmp/.X11-unix/X{n}").exists():
            return n
    raise RuntimeError("no free X display number")


@pytest.fixture
def xserver():
    missing = [tool for tool in ("Xvfb", "xdotool") if shutil.which(tool) is None]
    assert not missing, f"{missing} missing: apt-get install -y xvfb xdotool (.ci/run does)"
    n = free_display()
    server = subprocess.Popen(
        ["Xvfb", f":{n}", "-screen", "0", f"{SIZE[0]}x{SIZE[1]}x24", "-nolisten", "tcp"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    deadline = time.time() + 10
    while not Path(f"/tmp/.X11-unix/X{n}").exists() and time.time() < deadline:
        time.sleep(0.1)
    yield f":{n}"
    server.terminate()
    server.wait(timeout=10)


def xdo(display: str, *args: str) -> str:
    env = dict(os.environ, DISPLAY=display)
    out = subprocess.run(["xdotool", *args], env=env, capture_output=True, text=True, timeout=30)
    return out.stdout.strip()


def find_window(display: str, game: subprocess.Popen | None = None, timeout: float = 60) -> str:
    """The game's window (SDL's WM_NAME is not searchable by name: look at every window);
    if the game ended first, what it said."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        if game is not None and game.poll() is not None:
            raise AssertionError(f"the game ended ({game.returncode}): {game.stderr.read()}")
        for window in xdo(display, "search", "--classname", ".").split():
            if xdo(display, "getwindowname", window).startswith("cslam-game"):
                return window
        time.sleep(0.3)
    raise AssertionError("the game's window did not appear")


def reference(steps: int, inspect: tuple[int, int] | None = None) -> np.ndarray:
    """The window at ``steps`` (paused, stepped one at a time) drawn headless, as pixels."""
    app = scenes.headless_app(CONFIG, SIZE)
    app.paused, app.autoplay = True, True
    app.update(0.0)
    for _ in range(steps):
        app.runner.request(1)
        app.runner.poll()
        app.update(0.0)
    if inspect:
        app.inspector.open(inspect)
    out = pixels(app.draw())
    app.close()
    return out


def pixels(surface: pygame.Surface) -> np.ndarray:
    return pygame.surfarray.array3d(surface).swapaxes(0, 1).copy()


def maps_region(image: np.ndarray) -> np.ndarray:
    """The local-map panels, above the banner strip (a banner from an earlier P may show)."""
    lay = layout.compute(SIZE)
    return image[lay.panels.y : lay.panels.bottom - 40, lay.panels.x : lay.panels.right]


def test_real_window_keys(xserver, tmp_path):
    env = dict(os.environ, DISPLAY=xserver, PYTHONPATH=str(ROOT))
    env.pop("SDL_VIDEODRIVER", None)
    game = subprocess.Popen(
        [sys.executable, "-m", "cslam_game", "--map", "map1", "--robots", "5", "--seed", "0",
         "--size", f"{SIZE[0]}x{SIZE[1]}"],
        cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        window = find_window(xserver, game)
        xdo(xserver, "windowfocus", "--sync", window)
        time.sleep(1.5)  # first frames

        def press(*keys: str) -> None:
            for k in keys:
                xdo(xserver, "key", "--window", window, k)
                time.sleep(0.6)

        press("Right", "Right", "Right", "p")  # step 3
        press("Left", "p")  # back to step 2
        press("Home", "p")  # step 0
        press("i", "p")  # the inspector over the maps
        press("Escape", "m", "p")  # inspector closed; pause at every merge: its banner
        shots = sorted(tmp_path.glob("cslam-shot-*.png"))
        assert len(shots) == 5, (shots, game.stderr.read() if game.poll() is not None else "")
        press("q")
        assert game.wait(timeout=15) == 0
    finally:
        if game.poll() is None:
            game.kill()
    images = [pixels(pygame.image.load(str(p))) for p in shots]
    at3, at2, at0, inspecting, merge_pause = images
    assert np.array_equal(maps_region(at3), maps_region(reference(3)))
    assert np.array_equal(maps_region(at2), maps_region(reference(2)))
    assert np.array_equal(maps_region(at0), maps_region(reference(0)))
    assert not np.array_equal(maps_region(at2), maps_region(at3))  # Left really went back
    # I at step 0: every map is still smaller than WS x WS, pairs in key order: robots 1 + 2
    assert np.array_equal(maps_region(inspecting), maps_region(reference(0, (1, 2))))
    assert not np.array_equal(maps_region(inspecting), maps_region(at0))
    assert np.array_equal(maps_region(merge_pause), maps_region(at0))  # Esc closed it
    lay = layout.compute(SIZE)
    banner = merge_pause[lay.status.y - 20, lay.true_map.centerx]
    assert tuple(banner) == (40, 96, 160)  # BANNER_INFO: "pause at every merge: on"
