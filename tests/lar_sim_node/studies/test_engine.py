"""The study engine: same numbers on every engine and worker count; failures isolated.

The toy study (:mod:`lar_sim_node.studies.catalog.toy`) draws seeded normal samples, so
every case's numbers are known exactly from its seed.
"""

from __future__ import annotations

import numpy as np
import pytest

from lar_sim_node.studies.base import Case
from lar_sim_node.studies.catalog import toy
from lar_sim_node.studies.engine import (
    DIED,
    EngineKind,
    EngineOptions,
    execute_case,
    ray_session,
    run_cases,
)
from lar_sim_node.studies.runner import RunOptions, run_study

CASES = [toy.make_case(s, 3000) for s in range(5)]


def _values(results: dict) -> dict:
    return {k: r.values for k, r in results.items()}


def test_execute_case_matches_a_direct_draw() -> None:
    r = execute_case(toy.run_case, toy.make_case(7, 100))
    x = np.random.default_rng(7).standard_normal(100)
    assert r.ok and r.values == {"mean": float(x.mean()), "sigma": float(x.std(ddof=1)), "n": 100}
    assert r.wall_s >= 0.0 and not r.cached


def test_execute_case_records_an_exception_and_a_bad_return() -> None:
    r = execute_case(toy.run_case, toy.make_case(1, fail="raise"))
    assert not r.ok and r.values is None
    assert r.error is not None and r.error.startswith("ValueError: toy case seed1: asked to fail")
    bad = execute_case(lambda c: [1.0], Case("x", "k"))  # type: ignore[arg-type,return-value]
    assert bad.error is not None and "must return a dict, got list" in bad.error
    arr = execute_case(lambda c: {"a": np.arange(3.0), "b": np.float64(2.5)}, Case("x", "k"))
    assert arr.values == {"a": [0.0, 1.0, 2.0], "b": 2.5}


def test_local_pool_equals_one_worker_exactly() -> None:
    pool = run_cases(toy.run_case, CASES, EngineOptions(workers=2))
    one = run_cases(toy.run_case, CASES, EngineOptions(workers=1))
    assert list(pool) == [c.key for c in CASES]  # the order of the cases
    assert _values(pool) == _values(one)
    assert all(r.ok for r in pool.values())


@pytest.mark.parametrize("workers", [1, 2])
def test_raising_and_killed_cases_leave_the_others(tmp_path, workers) -> None:
    cases = [toy.make_case(0), toy.make_case(1, fail="raise"), toy.make_case(2, fail="kill"),
             toy.make_case(3), toy.make_case(4)]
    run = run_study(toy.STUDY, RunOptions(tmp_path, engine=EngineOptions(workers=workers)),
                    cases=cases)
    good = run_cases(toy.run_case, [cases[0], cases[3], cases[4]], EngineOptions(workers=1))
    assert {k: run.results[k].values for k in good} == _values(good)
    assert run.results["seed1"].error.startswith("ValueError")  # type: ignore[union-attr]
    assert run.results["seed2"].error == DIED
    assert [r.case.key for r in run.failed] == ["seed1", "seed2"]
    md = (tmp_path / "report.md").read_text()
    failed = md.split("## Failed cases", 1)[1]
    assert "| seed1 | ValueError: toy case seed1: asked to fail" in failed
    assert f"| seed2 | {DIED} |" in failed
    assert "sample σ" in md  # the aggregation still ran on the three good cases


def test_ray_local_equals_the_local_pool_and_records_a_dead_worker() -> None:
    import ray  # an install requirement: a missing ray fails here, it is not skipped
    opts = EngineOptions(EngineKind.RAY, workers=2)
    local = run_cases(toy.run_case, CASES, EngineOptions(workers=2))
    with ray_session(opts):
        assert ray.is_initialized()
        on_ray = run_cases(toy.run_case, CASES, opts)
        killed = run_cases(toy.run_case, [CASES[0], toy.make_case(1, fail="kill")], opts)
        assert ray.is_initialized()  # run_cases leaves a session's Ray up
    assert not ray.is_initialized()  # the session stops the Ray it started
    assert _values(on_ray) == _values(local)
    assert killed["seed0"].ok and killed["seed0"].values == local["seed0"].values
    assert killed["seed1"].error == DIED


def test_run_options_overrides_reach_every_scenario_case(tmp_path) -> None:
    # `lar study run --set simulation.integrator=ros2`: appended to the cases that load a
    # scenario (and so part of their cache keys), not to the ones that do not
    with_sc = Case(study="toy", key="sc", scenario="symmetric", seed=1,
                   overrides=("wind.speed_mps=4.0",), options=(("n", 50),))
    bare = toy.make_case(2, 50)
    run = run_study(toy.STUDY, RunOptions(tmp_path, engine=EngineOptions(workers=1),
                                          overrides=("simulation.integrator=ros2",)),
                    cases=[with_sc, bare])
    got = {c.key: c.overrides for c in run.cases}
    assert got == {"sc": ("wind.speed_mps=4.0", "simulation.integrator=ros2"), "seed2": ()}
