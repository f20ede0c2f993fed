"""``lar bench cli`` times fresh ``lar`` processes: one figure per command line."""

from __future__ import annotations

from lar_sim_node.bench import startup


def test_bench_cli_reports_min_and_median_per_command_line() -> None:
    out = startup.run(runs=2)
    assert out["runs"] == 2
    names = ["python -c pass", *("lar " + " ".join(a) for a in startup.COMMAND_LINES)]
    assert [k for k in out if k != "runs"] == names
    for name in names:
        fig = out[name]
        assert isinstance(fig, dict)
        assert 0.0 < fig["min_s"] <= fig["median_s"] < 60.0
