"""Where a study's numbers came from: code version, git commit, input file hashes.

A result is only worth keeping with the inputs that made it: :func:`code_version` names
the code (the package version and a hash of every ``.py`` file of our four packages, so
an uncommitted edit changes it too), :func:`git_commit` the checkout, and
:func:`scenario_files` the scenario file and the parts files it is built from, each by
its SHA-256. The cache (:mod:`~lar_sim_node.studies.cache`) keys finished cases on the
same code version, and ``result.json`` (:mod:`~lar_sim_node.studies.report`) records
all of it.
"""

from __future__ import annotations

import hashlib
import os
import platform
import subprocess
import sys
from functools import cache
from pathlib import Path

from lar_sim_node import version
from lar_sim_node.config.loader import default_config_dir, resolve_scenario_path
from lar_sim_node.config.parts import PART_FILES
from lar_sim_node.config.search import shipped_resources_dir
from lar_sim_node.errors import LarConfigError

__all__ = [
    "PACKAGES",
    "code_version",
    "file_sha256",
    "git_commit",
    "project_version",
    "scenario_files",
    "source_root",
    "source_tree_hash",
    "system_info",
]

PACKAGES: tuple[str, ...] = ("lar_msgs", "lar_wind", "lar_controller", "lar_sim_node")
"""Our packages (all under :func:`source_root`): their ``.py`` files make the code hash."""


def source_root() -> Path:
    """The directory holding our packages (``src/`` of a checkout, or site-packages)."""
    return Path(__file__).resolve().parents[2]


def file_sha256(path: str | Path) -> str:
    """SHA-256 (hex) of a file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def project_version() -> str:
    """The installed distribution's version (:func:`lar_sim_node.version`)."""
    return version()


@cache
def source_tree_hash() -> str:
    """SHA-256 (hex) over the relative path and bytes of every ``.py`` file of our packages.

    Computed once per process (~50 ms for the tree); ``__pycache__`` is skipped.
    """
    root = source_root()
    h = hashlib.sha256()
    for pkg in PACKAGES:
        for p in sorted((root / pkg).rglob("*.py")):
            if "__pycache__" in p.parts:
                continue
            h.update(p.relative_to(root).as_posix().encode())
            h.update(b"\0")
            h.update(p.read_bytes())
            h.update(b"\0")
    return h.hexdigest()


def code_version() -> str:
    """``"<version>+src.<first 12 hex of source_tree_hash>"``: what a cached case was made by."""
    return f"{project_version()}+src.{source_tree_hash()[:12]}"


@cache
def git_commit() -> str:
    """``git rev-parse HEAD`` of the checkout holding the sources, ``"unknown"`` otherwise.

    A ``-dirty`` suffix marks uncommitted changes to tracked files (the code hash of
    :func:`code_version` then tells the exact sources).
    """
    cwd = source_root()
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=cwd, capture_output=True,
                              text=True, timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=cwd, capture_output=True, text=True, timeout=10,
                               check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return f"{head}-dirty" if dirty else (head or "unknown")


def _parts_dir(scenario: Path) -> Path | None:
    """The parts directory the loader uses for ``scenario`` (its search order)."""
    for c in (scenario.parent.parent, scenario.parent, default_config_dir()):
        if all((c / f).is_file() for f in PART_FILES):
            return c
    return None


def scenario_files(scenario: str) -> dict[str, str]:
    """SHA-256 of a scenario's file and of the parts files it is built from.

    Parameters
    ----------
    scenario : str
        Scenario name or path (as in :class:`~lar_sim_node.studies.base.Case`); ``""``
        for a case without one.

    Returns
    -------
    dict
        Path → hex digest: a shipped file relative to the package's ``resources/``
        (``config/scenarios/symmetric.yaml``, the same in a checkout and an install), any
        other one relative to the checkout when inside it, else absolute; ``{}`` for no
        scenario; ``{scenario: "missing"}`` when it cannot be resolved.
    """
    if not scenario:
        return {}
    try:
        path = resolve_scenario_path(scenario).resolve()
    except LarConfigError:
        return {scenario: "missing"}
    files = [path]
    parts = _parts_dir(path)
    if parts is not None:
        files += [parts / f for f in PART_FILES]
    shipped, top = shipped_resources_dir().resolve(), source_root().parent
    out: dict[str, str] = {}
    for f in files:
        f = f.resolve()
        base = next((b for b in (shipped, top) if f.is_relative_to(b)), None)
        name = f.relative_to(base).as_posix() if base is not None else str(f)
        out[name] = file_sha256(f)
    return out


def system_info() -> dict[str, object]:
    """Python, platform and CPU count of the machine that ran the study."""
    return {"python": sys.version.split()[0], "platform": platform.platform(),
            "cpus": os.cpu_count() or 1}
