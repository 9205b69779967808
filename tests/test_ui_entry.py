"""Entry points: `cslam-game` (`entry.game`), `python -m cslam_game`, headless output, bad input."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pygame
import pytest

from cslam_game.ui import modes as app_module
from cslam_game.ui.app import main

ROOT = Path(__file__).resolve().parents[1]


def run_module(*args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT), SDL_VIDEODRIVER="dummy")
    return subprocess.run(
        [sys.executable, "-m", "cslam_game", *args],
        capture_output=True, text=True, env=env, timeout=120, cwd=ROOT,
    )  # fmt: skip


def test_headless_screenshot(tmp_path, capsys):
    out = tmp_path / "out.png"
    code = main(
        ["--headless", "--steps", "4", "--screenshot", str(out), "--map", "map2", "--robots", "3"]
    )
    assert code == 0 and out.is_file()
    assert pygame.image.load(str(out)).get_size() == (1280, 800)
    assert "step 4" in capsys.readouterr().out


def test_headless_record_one_frame_per_step(tmp_path):
    from PIL import Image

    out = tmp_path / "run.gif"
    code = main(
        ["--headless", "--steps", "5", "--record", str(out), "--size", "640x400", "--robots", "2"]
    )
    assert code == 0
    with Image.open(out) as gif:
        assert gif.n_frames == 6  # step 0 and one a step
        assert gif.size == (640, 400)


def test_headless_runs_to_the_end_without_steps(tmp_path, capsys):
    out = tmp_path / "end.png"
    assert main(["--headless", "--screenshot", str(out), "--map", "map1", "--size", "800x500"]) == 0
    assert "finished" in capsys.readouterr().out


@pytest.mark.parametrize(
    "args, message",
    [
        (["--map", "no-such-map"], "no such map"),
        (["--ws", "1"], "ws must be at least 2"),
        (["--ap", "150"], "ap must be from 0 to 100"),
        (["--robots", "500"], "do not fit"),
        (["--steps", "-1"], "--steps"),
        (["--starts", "1,1;2"], "--starts"),
    ],
)
def test_bad_options_exit_2_with_a_message(tmp_path, capsys, args, message):
    code = main(["--headless", "--steps", "1", "--screenshot", str(tmp_path / "x.png"), *args])
    err = capsys.readouterr().err
    assert code == 2 and message in err and "Traceback" not in err
    assert not (tmp_path / "x.png").exists()


def test_bad_map_file_exits_2_naming_line_and_column(tmp_path):
    bad = tmp_path / "bad.txt"
    bad.write_text("#####\n#..?#\n#####\n")
    result = run_module("--headless", "--steps", "1", "--map", str(bad))
    assert result.returncode == 2
    assert "bad.txt:2:4" in result.stderr and "Traceback" not in result.stderr


def test_unknown_option_and_bad_size_exit_2(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--headless", "--frobnicate"])
    assert stop.value.code == 2
    with pytest.raises(SystemExit) as stop:
        main(["--headless", "--size", "big"])
    assert stop.value.code == 2
    assert "WIDTHxHEIGHT" in capsys.readouterr().err
    with pytest.raises(SystemExit) as stop:  # 16000x16000 filled 8 GB
        main(["--headless", "--size", "16000x16000"])
    assert stop.value.code == 2
    assert "window must be at most 7680x4320" in capsys.readouterr().err


@pytest.mark.parametrize(
    "option, name, message",
    [
        ("--screenshot", "missing/x.png", "does not exist"),
        ("--record", "missing/x.gif", "does not exist"),
        ("--record", ".", "is a folder"),
        ("--record", "run.txt", "must end in .gif"),
        ("--record", "run", "must end in .gif"),
        ("--screenshot", "shot.gif", "must end in .png"),
    ],
)
def test_unwritable_output_exits_2_before_running(
    tmp_path, capsys, monkeypatch, option, name, message
):
    """Checked before the run: a bad output name must not cost the user a whole run."""
    monkeypatch.setattr(app_module, "run_headless", lambda *a: pytest.fail("ran anyway"))
    code = main(["--headless", "--steps", "1", option, str(tmp_path / name)])
    err = capsys.readouterr().err
    assert code == 2 and message in err and "Traceback" not in err


@pytest.mark.parametrize("option, name", [("--screenshot", "shot.png"), ("--record", "run.gif")])
def test_an_existing_output_is_kept_without_force(tmp_path, capsys, monkeypatch, option, name):
    """A rerun must not lose an earlier shot or recording unless the user says so."""
    out = tmp_path / name
    out.write_bytes(b"earlier")
    monkeypatch.setattr(app_module, "run_headless", lambda *a: pytest.fail("ran anyway"))
    code = main(["--headless", "--steps", "1", option, str(out)])
    err = capsys.readouterr().err
    assert code == 2 and "exists; add --force to overwrite" in err and option in err
    assert out.read_bytes() == b"earlier"


def test_force_overwrites_an_existing_screenshot(tmp_path):
    out = tmp_path / "shot.png"
    out.write_bytes(b"earlier")
    args = ["--headless", "--steps", "1", "--screenshot", str(out), "--size", "640x400"]
    assert main([*args, "--force"]) == 0
    assert pygame.image.load(str(out)).get_size() == (640, 400)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["shot.png"]  # no temporary left


@pytest.mark.parametrize("args", [["--frame-ms", "0"], ["--frame-ms", "-5"], ["--fps", "-1"]])
def test_bad_frame_times_exit_2(capsys, monkeypatch, args):
    monkeypatch.setattr(app_module, "run_headless", lambda *a: pytest.fail("ran anyway"))
    assert main(["--headless", "--steps", "1", *args]) == 2
    assert args[0] in capsys.readouterr().err


def test_python_dash_m_cslam_game(tmp_path):
    out = tmp_path / "m.png"
    result = run_module("--headless", "--steps", "2", "--screenshot", str(out), "--size", "640x400")
    assert result.returncode == 0, result.stderr
    assert out.is_file() and "pygame-ce" not in result.stdout


def test_help_lists_the_keys_and_the_run_options():
    result = run_module("--help")
    assert result.returncode == 0
    for word in ("--robots", "--ws", "--ap", "--strategy", "--landmarks", "--headless", "Space"):
        assert word in result.stdout


def test_console_script_is_declared():
    text = (ROOT / "pyproject.toml").read_text()
    assert 'cslam-game = "cslam_game.entry:game"' in text
    assert 'cslam = "cslam_game.entry:cslam"' in text


def test_console_script_runs_when_installed(tmp_path):
    script = Path(sys.executable).parent / "cslam-game"
    if not script.exists():
        pytest.skip("package not installed (pip install -e .)")
    out = tmp_path / "c.png"
    env = dict(os.environ, SDL_VIDEODRIVER="dummy")
    args = [
        str(script),
        "--headless",
        "--steps",
        "1",
        "--screenshot",
        str(out),
        "--size",
        "640x400",
    ]
    result = subprocess.run(args, capture_output=True, text=True, env=env, timeout=120)
    assert result.returncode == 0, result.stderr
    assert out.is_file()


def test_window_loop_plays_in_a_thread_and_quits_on_close():
    from cslam_game.config import SimConfig
    from cslam_game.ui.app import App
    from cslam_game.ui.modes import QUIET_FRAMES, run_loop

    app = App(SimConfig(map="map1"), (800, 500), threaded=True)
    try:
        app.toggle_pause()
        frames = 0
        for _ in range(40):  # the worker thread shares the GIL with the loop: give it time
            frames += run_loop(app, 60, seconds=0.25)
            if frames > QUIET_FRAMES and app.snapshot.step > 0:
                break
        assert frames > QUIET_FRAMES and app.snapshot.step > 0  # the worker stepped meanwhile
        pygame.event.post(pygame.event.Event(pygame.QUIT))
        run_loop(app, 0, seconds=5)
        assert not app.running
    finally:
        app.close()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--frame-ms", "655360", "--record", "x.gif"], "at most 655350"),
        (["--screenshot", "n" * 300 + ".png"], "this file system allows at most"),
        (["--record", "/proc/cslam-test.gif"], "cannot write there"),
    ],
)
def test_bad_output_is_one_line_and_exit_2_before_the_run(
    tmp_path, capsys, monkeypatch, args, message
):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(app_module, "run_headless", lambda *a: pytest.fail("ran anyway"))
    code = main(["--headless", "--steps", "1", *args])
    err = capsys.readouterr().err
    assert code == 2 and message in err and err.count("\n") == 1 and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []  # the probe left nothing behind


def _default_ctrl_c() -> None:
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)


def headless_stopped(tmp_path, sig, after: float, *extra: str):
    """A long headless recording over an older GIF, sent ``sig`` ``after`` seconds in:
    (exit code, stderr); the older GIF must be intact and no temporary file left."""
    import time

    env = dict(os.environ, SDL_VIDEODRIVER="dummy", PYTHONPATH=str(ROOT))
    out = tmp_path / "run.gif"
    out.write_bytes(b"older")
    args = [sys.executable, "-m", "cslam_game", "--headless", "--map", "maze121", "--robots", "16",
            "--record", str(out), "--force", "--size", "640x400", *extra]  # fmt: skip
    proc = subprocess.Popen(  # Ctrl-C's default back (a background job starts with it ignored)
        args, env=env, stderr=subprocess.PIPE, text=True, preexec_fn=_default_ctrl_c
    )
    time.sleep(after)
    proc.send_signal(sig)
    try:
        _, err = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        pytest.fail(f"signal {sig} ignored")
    assert out.read_bytes() == b"older" and [p.name for p in tmp_path.iterdir()] == ["run.gif"]
    assert "Traceback" not in err
    return proc.returncode, err


@pytest.mark.parametrize("after", [0.4, 1.0, 4.0])
def test_headless_stops_cleanly_on_sigterm_from_the_start(tmp_path, after):
    """SIGTERM while the game starts (SDL would take it for a quit event nobody reads
    headless: the run went on to the end) or later: stopped, nothing saved."""
    import signal

    code, err = headless_stopped(tmp_path, signal.SIGTERM, after)
    assert code == 143 and "stopped (SIGTERM); nothing" in err


def test_headless_ctrl_c_says_interrupted(tmp_path):
    import signal

    code, err = headless_stopped(tmp_path, signal.SIGINT, 4.0)
    assert code == 130 and "interrupted" in err


def test_a_full_disk_keeps_the_old_screenshot_and_says_so(tmp_path, monkeypatch, capsys):
    """pygame's own file writer reported nothing on a full disk and left an empty file
    in place of the old one."""
    from cslam_game import files
    from tests.helpers import FullDisk

    out = tmp_path / "shot.png"
    out.write_bytes(b"older")
    monkeypatch.setattr(files, "_write", FullDisk(100))
    code = main(["--headless", "--steps", "1", "--screenshot", str(out), "--force"])
    err = capsys.readouterr().err
    assert code == 2 and "cannot write" in err and "No space left on device" in err
    assert out.read_bytes() == b"older" and [p.name for p in tmp_path.iterdir()] == ["shot.png"]


def test_both_outputs_existing_are_named_in_one_message(tmp_path, capsys, monkeypatch):
    shot, gif = tmp_path / "a.png", tmp_path / "b.gif"
    shot.write_bytes(b"a")
    gif.write_bytes(b"b")
    monkeypatch.setattr(app_module, "run_headless", lambda *a: pytest.fail("ran anyway"))
    assert main(["--screenshot", str(shot), "--record", str(gif)]) == 2
    err = capsys.readouterr().err
    assert f"--screenshot {shot} and --record {gif}: exist; add --force" in err


def test_a_window_without_a_display_says_so_and_exits_2(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env.pop("SDL_VIDEODRIVER", None)
    env["PYTHONPATH"] = str(ROOT)
    result = subprocess.run(
        [sys.executable, "-m", "cslam_game", "--map", "map1"],
        env=env, capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert result.returncode == 2, result.stderr
    assert "no display" in result.stderr and result.stderr.count("\n") == 1


def test_paused_and_idle_the_loop_stops_drawing():
    """Paused, no input: after QUIET_FRAMES nothing changes, so nothing is drawn again."""
    from cslam_game.config import SimConfig
    from cslam_game.ui.app import App
    from cslam_game.ui.modes import IDLE_FPS, QUIET_FRAMES, run_loop

    app = App(SimConfig(map="map1"), (800, 500), threaded=True)
    try:
        app.banner = None
        frames = run_loop(app, 60, seconds=3.0)
        assert frames < 2 * QUIET_FRAMES  # the first frames and changes, then none (60 fps: 180)
        app.step_once()  # a change is drawn at once
        more = run_loop(app, 60, seconds=1.0)
        assert 1 <= more < 2 * QUIET_FRAMES
        assert IDLE_FPS <= 20
    finally:
        app.close()


def test_a_small_recording_shows_the_maps_not_the_settings_column(tmp_path):
    import numpy as np
    from PIL import Image

    from cslam_game.ui import palette

    out = tmp_path / "run.gif"
    assert main(["--map", "map1", "--steps", "3", "--size", "640x400", "--record", str(out)]) == 0
    frame = np.asarray(Image.open(out).convert("RGB")).astype(int)
    left = frame[60:300, 10:240]  # where the settings widgets would be
    wall = np.abs(left - np.array(palette.WALL)).max(axis=2) <= 12
    assert wall.mean() > 0.2  # the true map's walls fill the left of the frame


@pytest.mark.parametrize("signalled, code, said", [("term", 143, "stopped (SIGTERM)"),
                                                   ("int", 130, "interrupted")])  # fmt: skip
def test_a_signal_inside_a_compiled_kernel_is_still_that_signal(
    tmp_path, capsys, monkeypatch, signalled, code, said
):
    """numba reports a handler's exception raised inside a kernel as a SystemError with
    the signal's exception as its cause: the game reports the signal, not a traceback."""
    from cslam_game.entry import Terminated

    def kernel_call(*args):
        try:
            raise Terminated if signalled == "term" else KeyboardInterrupt
        except BaseException as err:
            raise SystemError("returned a result with an exception set") from err

    monkeypatch.setattr(app_module, "run_headless", kernel_call)
    assert main(["--headless", "--steps", "1", "--screenshot", str(tmp_path / "x.png")]) == code
    assert said in capsys.readouterr().err

    def real_fault(*args):
        raise SystemError("a real fault")

    monkeypatch.setattr(app_module, "run_headless", real_fault)
    with pytest.raises(SystemError, match="a real fault"):
        main(["--headless", "--steps", "1", "--screenshot", str(tmp_path / "y.png")])
