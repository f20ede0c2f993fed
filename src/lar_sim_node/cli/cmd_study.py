"""``lar study list | run ID [ID ...] | run --all [--fast] | index``: the thesis studies.

``run`` writes ``report.md``, ``result.json``, the figures and the case cache into
``--out`` (default ``runs/studies/ID``; with several studies ``--out`` is the parent and
each study gets ``OUT/ID``). ``--resume`` reuses the cached cases and computes the
missing ones; without it every case is recomputed. ``run`` of several studies ends by
writing ``OUT/index.md``; ``index`` writes ``docs/studies.md`` from the results.
Errors (unknown study, bad ``--seeds``, unwritable ``--out``, Ray not reachable) are
one line, exit status 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from lar_sim_node.cli.args import int_in
from lar_sim_node.errors import LarConfigError

if TYPE_CHECKING:
    from lar_sim_node.studies.base import Study

__all__ = ["register"]

RUNS = Path("runs") / "studies"
"""Default output root (relative to the working directory)."""


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("study", help="run the thesis studies (ours beside the thesis)",
                       description="list the studies, run them (report.md, result.json, "
                                   "figures), or write the index docs/studies.md.")
    ss = p.add_subparsers(dest="study_command", metavar="ACTION")
    ls = ss.add_parser("list", help="id, title, what it reproduces, fast or not")
    ls.set_defaults(func=run_list)
    r = ss.add_parser("run", help="run studies and write their reports")
    r.add_argument("ids", nargs="*", metavar="ID", help="study ids (see 'lar study list')")
    r.add_argument("--all", action="store_true", help="every study (with --fast: the fast ones)")
    r.add_argument("--fast", action="store_true",
                   help="with --all: only the fast studies; every study: its short variant")
    r.add_argument("--seeds", type=int_in(1, 10_000), default=None,
                   help="ensemble size (default: each study's own)")
    r.add_argument("--out", type=Path, default=None,
                   help="output folder (default runs/studies/ID; with several studies the "
                        "parent of OUT/ID)")
    r.add_argument("--resume", action="store_true",
                   help="reuse cached cases, compute only the missing ones")
    r.add_argument("--set", action="append", default=[], dest="overrides", metavar="KEY=VALUE",
                   help="scenario override appended to every case (e.g. "
                        "simulation.integrator=ros2, the batch integrator)")
    r.add_argument("--engine", choices=["local", "ray"], default="local",
                   help="local process pool (default) or Ray")
    r.add_argument("--address", default=None,
                   help="Ray cluster address (HOST:PORT, ray://HOST:PORT, auto); "
                        "default: start a local Ray")
    r.add_argument("--workers", type=int_in(1, 1024), default=None,
                   help="worker processes / Ray CPUs (default: every core)")
    r.set_defaults(func=run_run)
    ix = ss.add_parser("index", help="write docs/studies.md from the results")
    ix.add_argument("--runs", type=Path, default=RUNS, help="runs root (default runs/studies)")
    ix.add_argument("--to", type=Path, default=Path("docs") / "studies.md",
                    help="file to write (default docs/studies.md)")
    ix.set_defaults(func=run_index)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])


def run_list(args: argparse.Namespace) -> int:
    from lar_sim_node.studies import catalog

    rows = [(s.id, s.title, ", ".join(s.reproduces) or "—", "fast" if s.fast else "slow",
             str(s.default_seeds)) for s in catalog.STUDIES]
    if not rows:
        print("no studies in the catalog")
        return 0
    head = ("id", "title", "reproduces", "speed", "seeds")
    widths = [max(len(r[i]) for r in [head, *rows]) for i in range(len(head))]
    for r in [head, *rows]:
        print("  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip())
    return 0


def _selected(args: argparse.Namespace) -> list[Study]:
    from lar_sim_node.studies import catalog

    if args.all and args.ids:
        raise LarConfigError("give study ids or --all, not both")
    if args.address and args.engine != "ray":
        raise LarConfigError("--address needs --engine ray")
    if args.all:
        return [s for s in catalog.STUDIES if s.fast or not args.fast]
    if not args.ids:
        raise LarConfigError("name a study (see 'lar study list') or give --all")
    return [catalog.get_study(i) for i in args.ids]


def run_run(args: argparse.Namespace) -> int:
    from lar_sim_node.config.loader import load_scenario, parse_override
    from lar_sim_node.studies import catalog
    from lar_sim_node.studies.engine import EngineKind, EngineOptions, ray_session
    from lar_sim_node.studies.report import write_index
    from lar_sim_node.studies.runner import RunOptions, check_writable, run_study

    studies = _selected(args)
    for item in args.overrides:  # bad syntax is the user's error before anything runs
        parse_override(item)
    if args.overrides:  # an unknown key or a bad value too (against a shipped scenario)
        load_scenario("symmetric", list(args.overrides))
    if not studies:
        print("no studies to run")
        return 0
    several = args.all or len(studies) > 1
    root: Path = args.out if args.out is not None else RUNS
    outs = {s.id: root / s.id if several or args.out is None else root for s in studies}
    for out in outs.values():  # every folder checked before anything runs
        check_writable(out)
    engine = EngineOptions(EngineKind(args.engine), args.workers, args.address)
    failed = 0
    with ray_session(engine):  # one Ray for every study (no-op for the local pool)
        for s in studies:
            run = run_study(s, RunOptions(outs[s.id], args.seeds, args.fast, args.resume,
                                          engine, tuple(args.overrides)))
            failed += len(run.failed)
            print(f"{s.id}: {run.report.verdict.value} ({len(run.cases)} cases, "
                  f"{run.n_cached} cached, {len(run.failed)} failed, {run.wall_s:.1f} s) "
                  f"-> {outs[s.id] / 'report.md'}")
    if several:
        write_index(root, catalog.STUDIES, root / "index.md")
        print(f"index -> {root / 'index.md'} (docs/studies.md: lar study index --runs {root})")
    if failed:
        print(f"{failed} case(s) failed: see the reports' 'Failed cases'", file=sys.stderr)
    return 0


def run_index(args: argparse.Namespace) -> int:
    from lar_sim_node.studies import catalog
    from lar_sim_node.studies.report import write_index

    try:
        text = write_index(args.runs, catalog.STUDIES, args.to)
    except OSError as exc:
        raise LarConfigError(f"--to {args.to}: cannot write ({exc.strerror or exc})") from None
    n = sum(line.startswith("| `") for line in text.splitlines())
    print(f"{args.to}: {n} studies")
    return 0
