"""The writers of a study run: ``report.md``, ``result.json`` and the studies index.

``report.md`` reads like a results section: the verdict and headline, one table per
:class:`~lar_sim_node.studies.base.ReportTable` with the columns

    quantity | unit | ours (± 95 %) | thesis | Δ | kind | verdict | note

(``Δ`` = ours/thesis − 1; a *self-consistency* row never has one, and its reference —
data this project generated, or a thesis number shown for orientation — is printed in
parentheses), the figures, the failed cases with their errors, and how the run was made.
``result.json`` holds every row and the provenance (project version, git commit, code
hash, scenario file hashes, overrides, seeds, engine, workers, wall times per case).
:func:`write_index` turns the ``result.json`` files of a runs folder into
``docs/studies.md``: one line per study with its headline and verdict.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from lar_sim_node.io.jsonable import to_jsonable, with_version
from lar_sim_node.studies.base import ReportTable, Row, RowKind, Study, StudyReport
from lar_sim_node.studies.provenance import git_commit, project_version, scenario_files, system_info
from lar_sim_node.studies.records import StudyRun

__all__ = ["format_row", "render_markdown", "render_table", "result_document",
           "write_index", "write_report"]

COLUMNS = ("quantity", "unit", "ours (± 95 %)", "thesis", "Δ", "kind", "verdict", "note")


def _num(x: float | None) -> str:
    if x is None or not math.isfinite(x):
        return "—"
    return f"{x:.4g}"


def _cell(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def format_row(row: Row) -> list[str]:
    """The eight cells of one row (see :data:`COLUMNS`)."""
    ours = _num(row.ours)
    if row.ci95 is not None and math.isfinite(row.ours):
        lo, hi = row.ci95
        half = 0.5 * (hi - lo)
        centred = math.isclose(0.5 * (lo + hi), row.ours, rel_tol=1e-9, abs_tol=1e-12)
        ours += f" ± {half:.2g}" if centred else f" [{_num(lo)}, {_num(hi)}]"
    if row.kind is RowKind.SELF_CONSISTENCY:
        ref = f"({_num(row.reference)})" if row.reference is not None else "—"
        delta = "—"
    else:
        ref = _num(row.reference)
        d = row.delta
        delta = "—" if d is None or not math.isfinite(d) else f"{100.0 * d:+.1f} %"
    return [_cell(row.label), _cell(row.unit), ours, ref, delta, row.kind.value,
            row.verdict.value, _cell(row.note)]


def render_table(table: ReportTable) -> str:
    """One table as Markdown (title, caption, header and rows)."""
    lines = [f"## {table.title}", ""]
    if table.caption:
        lines += [table.caption, ""]
    lines.append("| " + " | ".join(COLUMNS) + " |")
    lines.append("|" + "|".join("---" for _ in COLUMNS) + "|")
    lines += ["| " + " | ".join(format_row(r)) + " |" for r in table.rows]
    if any(r.kind is RowKind.SELF_CONSISTENCY and r.reference is not None for r in table.rows):
        lines += ["", "(x): the reference of a self-consistency row (data this project "
                      "generated, or a thesis number for orientation); no Δ is computed."]
    return "\n".join(lines)


def _figure_name(path: Path, out_dir: Path) -> str:
    p = Path(path)
    try:
        return p.resolve().relative_to(out_dir.resolve()).as_posix()
    except ValueError:
        return str(p)


def render_markdown(run: StudyRun) -> str:
    """The whole ``report.md`` of a run."""
    s, rep, out = run.study, run.report, Path(run.options.out_dir)
    lines = [f"# {s.title}", "",
             f"Study `{s.id}` · reproduces {', '.join(s.reproduces) or '—'} · "
             f"verdict **{rep.verdict.value}**", ""]
    if rep.headline:
        lines += [rep.headline, ""]
    for t in rep.tables:
        lines += [render_table(t), ""]
    if rep.figures:
        lines += ["## Figures", ""]
        lines += [f"![{Path(f).stem}]({_figure_name(f, out)})" for f in rep.figures]
        lines.append("")
    if rep.notes:
        lines += ["## Notes", ""] + [f"- {_cell(n)}" for n in rep.notes] + [""]
    lines += ["## Failed cases", ""]
    if run.failed:
        lines += ["| case | error |", "|---|---|"]
        lines += [f"| {_cell(r.case.key)} | {_cell(r.error or '')} |" for r in run.failed]
    else:
        lines.append("None.")
    o = run.options
    lines += ["", "## Run", "",
              f"{len(run.cases)} cases ({run.n_cached} from the cache, "
              f"{len(run.cases) - run.n_cached} computed{'' if o.resume else ', no --resume'}), "
              f"{run.seeds} seeds{' (--fast)' if o.fast else ''}, engine "
              f"{o.engine.describe()}, wall time {run.wall_s:.1f} s, started {run.started_utc}; "
              f"code {run.code}, commit {git_commit()}. Provenance: `result.json`.", ""]
    return "\n".join(lines)


def _row_json(row: Row) -> dict[str, Any]:
    return {"label": row.label, "unit": row.unit, "ours": row.ours,
            "ci95": list(row.ci95) if row.ci95 is not None else None,
            "reference": row.reference, "delta": row.delta, "kind": row.kind.value,
            "verdict": row.verdict.value, "note": row.note}


def _report_json(rep: StudyReport, out: Path) -> dict[str, Any]:
    return {"verdict": rep.verdict.value, "headline": rep.headline, "notes": list(rep.notes),
            "figures": [_figure_name(f, out) for f in rep.figures],
            "tables": [{"title": t.title, "caption": t.caption,
                        "rows": [_row_json(r) for r in t.rows]} for t in rep.tables]}


def result_document(run: StudyRun) -> dict[str, Any]:
    """``result.json``: every row and the provenance of the run (strict JSON values)."""
    s, o = run.study, run.options
    files: dict[str, str] = {}
    for sc in sorted({c.scenario for c in run.cases}):
        files.update(scenario_files(sc))
    cases = [{"key": c.key, "scenario": c.scenario, "overrides": list(c.overrides),
              "controller": c.controller, "seed": c.seed, "duration_s": c.duration_s,
              "options": {k: v for k, v in c.options}, "hash": run.hashes.get(c.key),
              "wall_s": run.results[c.key].wall_s if c.key in run.results else None,
              "cached": run.results[c.key].cached if c.key in run.results else None,
              "error": run.results[c.key].error if c.key in run.results else "not run"}
             for c in run.cases]
    doc = {"study": s.id, "title": s.title, "reproduces": list(s.reproduces),
           **_report_json(run.report, Path(o.out_dir)),
           "failed": [{"key": r.case.key, "error": r.error} for r in run.failed],
           "provenance": {
               "project_version": project_version(), "git_commit": git_commit(),
               "code_version": run.code, "scenario_files": files,
               "seeds": run.seeds, "fast": o.fast, "resume": o.resume,
               "engine": o.engine.kind.value, "workers": o.engine.n_workers,
               "address": o.engine.address, "started_utc": run.started_utc,
               "wall_s": run.wall_s, "system": system_info(), "cases": cases}}
    return to_jsonable(with_version(doc))  # type: ignore[return-value]


def write_report(run: StudyRun) -> tuple[Path, Path]:
    """Write ``report.md`` and ``result.json`` into the run's folder; returns both paths."""
    out = Path(run.options.out_dir)
    md, js = out / "report.md", out / "result.json"
    md.write_text(render_markdown(run), encoding="utf-8")
    js.write_text(json.dumps(result_document(run), indent=1, allow_nan=False) + "\n",
                  encoding="utf-8")
    return md, js


