"""``lar plot BAG|RUN_DIR [--out PNG]``: the summary picture of a run
(:mod:`lar_sim_node.studies.run_figure`), from any bag of the LAR topics or a run folder.

This module is where the ``lar`` command picks matplotlib's Agg backend (files only, no
display); ``lar run`` and ``lar simulate`` save their ``summary.png`` through
:func:`save_summary_png`.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

__all__ = ["register", "save_summary_png"]


def save_summary_png(series: Any, out: Path) -> Path:
    """Draw :func:`~lar_sim_node.studies.run_figure.summary_figure` of ``series`` into the
    PNG ``out`` (its folder created); returns ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    from lar_sim_node.studies.run_figure import summary_figure

    out.parent.mkdir(parents=True, exist_ok=True)
    summary_figure(series).savefig(out, dpi=100)
    return out


def _plot(args: argparse.Namespace) -> int:
    from lar_sim_node.studies.run_figure import series_from_path

    src = Path(args.source)
    series = series_from_path(src)
    if args.out is not None:
        out = args.out
    elif src.is_dir() and not (src / "metadata.yaml").is_file():
        out = src / "summary.png"  # a run folder
    else:
        out = src.with_suffix("").parent / f"{src.with_suffix('').name}_summary.png"
    print(f"summary: {save_summary_png(series, out)}")
    return 0


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``lar plot``."""
    p = subparsers.add_parser(
        "plot", help="draw the summary picture of a bag or run folder",
        description="Platform x/y/z about the set point, tether tensions, winch payouts and "
                    "aerostat attitude of a run, from a bag (folder or .mcap; any bag of the "
                    "LAR topics) or a run folder of lar run (its plant histories).")
    p.add_argument("source", metavar="BAG|RUN_DIR", help="bag folder, .mcap file or run folder")
    p.add_argument("--out", type=Path, default=None, metavar="PNG",
                   help="output file (default: RUN_DIR/summary.png, or <bag>_summary.png "
                        "beside the bag)")
    p.set_defaults(func=_plot)
