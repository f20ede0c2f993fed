"""Finished cases on disk, keyed by a hash of everything that makes their numbers.

A case's key (:func:`case_hash`) is the SHA-256 of one canonical JSON document holding

* every :class:`~lar_sim_node.studies.base.Case` field (study, key, scenario, overrides,
  controller, seed, duration, options);
* the *resolved* scenario: the loader's record after the overrides and with the parts
  files merged in (:func:`~lar_sim_node.config.loader.scenario_to_dict`, SI units), so
  an edit to ``config/tethers.yaml`` invalidates every case built on it, while moving the
  checkout does not (the source path is left out); a scenario that does not load is
  keyed by its file's bytes (the case will report the loader's error);
* the code version (:func:`~lar_sim_node.studies.provenance.code_version`: package
  version and a hash of our ``.py`` files);
* for a controller from a ``lar.controllers`` plugin, its distribution and version (a
  new release of the plugin invalidates its cases; built-in cases keep their keys).

Data files a ``run_case`` reads by itself (a flight CSV) are not in the key: a study that
reads one names it in a case option (its path and, if it may change, its hash).

:class:`CaseCache` stores one ``<out>/cases/<hash>.json`` per finished case, written
atomically (temporary file, then :func:`os.replace`) as each case finishes, so Ctrl-C or
a crash keeps every finished case. Only successful cases are stored: a failure is
recomputed by the next ``--resume``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import tempfile
from functools import cache
from pathlib import Path
from typing import Any

from lar_sim_node.config.loader import load_scenario, resolve_scenario_path, scenario_to_dict
from lar_sim_node.errors import LarConfigError
from lar_sim_node.io.jsonable import to_jsonable
from lar_sim_node.studies.base import Case, CaseResult
from lar_sim_node.studies.provenance import code_version, file_sha256

__all__ = ["CaseCache", "case_document", "case_hash", "plain_values"]

HASH_CHARS = 24
"""Hex characters of the SHA-256 kept in a cache file name (96 bits)."""


def plain_values(values: Any) -> Any:
    """A case's numbers as plain JSON values, exactly as they will read back from the cache.

    NumPy arrays and scalars become lists and Python numbers, tuples lists; NaN and ±inf
    are kept (the cache's JSON allows them). A computed result and a cached one are thus
    equal value for value.

    Raises
    ------
    TypeError
        A value JSON cannot hold (an object, a set).
    """
    def default(obj: Any) -> Any:
        tolist = getattr(obj, "tolist", None)  # numpy arrays and scalars
        if callable(tolist):
            return tolist()
        raise TypeError(f"run_case returned a {type(obj).__name__}, which is not JSON-able")

    return json.loads(json.dumps(values, default=default))


@cache
def _resolved_scenario(scenario: str, overrides: tuple[str, ...]) -> str:
    """Canonical JSON of the loaded scenario (or the file's hash when it does not load)."""
    if not scenario:
        return "null"
    try:
        data = scenario_to_dict(load_scenario(scenario, overrides))
    except LarConfigError as exc:
        try:
            return json.dumps({"unloadable": file_sha256(resolve_scenario_path(scenario))})
        except (LarConfigError, OSError):
            return json.dumps({"unresolved": str(exc)})
    data.pop("source_path", None)
    return json.dumps(to_jsonable(data), sort_keys=True, separators=(",", ":"))


def _plugin(name: str | None) -> str | None:
    """``"<distribution> <version>"`` when controller ``name`` is a ``lar.controllers``
    plugin (None for a built-in, no controller or an unknown name)."""
    from lar_controller.registry import plugin_controllers

    info = plugin_controllers().get(name or "")
    return None if info is None else info.plugin


def case_document(case: Case, code: str | None = None) -> str:
    """The canonical JSON text whose SHA-256 is the case's cache key (see module notes)."""
    fields = to_jsonable(dataclasses.asdict(case))
    doc = {"case": fields, "code": code if code is not None else code_version()}
    plugin = _plugin(case.controller)
    if plugin is not None:  # a law from an installed package: its version is an input too
        doc["controller_plugin"] = plugin
    text = json.dumps(doc, sort_keys=True, separators=(",", ":"))
    scenario = _resolved_scenario(case.scenario, tuple(case.overrides))
    return f'{{"input":{text},"scenario":{scenario}}}'


def case_hash(case: Case, code: str | None = None) -> str:
    """The cache key of ``case``: first :data:`HASH_CHARS` hex of the document's SHA-256."""
    return hashlib.sha256(case_document(case, code).encode()).hexdigest()[:HASH_CHARS]


class CaseCache:
    """The finished cases of one study run: ``<out_dir>/cases/<hash>.json``.

    Parameters
    ----------
    out_dir : Path
        The study's output folder (created when needed).
    """

    def __init__(self, out_dir: str | Path) -> None:
        self.dir = Path(out_dir) / "cases"

    def path(self, digest: str) -> Path:
        """File of the case with key ``digest``."""
        return self.dir / f"{digest}.json"

    def get(self, case: Case, digest: str) -> CaseResult | None:
        """The stored result of ``case`` (``cached=True``), None when absent or unreadable."""
        try:
            doc = json.loads(self.path(digest).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        if not isinstance(doc, dict) or doc.get("key") != case.key or "values" not in doc:
            return None
        return CaseResult(case=case, values=doc["values"], wall_s=float(doc.get("wall_s", 0.0)),
                          cached=True)

    def put(self, result: CaseResult, digest: str) -> None:
        """Store a successful result atomically (failed results are not stored)."""
        if not result.ok:
            return
        self.dir.mkdir(parents=True, exist_ok=True)
        doc = {"key": result.case.key, "study": result.case.study, "seed": result.case.seed,
               "wall_s": result.wall_s, "values": result.values}
        fd, tmp = tempfile.mkstemp(dir=self.dir, prefix=".tmp-", suffix=".json")
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                json.dump(doc, f)
            os.replace(tmp, self.path(digest))
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
