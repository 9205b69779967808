"""File-system trouble with map paths: each a one-line ``MapError`` (API) and exit 2 (CLI)."""

from __future__ import annotations

import errno

import numpy as np
import pytest

from cslam_game import SimConfig, simulate
from cslam_game.cli import main
from cslam_game.core import mapfind
from cslam_game.core.mapfile import load_map, open_map, resolve_map
from cslam_game.errors import MapError

GRID = "#####\n#...#\n#####\n"
FREE = [[False] * 5, [False, True, True, True, False], [False] * 5]


def refusal(name) -> MapError:
    with pytest.raises(MapError) as info:
        open_map(name)
    return info.value


def test_name_longer_than_the_file_system_allows(tmp_path):
    long = "m" * 300
    assert "file name too long" in refusal(long).problem
    assert "file name too long" in refusal(str(tmp_path / long)).problem
    assert "file name too long" in refusal(long + ".map").problem
    with pytest.raises(MapError, match="file name too long"):
        load_map(tmp_path / long)
    with pytest.raises(MapError, match="file name too long"):  # through the API
        simulate(SimConfig(map=long))


def test_symlink_loop_is_named(tmp_path):
    loop = tmp_path / "loop.txt"
    loop.symlink_to(loop)
    assert refusal(loop).problem == "symbolic link loop, not a map file"
    with pytest.raises(MapError, match="symbolic link loop"):
        load_map(loop)


def test_dangling_symlink_names_its_target(tmp_path):
    link = tmp_path / "gone.txt"
    link.symlink_to(tmp_path / "missing.txt")
    assert "symbolic link to the missing" in refusal(link).problem


def test_permission_denied_on_the_folder(tmp_path, monkeypatch):
    """Simulated: the tests may run as root, who may read anything."""
    path = tmp_path / "locked" / "m.txt"

    def denied(p, *args, **kwargs):
        raise PermissionError(errno.EACCES, "Permission denied", str(p))

    monkeypatch.setattr(mapfind.os, "stat", denied)
    err = refusal(path)
    assert err.problem == "permission denied: cannot read the map file or its folder"
    assert str(err) == f"{path}: {err.problem}"


def test_a_line_break_in_a_name_is_quoted_so_the_error_stays_one_line(tmp_path):
    err = refusal(str(tmp_path / "two\nlines.txt"))
    assert "\n" not in str(err) and str(err).startswith("'") and "no such map file" in str(err)
    path = tmp_path / "bad\rname.txt"
    path.write_text("#x#\n")
    with pytest.raises(MapError) as info:
        load_map(path)
    assert str(info.value).startswith(f"{str(path)!r}:1:2: unknown character 'x'")


def test_nul_in_a_name_is_a_map_error():
    assert "NUL" in refusal("map\0one").problem
    with pytest.raises(MapError, match="NUL"):
        load_map("x\0.txt")


@pytest.mark.parametrize(
    "prefix, ending",
    [("", "\r"), ("\ufeff", "\n"), ("\ufeff", "\r\n"), ("", "\r\n")],
    ids=["cr-only", "bom", "bom-crlf", "crlf"],
)
def test_cr_only_line_ends_and_bom_load(tmp_path, prefix, ending):
    path = tmp_path / "m.txt"
    path.write_bytes((prefix + "; note" + ending + GRID.replace("\n", ending)).encode())
    assert load_map(path).free.tolist() == FREE


def test_cr_only_error_points_at_the_right_line(tmp_path):
    path = tmp_path / "m.txt"
    path.write_bytes(b"#####\r#.x.#\r#####\r")
    with pytest.raises(MapError) as info:
        load_map(path)
    assert (info.value.line, info.value.col) == (2, 3)
    path.write_bytes(b"###\r#.#\r#\xe9#\r")
    with pytest.raises(MapError, match="not UTF-8") as info:
        load_map(path)
    assert (info.value.line, info.value.col) == (3, 2)


def test_missing_bare_name_still_lists_known_maps(monkeypatch, tmp_path):
    monkeypatch.setenv("CSLAM_MAPS_DIR", str(tmp_path))
    (tmp_path / "a.txt").write_text(GRID)
    assert refusal("zzz").problem == "no such map; known maps: a"
    assert np.array_equal(open_map("a").free, np.array(FREE))
    assert resolve_map("a.txt") == tmp_path / "a.txt"


@pytest.mark.parametrize("kind", ["long", "loop", "nul"])
def test_cli_says_one_line_and_exits_2(tmp_path, capsys, kind):
    loop = tmp_path / "loop.txt"
    loop.symlink_to(loop)
    name = {"long": "m" * 300, "loop": str(loop), "nul": "a\0b"}[kind]
    assert main(["maps", "check", name]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and err[1] == "1 of 1 maps invalid"  # the map's line, the summary
    assert "Traceback" not in err[0]
    assert main(["run", "--map", name]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("cslam run: error: ")


@pytest.mark.parametrize("action", ["generate", "import"])
def test_out_paths_the_file_system_rejects_are_one_line(tmp_path, capsys, action):
    src = tmp_path / "src.txt"
    src.write_text(GRID)
    argv = {
        "generate": ["maps", "generate", "--size", "9", "--free", "20"],
        "import": ["maps", "import", str(src)],
    }[action]
    afile = tmp_path / "afile"
    afile.write_text("x")
    cases = {
        str(tmp_path / ("m" * 300 + ".txt")): "file name too long for the file system",
        str(tmp_path): "is a directory; give a file name for the map",
        str(afile / "x.txt"): "cannot write map file: Not a directory",
    }
    for out, words in cases.items():
        assert main([*argv, "--out", out, "--force"]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and words in err[0], err
    assert afile.read_text() == "x"
