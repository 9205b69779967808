"""``cslam experiment`` bad input: a scheduler address, a sweep that failed to start, an
option's value; each is one line on stderr and exit code 2, and nothing a user ran is lost."""

from __future__ import annotations

import time

import pytest

from cslam_game.errors import CslamError
from cslam_game.experiments.executors import check_scheduler
from cslam_game.experiments.store import COLUMNS, ResultStore, _line, read_rows
from tests.helpers import run_cli

HEADER = _line(COLUMNS).encode()


def sweep(out, *extra):
    return ["experiment", "sweep", "--maps", "map1", "--robots", "2", "--runs", "2",
            "--out", out, "--no-plots", "--quiet", *extra]  # fmt: skip


def assert_one_line(code: int, err: str, needle: str) -> None:
    assert code == 2, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert needle in err, err


def refusing(error: Exception):
    """A stand-in for ``distributed.Client`` that fails at once, as an unreachable one
    does after its 10 s timeout."""

    def client(*args, **kwargs):
        raise error

    return client


# -- a scheduler address ------------------------------------------------------------


@pytest.mark.parametrize(
    ("address", "needle"),
    [
        ("garbage", "no HOST:PORT"),
        ("tcp://", "no HOST:PORT"),
        ("", "no HOST:PORT"),
        ("foo://x:1", "unknown scheme 'foo'"),
        ("tcp://[::1", "no HOST:PORT (an IPv6 host in brackets"),
        ("tcp://::1:8786", "no HOST:PORT (an IPv6 host in brackets"),
        ("inproc://x", "inproc:// is a scheduler inside one process"),
        ("tcp://127.0.0.1:99999", "port 99999 is not a number from 1 to 65535"),
        ("tcp://127.0.0.1:0", "port 0 is not"),
        ("tcp://host:8786/", "port 8786/ is not"),
    ],
)
def test_a_malformed_scheduler_address_is_one_line(tmp_path, capsys, address, needle):
    """Refused before connecting (no 10 s wait) and before the folder is touched."""
    t0 = time.perf_counter()
    code, _, err = run_cli(capsys, *sweep(tmp_path / "o", "--executor", "dask",
                                          "--scheduler", address))  # fmt: skip
    assert_one_line(code, err, f"--scheduler {address}: {needle}")
    assert time.perf_counter() - t0 < 5
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    "address",
    ["tcp://host:8786", "host:8786", "tls://10.0.0.1:1", "ws://h:1", "wss://h:65535",
     "tcp://[::1]:8786", "[fe80::1]:8786"],
)  # fmt: skip
def test_a_well_formed_scheduler_address_is_kept(address):
    assert check_scheduler(address) == address


def test_tls_without_certificates_is_one_line(tmp_path, capsys):
    """dask itself raises a TypeError deep inside when no TLS context is configured."""
    pytest.importorskip("distributed")
    code, _, err = run_cli(capsys, *sweep(tmp_path / "o", "--executor", "dask",
                                          "--scheduler", "tls://127.0.0.1:1"))  # fmt: skip
    assert_one_line(code, err, "tls:// needs the client's certificates")


@pytest.mark.parametrize("error", [ValueError("odd address"), OSError("connection refused")])
def test_a_scheduler_that_cannot_be_reached_is_one_line(tmp_path, capsys, monkeypatch, error):
    distributed = pytest.importorskip("distributed")
    monkeypatch.setattr(distributed, "Client", refusing(error))
    code, _, err = run_cli(capsys, *sweep(tmp_path / "o", "--executor", "dask",
                                          "--scheduler", "tcp://127.0.0.1:1"))  # fmt: skip
    assert_one_line(code, err, f"--scheduler tcp://127.0.0.1:1: cannot connect ({error})")


# -- a sweep that failed to start -------------------------------------------------------


def test_a_sweep_that_failed_to_start_does_not_block_the_retry(tmp_path, capsys, monkeypatch):
    distributed = pytest.importorskip("distributed")
    monkeypatch.setattr(distributed, "Client", refusing(OSError("connection refused")))
    out = tmp_path / "o"
    argv = sweep(out, "--executor", "dask", "--scheduler", "tcp://127.0.0.1:1")
    for _ in range(2):  # the second attempt hits the same scheduler, not "already exists"
        code, _, err = run_cli(capsys, *argv)
        assert_one_line(code, err, "cannot connect")
    assert (out / "results.csv").read_bytes() == HEADER  # no finished run: nothing to keep
    code, _, err = run_cli(capsys, *sweep(out, "--executor", "serial"))
    assert code == 0, err
    assert len(read_rows(out / "results.csv")) == 2


def test_a_header_only_results_file_is_started_again_without_a_flag(tmp_path):
    path = tmp_path / "results.csv"
    path.write_bytes(HEADER)
    store = ResultStore(path).open()
    store.close()
    assert store.rows == [] and path.read_bytes() == HEADER


@pytest.mark.parametrize(
    "tail",
    [b"map1,2", b"x\n", b"\n"],  # a partial first row, a corrupt one, a blank line
)
def test_a_results_file_with_more_than_the_header_still_needs_resume(tmp_path, tail):
    """Only a file that is exactly the header holds nothing: anything else may be a run."""
    path = tmp_path / "results.csv"
    path.write_bytes(HEADER + tail)
    with pytest.raises(CslamError, match="already exists"):
        ResultStore(path).open()
    assert path.read_bytes() == HEADER + tail


def test_finished_runs_still_need_resume_or_overwrite(tmp_path, capsys):
    out = tmp_path / "o"
    assert run_cli(capsys, *sweep(out, "--executor", "serial"))[0] == 0
    before = (out / "results.csv").read_bytes()
    code, _, err = run_cli(capsys, *sweep(out, "--executor", "serial"))
    assert_one_line(code, err, "already exists: add --resume")
    assert (out / "results.csv").read_bytes() == before


# -- an option's value ------------------------------------------------------------------


def test_a_bad_merge_guard_value_says_on_or_off(tmp_path, capsys):
    code, _, err = run_cli(capsys, *sweep(tmp_path / "o", "--merge-guard", "maybe"))
    assert_one_line(code, err, "argument --merge-guard: expected on or off, got 'maybe'")
    assert "_on_off" not in err and not (tmp_path / "o").exists()


@pytest.mark.parametrize(("text", "guards"), [("on", "True"), ("off", "False"), ("yes", "True")])
def test_merge_guard_on_and_off_still_work(tmp_path, capsys, text, guards):
    out = tmp_path / "o"
    code, _, err = run_cli(capsys, *sweep(out, "--executor", "serial", "--merge-guard", text))
    assert code == 0, err
    assert {r["merge_guard"] for r in read_rows(out / "results.csv")} == {guards}
