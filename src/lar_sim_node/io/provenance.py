"""Provenance of a run, stored with its bag: what was run, with what, by which version.

A bag of ``lar run --record`` or ``lar simulate --record`` carries one MCAP Metadata
record named :data:`PROVENANCE` (and the same keys as ``lar_provenance.<key>`` in
``metadata.yaml``'s ``custom_data``, see :class:`~lar_sim_node.io.bag.BagWriter`):

========================  ===========================================================
key                       value
========================  ===========================================================
``producer``              ``lar run`` or ``lar simulate``
``scenario``              scenario name
``scenario_path``         the scenario file as given to the run
``scenario_yaml``         the text of that file
``overrides``             JSON list of the ``--set KEY=VALUE`` strings
``seed``                  run seed
``controller``            controller name
``duration_s``            simulated time [s]
``clock``                 ``lockstep``, ``realtime`` or ``in-process``
``setpoint_m``            JSON [x, y, z] of the platform set point r_d [m]
``version``               ``lar-sim`` package version
``params_yaml``           the run folder's ``params.yaml`` (node parameters)
``created_utc``           ISO 8601 time the bag was started
========================  ===========================================================

All values are strings (MCAP metadata is a string map).
"""

from __future__ import annotations

import json
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from lar_sim_node.model.scenario import Scenario

__all__ = ["PROVENANCE", "Provenance", "bag_provenance", "lar_version", "provenance_of"]

PROVENANCE = "lar_provenance"
"""Name of the MCAP Metadata record (and ``custom_data`` prefix) of the provenance."""


def lar_version() -> str:
    """Installed version of the ``lar-sim`` distribution (``"unknown"`` if not installed)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("lar-sim")
    except PackageNotFoundError:
        return "unknown"


@dataclass(frozen=True)
class Provenance:
    """What a bag's run was (the table of the module docstring; SI units)."""

    producer: str
    scenario: str
    scenario_path: str
    scenario_yaml: str
    overrides: tuple[str, ...]
    seed: int
    controller: str
    duration_s: float
    clock: str
    setpoint_m: tuple[float, float, float]
    version: str
    params_yaml: str = ""
    created_utc: str = ""

    def to_metadata(self) -> dict[str, str]:
        """The string map stored in the bag."""
        out = {k: str(v) for k, v in asdict(self).items()}
        out["overrides"] = json.dumps(list(self.overrides))
        out["setpoint_m"] = json.dumps([float(x) for x in self.setpoint_m])
        out["seed"], out["duration_s"] = str(int(self.seed)), repr(float(self.duration_s))
        return out

    @classmethod
    def from_metadata(cls, values: Mapping[str, str]) -> Provenance:
        """Inverse of :meth:`to_metadata` (missing keys: empty / 0 / NaN)."""
        sp = json.loads(values.get("setpoint_m") or "[NaN, NaN, NaN]")
        return cls(
            producer=values.get("producer", ""), scenario=values.get("scenario", ""),
            scenario_path=values.get("scenario_path", ""),
            scenario_yaml=values.get("scenario_yaml", ""),
            overrides=tuple(json.loads(values.get("overrides") or "[]")),
            seed=int(values.get("seed") or 0), controller=values.get("controller", ""),
            duration_s=float(values.get("duration_s") or "nan"),
            clock=values.get("clock", ""), setpoint_m=(float(sp[0]), float(sp[1]), float(sp[2])),
            version=values.get("version", ""), params_yaml=values.get("params_yaml", ""),
            created_utc=values.get("created_utc", ""))

    def brief(self) -> dict[str, str]:
        """The short keys ``lar bag info`` prints (the YAML texts left out)."""
        d = self.to_metadata()
        return {k: d[k] for k in ("producer", "scenario", "scenario_path", "overrides", "seed",
                                  "controller", "duration_s", "clock", "version",
                                  "created_utc")}


def provenance_of(scenario: Scenario, *, producer: str, overrides: Sequence[str], seed: int,
                  controller: str, duration_s: float, clock: str,
                  params_yaml: str = "") -> Provenance:
    """The provenance of a run of ``scenario`` (reads the scenario file's text)."""
    src = scenario.source_path
    text = ""
    if src and Path(src).is_file():
        text = Path(src).read_text(encoding="utf8")
    target = scenario.geometry.platform_target()
    return Provenance(
        producer=producer, scenario=scenario.name, scenario_path=str(src or ""),
        scenario_yaml=text, overrides=tuple(overrides), seed=int(seed),
        controller=controller, duration_s=float(duration_s), clock=clock,
        setpoint_m=(float(target[0]), float(target[1]), float(target[2])),
        version=lar_version(), params_yaml=params_yaml,
        created_utc=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()))


def bag_provenance(path: str | Path) -> Provenance | None:
    """The provenance stored in a bag (None for a bag without one, e.g. an older one)."""
    from lar_sim_node.io.bag import bag_metadata

    values = bag_metadata(path).get(PROVENANCE)
    return Provenance.from_metadata(values) if values else None