def write_index(runs_root: Path, studies: Sequence[Study], target: Path) -> str:
    """Write the studies index (``docs/studies.md``) from ``<runs_root>/<id>/result.json``.

    One line per study of ``studies`` (those without a result say "not run"), then any
    other result found. Returns the Markdown written.
    """
    found: dict[str, dict[str, Any]] = {}
    for p in sorted(Path(runs_root).glob("*/result.json")):
        try:
            doc = json.loads(p.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        if isinstance(doc, dict) and "study" in doc:
            found[str(doc["study"])] = {**doc, "_dir": p.parent}
    lines = ["# Studies", "",
             "Generated by `lar study index` from the `result.json` files of a run "
             "(`lar study run --all`); do not edit. Each study's `report.md` has its "
             "tables, figures and failed cases. Verdicts: REPRODUCED / PARTIAL / DIFFERS / "
             "MISSING INPUT; self-consistency rows (against data this project generated, or "
             "our model against itself) never count as reproduction; SELF-CONSISTENT: every "
             "row of the study is self-consistency and agrees.", "",
             "| study | reproduces | verdict | headline | seeds | engine | wall time | report |",
             "|---|---|---|---|---|---|---|---|"]
    order = [s.id for s in studies] + sorted(set(found) - {s.id for s in studies})
    titles = {s.id: s for s in studies}
    for sid in order:
        doc = found.get(sid)
        if doc is None:
            st = titles[sid]
            lines.append(f"| `{sid}` | {', '.join(st.reproduces) or '—'} | not run | "
                         f"{_cell(st.title)} | — | — | — | — |")
            continue
        prov = doc.get("provenance", {})
        failed = len(doc.get("failed", []))
        verdict = str(doc.get("verdict", "?")) + (f" ({failed} failed)" if failed else "")
        wall = prov.get("wall_s")
        report = Path(doc["_dir"]) / "report.md"
        link = Path(os.path.relpath(report.resolve(), target.resolve().parent)).as_posix()
        lines.append(f"| `{sid}` | {', '.join(doc.get('reproduces', [])) or '—'} | "
                     f"{verdict} | {_cell(doc.get('headline', '') or doc.get('title', ''))} | "
                     f"{prov.get('seeds', '—')}{' fast' if prov.get('fast') else ''} | "
                     f"{prov.get('engine', '—')}×{prov.get('workers', '—')} | "
                     f"{_num(wall)} s | [{link}]({link}) |")
    text = "\n".join(lines) + "\n"
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(text, encoding="utf-8")
    return text
