"""A failed benchmark run keeps its run folder: the evidence of why it failed.

``lar bench graph`` and ``lar bench soak`` run their graphs in a temporary folder that
is removed when they end; :func:`failed` moves a failed run's folder (node logs,
histories so far) out of it first.
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from lar_sim_node.errors import LarError

__all__ = ["failed"]


def failed(what: str, run_dir: Path, message: str | None) -> LarError:
    """The error of a failed benchmark run, its run folder kept for the evidence.

    The benchmarks run in a temporary folder that is removed when they end; a failed
    run's folder (node logs, histories so far) is moved into a folder of its own that
    stays (``lar-bench-failed-*`` in the temporary directory) and the message names it
    instead of the removed path.
    """
    message = message or "no reason given"
    if not run_dir.is_dir():
        return LarError(f"{what} failed: {message} (it left no run folder)")
    kept = Path(tempfile.mkdtemp(prefix="lar-bench-failed-")) / run_dir.name
    try:
        shutil.move(str(run_dir), str(kept))
    except OSError as exc:
        shutil.rmtree(kept.parent, ignore_errors=True)
        return LarError(f"{what} failed: {message} (its run folder could not be kept: {exc})")
    return LarError(f"{what} failed: {message.replace(str(run_dir), str(kept))} "
                    f"(run folder kept in {kept})")
