"""Where scenarios are found: the user's directories first, then the ones shipped in the package.

The scenarios, parts, thesis values and reference records ship *inside* the installed
package (``lar_sim_node/resources/config`` and ``lar_sim_node/resources/data``) and are
located with :mod:`importlib.resources`, so a wheel, an sdist or ``pip install git+...``
finds them from any working directory. A user adds directories of their own, searched
before the shipped one in this order:

1. ``--config-dir DIR`` on the command line (repeatable, in the order given);
2. the environment variable ``LAR_CONFIG_PATH`` (directories separated by
   :data:`os.pathsep`, ``:`` on Linux; empty entries are ignored);
3. the shipped ``config/`` of the package.

A user directory is laid out like the shipped one (a ``scenarios/`` folder, optionally its
own five parts files beside it) or is simply a folder of scenario files. A scenario name
found in an earlier directory hides the same name in a later one. A directory that does not
exist is a user error naming where it came from (exit status 2), never silently skipped.
"""

from __future__ import annotations

import atexit
import contextlib
import os
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path

from lar_msgs.errors import shown
from lar_sim_node.errors import LarConfigError

__all__ = [
    "ENV_VAR",
    "SearchDir",
    "scenario_dir",
    "scenario_files",
    "search_dirs",
    "shipped_config_dir",
    "shipped_data_dir",
    "shipped_resources_dir",
    "where_looked",
]

ENV_VAR = "LAR_CONFIG_PATH"
"""Environment variable: extra scenario directories, :data:`os.pathsep`-separated."""

#: files of a config directory that are parts, never scenarios
_PART_NAMES = frozenset({"tethers", "aerostats", "platform", "winch", "environment"})


@cache
def shipped_resources_dir() -> Path:
    """The package's ``resources/`` directory on the file system [path].

    A normal install (wheel, sdist, editable, a checkout on ``PYTHONPATH``) has it as a
    directory already; a zipped install is extracted once, for the life of the process.
    """
    ref = resources.files("lar_sim_node") / "resources"
    if isinstance(ref, Path):
        return ref
    stack = contextlib.ExitStack()  # pragma: no cover - zip imports only
    atexit.register(stack.close)  # pragma: no cover
    return Path(stack.enter_context(resources.as_file(ref)))  # pragma: no cover


def shipped_config_dir() -> Path:
    """The shipped ``config/``: parts files, ``scenarios/`` and ``thesis/values.yaml``."""
    return shipped_resources_dir() / "config"


def shipped_data_dir() -> Path:
    """The shipped ``data/``: the SYNTHETIC reference records (flights, chapter 6)."""
    return shipped_resources_dir() / "data"


@dataclass(frozen=True)
class SearchDir:
    """One directory of the scenario search path and what put it there.

    ``origin`` is ``"--config-dir"``, ``"LAR_CONFIG_PATH"`` or ``"shipped"``.
    """

    path: Path
    origin: str


def search_dirs(config_dirs: Sequence[str | Path] = ()) -> list[SearchDir]:
    """The scenario directories in search order: ``config_dirs``, ``$LAR_CONFIG_PATH``, shipped.

    Raises
    ------
    LarConfigError
        A user directory that does not exist or is not a directory, named with its origin
        (``--config-dir /x: no such directory``).
    """
    env = [e for e in os.environ.get(ENV_VAR, "").split(os.pathsep) if e.strip()]
    out: list[SearchDir] = []
    for origin, entries in (("--config-dir", list(config_dirs)), (ENV_VAR, env)):
        for entry in entries:
            p = Path(entry).expanduser()
            try:
                is_dir = p.is_dir()
            except OSError as exc:  # e.g. a name longer than the file system takes
                is_dir, what = False, f"not a usable path ({exc.strerror})"
            else:
                what = "not a directory" if p.exists() else "no such directory"
            if not is_dir:
                label = f"--config-dir {entry}" if origin == "--config-dir" \
                    else f"{ENV_VAR} entry {shown(entry)}"
                raise LarConfigError(f"{label}: {what}")
            out.append(SearchDir(p.resolve(), origin))
    out.append(SearchDir(shipped_config_dir(), "shipped"))
    return out


def scenario_dir(directory: Path) -> Path:
    """Where the scenario files of a config directory are: ``scenarios/`` if it has one."""
    sub = directory / "scenarios"
    return sub if sub.is_dir() else directory


def scenario_files(directory: Path) -> dict[str, Path]:
    """Scenario name → file of one config directory (``*.yaml`` and ``*.yml``, parts excluded)."""
    d = scenario_dir(directory)
    files = sorted([*d.glob("*.yaml"), *d.glob("*.yml")])
    return {f.stem: f for f in files if f.is_file() and f.stem not in _PART_NAMES}


def where_looked(dirs: Sequence[SearchDir]) -> str:
    """``"searched <dir> (--config-dir, 1 scenario), <dir> (shipped, 9 scenarios)"``."""
    def count(d: SearchDir) -> str:
        n = len(scenario_files(d.path))
        return f"{n} scenario{'s' * (n != 1)}"

    return "searched " + ", ".join(f"{scenario_dir(d.path)} ({d.origin}, {count(d)})"
                                   for d in dirs)
