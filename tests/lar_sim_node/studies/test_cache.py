"""The case cache: --resume recomputes nothing that is cached, a changed input only itself."""

from __future__ import annotations

from pathlib import Path

import pytest

from lar_sim_node.studies.base import Case
from lar_sim_node.studies.cache import CaseCache, case_hash
from lar_sim_node.studies.catalog import toy
from lar_sim_node.studies.engine import EngineOptions
from lar_sim_node.studies.runner import RunOptions, run_study


def _cases(marks: Path, seeds: list[int]) -> list[Case]:
    return [toy.make_case(s, 1000, marker_dir=str(marks)) for s in seeds]


def _computed(marks: Path) -> int:
    return len(list(marks.iterdir()))


def _run(out: Path, cases: list[Case], resume: bool, workers: int = 2):
    return run_study(toy.STUDY, RunOptions(out, resume=resume,
                                           engine=EngineOptions(workers=workers)), cases=cases)


def test_resume_after_a_full_run_recomputes_nothing(tmp_path) -> None:
    marks = tmp_path / "marks"
    marks.mkdir()
    cases = _cases(marks, [0, 1, 2, 3])
    first = _run(tmp_path / "out", cases, resume=False)
    assert _computed(marks) == 4 and first.n_cached == 0
    again = _run(tmp_path / "out", cases, resume=True)
    assert _computed(marks) == 4  # nothing computed
    assert all(r.cached for r in again.results.values())
    assert {k: r.values for k, r in again.results.items()} == \
        {k: r.values for k, r in first.results.items()}
    assert "4 from the cache, 0 computed" in (tmp_path / "out" / "report.md").read_text()
    _run(tmp_path / "out", cases, resume=False)  # without --resume: everything again
    assert _computed(marks) == 8


def test_a_changed_seed_invalidates_only_that_case(tmp_path) -> None:
    marks = tmp_path / "marks"
    marks.mkdir()
    _run(tmp_path / "out", _cases(marks, [0, 1, 2]), resume=False)
    cases = _cases(marks, [0, 1, 2])
    cases[2] = Case(**{**cases[2].__dict__, "seed": 5})  # same key, another seed
    run = _run(tmp_path / "out", cases, resume=True)
    assert _computed(marks) == 4
    assert [r.cached for r in run.results.values()] == [True, True, False]
    assert run.results["seed2"].values == toy.run_case(toy.make_case(5, 1000))


def test_an_interrupted_run_keeps_its_finished_cases(tmp_path) -> None:
    marks = tmp_path / "marks"
    marks.mkdir()
    cases = _cases(marks, [0, 1, 2])
    broken = [cases[0], toy.make_case(1, 1000, marker_dir=str(marks), fail="interrupt"), cases[2]]
    with pytest.raises(KeyboardInterrupt):
        _run(tmp_path / "out", broken, resume=False, workers=1)
    assert CaseCache(tmp_path / "out").get(cases[0], case_hash(cases[0])) is not None
    before = _computed(marks)
    run = _run(tmp_path / "out", cases, resume=True, workers=1)
    assert run.results["seed0"].cached and not run.results["seed1"].cached
    assert _computed(marks) == before + 2  # seed1 and seed2 only


def test_case_hash_covers_the_inputs_and_the_code() -> None:
    base = Case("s", "k", scenario="calm", seed=1, duration_s=10.0)
    h = case_hash(base)
    assert h == case_hash(Case("s", "k", scenario="calm", seed=1, duration_s=10.0))
    assert len(h) == 24
    others = [Case("s", "k", scenario="calm", seed=2, duration_s=10.0),
              Case("s", "k", scenario="calm", seed=1, duration_s=20.0),
              Case("s", "k", scenario="calm", overrides=("wind.speed_mps=3.0",), seed=1,
                   duration_s=10.0),
              Case("s", "k", scenario="symmetric", seed=1, duration_s=10.0),
              Case("s", "k", scenario="calm", seed=1, duration_s=10.0, options=(("a", 1),))]
    assert len({h, *(case_hash(c) for c in others)}) == 6
    assert case_hash(base, code="0.1.0+src.other") != h


def test_an_override_equal_to_the_file_value_keeps_the_hash() -> None:
    """The key is the resolved scenario, not the override text."""
    from lar_sim_node.config.loader import load_scenario
    from lar_sim_node.studies.cache import _resolved_scenario

    speed = load_scenario("calm").wind.speed  # [m/s], the file's wind.speed_mps
    same = Case("s", "k", scenario="calm", overrides=(f"wind.speed_mps={speed}",))
    assert case_hash(same) != case_hash(Case("s", "k", scenario="calm"))  # the text is a field
    assert _resolved_scenario("calm", ()) == \
        _resolved_scenario("calm", (f"wind.speed_mps={speed}",))
    assert _resolved_scenario("calm", ()) != _resolved_scenario("calm", ("wind.speed_mps=4.0",))
