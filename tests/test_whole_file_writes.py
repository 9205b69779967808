"""A write that fails (a full disk) leaves the old file whole, never half of the new one:
maps (``maps generate``/``import``) and an experiment's summary, report and plots."""

from __future__ import annotations

import errno

from cslam_game import files
from cslam_game.experiments.summary import write_summary
from tests.helpers import FullDisk, run_cli


def test_a_map_replaced_on_a_full_disk_stays_the_old_map(tmp_path, capsys, monkeypatch):
    out = tmp_path / "maze.txt"
    assert run_cli(capsys, "maps", "generate", "--size", "15", "--perfect", "--out", out)[0] == 0
    old = out.read_bytes()
    monkeypatch.setattr(files, "_write", FullDisk(100))
    code, _, err = run_cli(
        capsys,
        "maps",
        "generate",
        "--size",
        "41",
        "--perfect",
        "--seed",
        "3",
        "--out",
        out,
        "--force",
    )
    assert code == 2 and err.count("\n") == 1 and "no space left" in err.lower()
    assert out.read_bytes() == old
    assert sorted(p.name for p in tmp_path.iterdir()) == ["maze.txt"]  # no temporary left


def test_a_new_map_on_a_full_disk_leaves_no_file(tmp_path, capsys, monkeypatch):
    source = tmp_path / "in.map"
    source.write_text("type octile\nheight 3\nwidth 4\nmap\n@@@@\n@..@\n@@@@\n")
    monkeypatch.setattr(files, "_write", FullDisk(5))
    code, _, err = run_cli(capsys, "maps", "import", source, "--out", tmp_path / "out.txt")
    assert code == 2 and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.map"]


def test_a_summary_rewritten_on_a_full_disk_stays_the_old_one(tmp_path, monkeypatch):
    path = tmp_path / "summary.csv"
    path.write_text("the old summary\n")
    monkeypatch.setattr(files, "_write", FullDisk(3))
    try:
        write_summary(path, [])
    except OSError as err:
        assert err.errno == errno.ENOSPC
    else:
        raise AssertionError("the full disk was not reported")
    assert path.read_text() == "the old summary\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["summary.csv"]


def test_replace_file_writes_text_and_bytes_whole(tmp_path):
    path = tmp_path / "f.txt"
    files.replace_file(path, "é\n" * 10_000)
    assert path.read_text(encoding="utf-8") == "é\n" * 10_000
    files.replace_file(path, b"\x00\x01")
    assert path.read_bytes() == b"\x00\x01"


def test_a_name_as_long_as_the_file_system_allows_is_replaced_whole(tmp_path):
    path = tmp_path / ("m" * 251 + ".txt")  # 255 bytes: NAME_MAX
    files.replace_file(path, "a map\n")
    assert path.read_text() == "a map\n" and [p.name for p in tmp_path.iterdir()] == [path.name]
