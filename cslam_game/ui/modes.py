"""How the game runs: an interactive window, or headless frames saved as PNG / GIF.

Both use the same ``App`` and the same drawing; only who steps (a worker
thread or the caller) and where the frames go differ.
"""

from __future__ import annotations

import io
import os
import sys
from pathlib import Path

import pygame

from ..config import SimConfig
from ..errors import CslamError
from ..files import replace_file

#: after this many frames without input only the live regions are sent to the display
QUIET_FRAMES = 30
#: frames a second while nothing changes (input is still read this often)
IDLE_FPS = 20
#: seconds of game time per recorded step (how long highlights last in a GIF)
RECORD_DT = 0.25
#: a --record narrower than this leaves out the settings column (the maps need the room)
RECORD_SIDEBAR_MIN_W = 1000


class NoDisplay(Exception):
    """No display to open a window on (SDL would fall back to drawing off screen)."""


NO_DISPLAY = (
    "no display available (DISPLAY is not set or cannot be opened); "
    "use --headless with --screenshot or --record"
)
#: SDL's drivers that show nothing: chosen on purpose (SDL_VIDEODRIVER), they are fine
INVISIBLE = ("offscreen", "dummy")


def check_display() -> None:
    """Refuse to run a window nobody can see (SDL silently falls back to ``offscreen``)."""
    asked = os.environ.get("SDL_VIDEODRIVER", "")
    if not asked and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        if sys.platform.startswith("linux"):  # elsewhere SDL has native displays
            raise NoDisplay(NO_DISPLAY)
    pygame.display.init()
    driver = pygame.display.get_driver()
    if driver in INVISIBLE and asked != driver:
        pygame.display.quit()
        raise NoDisplay(NO_DISPLAY)


def run_window(config: SimConfig, size: tuple[int, int], fps_cap: int = 60) -> int:
    """The interactive window; returns when the user quits."""
    from .app import App

    check_display()
    app = App(config, size, threaded=True)
    try:
        run_loop(app, fps_cap)
    finally:
        app.close()
        pygame.quit()
    return 0


def run_loop(app, fps_cap: int, seconds: float | None = None, on_frame=None) -> int:
    """Events, update, draw, flip until quit (or ``seconds`` pass); returns frames drawn.

    A frame whose picture cannot have changed (no input, same ``frame_key``, no text
    field active) is not drawn, and the loop then ticks at IDLE_FPS: paused and idle the
    game uses next to no CPU.
    """
    clock = pygame.time.Clock()
    frames, elapsed, quiet = 0, 0.0, 0
    last_key = None
    while app.running and (seconds is None or elapsed < seconds):
        idle = quiet >= QUIET_FRAMES and not app.typing()
        cap = min(fps_cap, IDLE_FPS) if idle and fps_cap else (IDLE_FPS if idle else fps_cap)
        dt = clock.tick(cap) / 1000.0
        elapsed += dt
        events = pygame.event.get()
        for event in events:
            app.handle_event(event)
        app.fps = clock.get_fps() if not idle else app.fps
        app.update(min(dt, 0.25))
        key = app.frame_key()
        changed = key != last_key
        last_key = key
        quiet = 0 if events or changed else quiet + 1
        if quiet >= QUIET_FRAMES and not changed and not app.typing():
            continue  # nothing new to show
        app.draw()
        if quiet < QUIET_FRAMES or app.overlays_shown():
            pygame.display.flip()  # widgets may be animating: send the whole window
        else:
            pygame.display.update(app.live_rects())
        frames += 1
        if on_frame is not None:
            on_frame(app)
    return frames


def run_headless(
    config: SimConfig,
    size: tuple[int, int],
    steps: int | None,
    screenshot: str | None,
    record: str | None,
    frame_ms: int = 200,
) -> int:
    """Step without a window, drawing every frame as the window would; save a PNG and/or a GIF."""
    from .app import App
    from .record import GifRecorder

    # a small recording shows the maps, not a settings column nobody can click in a GIF
    sidebar = not (record and size[0] < RECORD_SIDEBAR_MIN_W)
    app = App(config, size, resizable=False, sidebar=sidebar)
    app.autoplay, app.paused = False, False
    recorder = GifRecorder(record, frame_ms) if record else None
    try:  # (SIGTERM: ``command.main`` set its handler before SDL started, and reports it)
        app.update(0.0)
        if recorder:
            recorder.add(app.draw())
        while not app.snapshot.finished and (steps is None or app.snapshot.step < steps):
            app.runner.request(1)
            app.update(RECORD_DT)
            if recorder:
                recorder.add(app.draw())
        app.draw()
        if screenshot:
            save_png(app.screen, screenshot)
            print(f"wrote {screenshot} (step {app.snapshot.step}, {app.state_word()})")
        if recorder:
            recorder.save()
            print(f"wrote {record} ({recorder.count} pictures, one a step from step 0)")
        if not screenshot and not record:
            print(
                f"step {app.snapshot.step}, {app.state_word()}; "
                "nothing saved (use --screenshot or --record)"
            )
    finally:
        if recorder:
            recorder.discard()  # (after ``save`` nothing is left to drop)
        app.close()
        pygame.quit()
    return 0


def save_png(surface: pygame.Surface, path: str) -> None:
    """Encode the picture in memory (the suffix picks the format), then write it whole
    through a temporary file (``files.replace_file``): pygame's own file writer
    reports no error on a full disk, and would have left an empty file in place of
    the one ``--force`` was replacing."""
    buffer = io.BytesIO()
    try:
        pygame.image.save(surface, buffer, Path(path).name)
        replace_file(path, buffer.getvalue())
    except (pygame.error, OSError) as err:
        raise CslamError(f"cannot write {path}: {getattr(err, 'strerror', None) or err}") from None
