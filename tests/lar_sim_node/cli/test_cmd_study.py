"""``lar study``: list, run, index; every user error one line with exit status 2."""

from __future__ import annotations

import socket

import pytest

from lar_sim_node.cli import main
from lar_sim_node.studies import catalog
from lar_sim_node.studies.catalog import toy


@pytest.fixture
def with_toy(monkeypatch):
    monkeypatch.setattr(catalog, "STUDIES", (toy.STUDY,))


def _one_line_error(capsys, argv: list[str], match: str) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert match in err


def test_list_names_the_studies(with_toy, capsys) -> None:
    assert main(["study", "list"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].split() == ["id", "title", "reproduces", "speed", "seeds"]
    assert out[1].startswith("toy ") and out[1].split()[-2:] == ["fast", "4"]


def test_run_writes_a_report_and_resume_uses_the_cache(with_toy, tmp_path, capsys) -> None:
    argv = ["study", "run", "toy", "--seeds", "3", "--workers", "1", "--out", str(tmp_path)]
    assert main(argv) == 0
    assert "toy: SELF-CONSISTENT (3 cases, 0 cached, 0 failed" in capsys.readouterr().out
    assert main([*argv, "--resume"]) == 0
    assert "(3 cases, 3 cached, 0 failed" in capsys.readouterr().out
    assert (tmp_path / "report.md").is_file() and (tmp_path / "result.json").is_file()


def test_run_all_fast_writes_each_study_and_the_index(with_toy, tmp_path, capsys) -> None:
    assert main(["study", "run", "--all", "--fast", "--seeds", "2", "--workers", "1",
                 "--out", str(tmp_path)]) == 0
    assert (tmp_path / "toy" / "report.md").is_file()
    assert "| `toy` |" in (tmp_path / "index.md").read_text()
    assert main(["study", "index", "--runs", str(tmp_path), "--to",
                 str(tmp_path / "studies.md")]) == 0
    assert "1 studies" in capsys.readouterr().out


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.mark.parametrize(("argv", "match"), [
    (["study", "run", "nosuch"], "unknown study 'nosuch'; known: toy"),
    (["study", "run", "toy", "--seeds", "0"], "--seeds must be >= 1, got 0"),
    (["study", "run", "toy", "--workers", "x"], "--workers must be a whole number"),
    (["study", "run"], "name a study"),
    (["study", "run", "toy", "--all"], "not both"),
    (["study", "run", "toy", "--address", "127.0.0.1:1"], "--address needs --engine ray"),
    (["study", "run", "toy", "--set", "simulation.integrator"], "expected KEY.PATH=VALUE"),
])
def test_user_errors_exit_2_in_one_line(with_toy, capsys, argv, match) -> None:
    _one_line_error(capsys, argv, match)


def test_an_unwritable_out_exits_2(with_toy, tmp_path, capsys) -> None:
    (tmp_path / "file").write_text("")
    _one_line_error(capsys, ["study", "run", "toy", "--out", str(tmp_path / "file" / "sub")],
                    "not writable")


def test_an_unreachable_ray_cluster_exits_2(with_toy, tmp_path, capsys) -> None:
    import ray  # noqa: F401  (an install requirement: missing, the test fails)
    _one_line_error(capsys, ["study", "run", "toy", "--engine", "ray", "--address",
                             f"127.0.0.1:{_closed_port()}", "--out", str(tmp_path)],
                    "is not reachable")


@pytest.mark.slow
def test_run_all_fast_of_the_catalog_within_five_minutes(tmp_path, capsys) -> None:
    """`lar study run --all --fast`: every fast study of the real catalog, < 5 min on 2 cores."""
    import time

    t0 = time.perf_counter()
    assert main(["study", "run", "--all", "--fast", "--out", str(tmp_path)]) == 0
    wall = time.perf_counter() - t0
    out, err = capsys.readouterr()
    assert "case(s) failed" not in err, out + err
    assert wall < 300.0, f"lar study run --all --fast took {wall:.0f} s"
    for s in catalog.STUDIES:
        if s.fast:
            assert (tmp_path / s.id / "report.md").is_file()
