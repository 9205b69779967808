"""The console scripts (``cslam_game.entry``): a Ctrl-C while the command is still being
imported stops like a later one, which needs the package itself to import nothing heavy."""

from __future__ import annotations

import subprocess
import sys

from cslam_game import entry


def test_importing_the_package_imports_no_numpy_until_a_name_is_asked_for():
    code = (
        "import sys, cslam_game; light = 'numpy' not in sys.modules; "
        "from cslam_game import SimConfig, simulate; "
        "print(light, 'numpy' in sys.modules, SimConfig.__name__, simulate.__name__)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["True", "True", "SimConfig", "simulate"]


def test_a_ctrl_c_during_the_commands_import_is_interrupted_not_a_traceback(monkeypatch, capsys):
    def interrupted(name):
        raise KeyboardInterrupt

    monkeypatch.setattr(entry.importlib, "import_module", interrupted)
    assert entry.cslam() == 130 and entry.game() == 130
    assert capsys.readouterr().err == "interrupted\ninterrupted\n"


def test_the_scripts_run_their_commands(monkeypatch, capsys):
    monkeypatch.setattr(sys, "argv", ["cslam", "maps", "list"])
    assert entry.cslam() == 0
    assert "map1" in capsys.readouterr().out
