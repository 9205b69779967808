"""Frames per second of the game window while the simulation runs at full speed (not a test).

    python benchmarks/bench_game.py [--seconds 10] [--size 1280x800] [--only NAME]

Each scene runs the real window loop (worker-thread stepping, drawing,
flip) with no frame-rate cap and the speed at "max"; a finished run restarts
with the next seed, so the maps keep changing. Targets: >= 30 fps on maze121
with 16 robots, >= 20 fps with 32 robots, >= 60 fps on a 100-cell map with 5
robots, >= 30 fps on a 512x512 perfect maze (like Moving AI's maze512-1-0) with 16
robots and >= 20 fps with 100 (issue 13: the game stays responsive). Without a
display it uses SDL's dummy driver (all drawing still happens; only the flip is
free).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import pygame  # noqa: E402

from cslam_game.config import SimConfig  # noqa: E402
from cslam_game.core.mapfile import perfect_maze  # noqa: E402
from cslam_game.ui.app import App  # noqa: E402
from cslam_game.ui.controller import SPEEDS  # noqa: E402
from cslam_game.ui.modes import run_loop  # noqa: E402

#: the window's default frame cap (cslam-game --fps); 0 measures uncapped
FPS_CAP = 60

SCENES = (
    ("maze121, 16 robots", SimConfig(map="maze121", robots=16, seed=0), 30),
    ("maze121, 32 robots (issue 6)", SimConfig(map="maze121", robots=32, seed=0), 20),
    ("map1 (96 free cells), 5 robots", SimConfig(map="map1", robots=5, seed=0), 60),
    ("512x512 perfect maze, 16 robots", SimConfig(map=perfect_maze(512), robots=16, seed=0), 30),
    ("512x512 perfect maze, 100 robots", SimConfig(map=perfect_maze(512), robots=100, seed=0), 20),
)


def bench(config: SimConfig, size: tuple[int, int], seconds: float) -> tuple[float, int, int]:
    """(frames per second, steps done, restarts) over ``seconds`` of the window loop."""
    app = App(config, size, threaded=True)
    app.speed_index = len(SPEEDS) - 1
    app.toggle_pause()
    steps = {"done": 0, "restarts": 0, "last": 0}

    def on_frame(app: App) -> None:
        step = app.snapshot.step
        steps["done"] += max(step - steps["last"], 0)
        steps["last"] = step
        if app.snapshot.finished:
            steps["restarts"] += 1
            steps["last"] = 0
            app.new_starts()

    try:
        run_loop(app, FPS_CAP, 1.0, on_frame)  # warm the caches
        t0 = time.perf_counter()
        frames = run_loop(app, FPS_CAP, seconds, on_frame)
        elapsed = time.perf_counter() - t0
    finally:
        app.close()
    return frames / elapsed, steps["done"], steps["restarts"]


def bench_back(size: tuple[int, int], steps: int, backs: int) -> None:
    """Time of one step back (Left: look-up, update, full redraw) after ``steps`` steps on
    maze121 with 16 robots, as in the window (worker thread, percentages in the
    background); the target is 100 ms. Also the history's bytes."""
    config = SimConfig(map="maze121", robots=16, seed=0)
    app = App(config, size, resizable=False, threaded=True)
    try:
        t0 = time.perf_counter()
        app.runner.request(steps)
        while app.runner.poll().step < steps and not app.runner.poll().finished:
            time.sleep(0.05)
        forward_s = time.perf_counter() - t0
        app.update(0.05)
        app.draw()
        times = []
        for _ in range(backs):
            t = time.perf_counter()
            app.step_back()
            app.update(0.05)
            app.draw()
            times.append(time.perf_counter() - t)
        times.sort()
        print(
            f"maze121 16 robots, {app.head_step} steps ({forward_s / app.head_step * 1e3:.1f} ms a "
            f"step in the worker): one step back median {times[len(times) // 2] * 1e3:.1f} ms, "
            f"90th percentile {times[len(times) * 9 // 10] * 1e3:.1f} ms, worst "
            f"{times[-1] * 1e3:.1f} ms (target 100); history "
            f"{app.history.bytes / 2**20:.1f} MiB of map copies"
        )
    finally:
        app.close()


def main() -> int:
    parser = argparse.ArgumentParser(description="frames per second of cslam-game")
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--size", default="1280x800")
    parser.add_argument("--only", default="", help="only the scenes whose name holds this")
    parser.add_argument(
        "--back", type=int, metavar="STEPS", help="time stepping back after STEPS steps instead"
    )
    args = parser.parse_args()
    size = tuple(int(v) for v in args.size.split("x"))
    if args.back:
        bench_back(size, args.back, 200)
        return 0
    print(f"video driver: {os.environ.get('SDL_VIDEODRIVER', 'default')}, window {args.size}")
    worst = 0
    for name, config, target in SCENES:
        if args.only not in name:
            continue
        fps, steps, restarts = bench(config, size, args.seconds)
        ok = "ok" if fps >= target else "BELOW TARGET"
        print(
            f"{name:32s} {fps:6.1f} fps (target {target}: {ok}); {steps} steps, {restarts} restarts"
        )
        worst = worst or int(fps < target)
    pygame.quit()
    return worst


if __name__ == "__main__":
    sys.exit(main())
