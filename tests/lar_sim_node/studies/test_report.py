"""The report writers: table cells, no Δ for self-consistency, provenance, the index."""

from __future__ import annotations

import json

from lar_sim_node import version
from lar_sim_node.config.search import shipped_config_dir
from lar_sim_node.studies.base import ReportTable, Row, RowKind, StudyReport, Verdict
from lar_sim_node.studies.catalog import toy
from lar_sim_node.studies.engine import EngineOptions
from lar_sim_node.studies.provenance import file_sha256, scenario_files
from lar_sim_node.studies.report import format_row, render_table, write_index
from lar_sim_node.studies.runner import RunOptions, run_study

SIM = Row("f", "Hz", 0.11, RowKind.THESIS_SIMULATION, Verdict.PARTIAL, reference=0.10,
          note="tol 5 %")
SELF = Row("σz", "mm", 12.0, RowKind.SELF_CONSISTENCY, Verdict.REPRODUCED,
           ci95=(11.0, 13.0), reference=10.0, note="vs synthetic")


def test_a_thesis_row_prints_its_delta() -> None:
    cells = format_row(SIM)
    assert cells == ["f", "Hz", "0.11", "0.1", "+10.0 %", "thesis simulation", "PARTIAL",
                     "tol 5 %"]


def test_a_self_consistency_row_never_prints_a_delta() -> None:
    cells = format_row(SELF)
    assert cells[2] == "12 ± 1"  # the 95 % half-width
    assert cells[3] == "(10)" and cells[4] == "—"
    assert SELF.delta is None
    md = render_table(ReportTable("Table 4.3", (SIM, SELF)))
    self_line = next(line for line in md.splitlines() if line.startswith("| σz"))
    assert "%" not in self_line and "self-consistency" in self_line
    assert "no Δ is computed" in md


def test_an_asymmetric_interval_and_missing_reference() -> None:
    row = Row("x", "m", 1.0, RowKind.VALIDATION, Verdict.MISSING_INPUT, ci95=(0.5, 2.0))
    assert format_row(row)[2:5] == ["1 [0.5, 2]", "—", "—"]


def test_the_study_verdict_never_counts_self_consistency_as_reproduction() -> None:
    def report(*rows: Row) -> StudyReport:
        return StudyReport((ReportTable("t", rows),))

    def self_row(verdict: Verdict) -> Row:
        return Row("s", "-", 1.0, RowKind.SELF_CONSISTENCY, verdict)

    sim_ok = Row("f", "Hz", 0.1, RowKind.THESIS_SIMULATION, Verdict.REPRODUCED, reference=0.1)
    assert report(sim_ok, self_row(Verdict.DIFFERS)).verdict is Verdict.REPRODUCED
    assert report(SIM, SELF).verdict is Verdict.PARTIAL
    assert report(SELF, self_row(Verdict.REPRODUCED)).verdict is Verdict.SELF_CONSISTENT
    assert report(SELF, self_row(Verdict.DIFFERS)).verdict is Verdict.PARTIAL
    assert report(self_row(Verdict.DIFFERS)).verdict is Verdict.DIFFERS
    assert report(self_row(Verdict.MISSING_INPUT)).verdict is Verdict.MISSING_INPUT
    assert StudyReport(()).verdict is Verdict.MISSING_INPUT
    assert Verdict.SELF_CONSISTENT.value == "SELF-CONSISTENT"


def test_result_json_carries_rows_and_provenance(tmp_path) -> None:
    cases = [toy.make_case(s, 500) for s in range(3)]
    run_study(toy.STUDY, RunOptions(tmp_path, seeds=3, engine=EngineOptions(workers=1)),
              cases=cases)
    doc = json.loads((tmp_path / "result.json").read_text())
    prov = doc["provenance"]
    assert doc["study"] == "toy" and doc["failed"] == []
    assert doc["tables"][0]["rows"][0]["kind"] == "self-consistency"
    assert doc["tables"][0]["rows"][0]["delta"] is None
    assert prov["engine"] == "local" and prov["workers"] == 1 and prov["seeds"] == 3
    assert prov["git_commit"] and prov["code_version"].startswith(prov["project_version"])
    assert doc["lar_sim_version"] == prov["project_version"] == version()
    assert [c["key"] for c in prov["cases"]] == ["seed0", "seed1", "seed2"]
    assert all(c["wall_s"] >= 0 and len(c["hash"]) == 24 for c in prov["cases"])
    assert doc["figures"] == ["sigma.png"] and (tmp_path / "sigma.png").is_file()
    assert "![sigma](sigma.png)" in (tmp_path / "report.md").read_text()


def test_the_index_has_one_line_per_study(tmp_path) -> None:
    run_study(toy.STUDY, RunOptions(tmp_path / "runs" / "toy", engine=EngineOptions(workers=1)),
              cases=[toy.make_case(0, 100)])
    target = tmp_path / "docs" / "studies.md"
    text = write_index(tmp_path / "runs", (toy.STUDY,), target)
    lines = [line for line in text.splitlines() if line.startswith("| `")]
    assert len(lines) == 1 and lines[0].startswith("| `toy` | — | SELF-CONSISTENT |")
    assert "](../runs/toy/report.md)" in lines[0]
    assert target.read_text() == text


def test_scenario_files_are_named_the_same_in_a_checkout_and_an_install(tmp_path) -> None:
    """Shipped files are keyed relative to the package's resources/ (as the published
    result.json files are), a user's scenario by its absolute path."""
    shipped = scenario_files("symmetric")
    assert sorted(shipped) == ["config/aerostats.yaml", "config/environment.yaml",
                               "config/platform.yaml", "config/scenarios/symmetric.yaml",
                               "config/tethers.yaml", "config/winch.yaml"]
    mine = tmp_path / "mine.yaml"
    mine.write_text((shipped_config_dir() / "scenarios" / "calm.yaml").read_text())
    files = scenario_files(str(mine))
    assert files[str(mine.resolve())] == file_sha256(mine)
    assert files["config/tethers.yaml"] == shipped["config/tethers.yaml"]
