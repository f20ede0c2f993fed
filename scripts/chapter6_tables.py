#!/usr/bin/env python3
"""Thin wrapper: run the ``chapter6-core`` (and ``bounce``) studies in this process and
write their per-case numbers to a JSON file.

The studies are the source of truth (``src/lar_sim_node/studies/catalog/``); prefer
``lar study run chapter6-core`` (report with ours | thesis | Δ | verdict, ensembles over
seeds, the engine's process pool and cache). This script exists for the old
``docs/chapter6_results.json`` workflow only.

Usage: ``.venv/bin/python scripts/chapter6_tables.py [--fast] [--seeds N]
[--only chapter6-core|bounce] [--out FILE.json]``
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from lar_sim_node.studies.base import CaseResult
from lar_sim_node.studies.catalog import get_study

ROOT = Path(__file__).resolve().parents[1]


def run_study(study_id: str, seeds: int, fast: bool) -> dict[str, object]:
    """Every case of the study, sequentially; a failure is recorded and the rest go on."""
    study = get_study(study_id)
    out: dict[str, object] = {}
    for case in study.cases(seeds, fast):
        try:
            out[case.key] = CaseResult(case, study.run_case(case)).values
        except Exception as exc:  # recorded, like the engine does
            out[case.key] = {"error": f"{type(exc).__name__}: {exc}"}
        print(f"  {study_id} {case.key}: done", file=sys.stderr, flush=True)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fast", action="store_true")
    ap.add_argument("--seeds", type=int, default=1)
    ap.add_argument("--only", choices=["chapter6-core", "bounce"])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "chapter6_results.json")
    args = ap.parse_args(argv)
    res = json.loads(args.out.read_text()) if args.out.exists() else {}
    for sid in ("bounce", "chapter6-core"):
        if args.only in (None, sid):
            res[f"study:{sid}"] = run_study(sid, args.seeds, args.fast)
    args.out.write_text(json.dumps(res, indent=1, default=float))
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
