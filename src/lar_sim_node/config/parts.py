"""The parts library: reading and validating a config directory's parts (``tethers.yaml``, ...).

:func:`load_parts` reads the five parts files of a ``config/`` directory into a
:class:`Parts` record of validated values (still in YAML units); :mod:`lar_sim_node.config.loader`
composes scenarios from it. :func:`read_yaml` is the one YAML reader of the configuration
(file-not-found, syntax errors with the line, duplicate keys, ``38e9`` read as a number).
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import yaml

from lar_msgs.errors import SHOWN_CHARS, shown
from lar_sim_node.config.schema import (
    AEROSTAT,
    AEROSTAT_REQUIRED,
    ENVIRONMENT,
    LINE,
    MATERIAL,
    PLATFORM,
    WINCH,
    Field,
    Values,
    Where,
    check_section,
    unknown_key_message,
)
from lar_sim_node.errors import LarConfigError

__all__ = [
    "PART_FILES",
    "Parts",
    "check_core",
    "default_config_dir",
    "load_parts",
    "read_mapping",
    "read_yaml",
    "unknown_name_error",
    "yaml_load",
]

PART_FILES = ("tethers.yaml", "aerostats.yaml", "platform.yaml", "winch.yaml", "environment.yaml")


@dataclass(frozen=True)
class Parts:
    """The validated parts library of one ``config/`` directory (values in YAML units).

    Attributes
    ----------
    directory : Path  The directory the parts were read from.
    materials, line_types, aerostats : dict[str, dict[str, object]]  Named parts; each
        aerostat already merged with its ``base``.
    platform, winch, environment : dict[str, object]  The single-record parts.
    """

    directory: Path
    materials: dict[str, dict[str, object]]
    line_types: dict[str, dict[str, object]]
    aerostats: dict[str, dict[str, object]]
    platform: dict[str, object]
    winch: dict[str, object]
    environment: dict[str, object]


# ---------------------------------------------------------------- files
#: Largest configuration file read [bytes]: a scenario or parts file is a few kB
MAX_YAML_BYTES = 1 << 20
#: Deepest nesting of lists and mappings in a configuration file or ``--set`` value
MAX_YAML_DEPTH = 16
#: Most digits of a YAML integer (Python refuses to convert more than 4300)
MAX_INT_DIGITS = 30


class _Loader(yaml.SafeLoader):
    """Safe YAML loader for configuration: strict, and bounded in time and memory.

    It reads ``38e9`` as a float and rejects duplicate keys: PyYAML follows YAML 1.1,
    where an exponent needs a sign (``38.0e+9``) and ``38e9`` would silently be a string,
    and keeps the last of two equal keys without a word. It refuses anchors and aliases
    (``&name``, ``*name``, and so ``<<`` merge keys): a configuration file does not need
    them, and nine nested aliases of nine items make a 2.5 kB file expand to 9⁹ values
    (an "alias bomb"). It refuses nesting deeper than :data:`MAX_YAML_DEPTH` (the
    composer recurses) and integers of more than :data:`MAX_INT_DIGITS` digits.
    """

    _depth = 0

    def compose_node(self, parent: yaml.Node | None, index: object) -> yaml.Node | None:
        event = self.peek_event()  # type: ignore[no-untyped-call]
        if isinstance(event, yaml.AliasEvent) or getattr(event, "anchor", None) is not None:
            raise yaml.composer.ComposerError(
                None, None, "anchors and aliases (&name, *name, <<) are not allowed; "
                "write the values out", event.start_mark)
        if self._depth >= MAX_YAML_DEPTH:
            raise yaml.composer.ComposerError(
                None, None, f"nested deeper than {MAX_YAML_DEPTH} levels", event.start_mark)
        self._depth += 1
        try:
            return super().compose_node(parent, index)  # type: ignore[no-untyped-call, no-any-return]
        finally:
            self._depth -= 1

    def construct_yaml_int(self, node: yaml.ScalarNode) -> int:
        digits = sum(c.isdigit() for c in str(node.value))
        if digits > MAX_INT_DIGITS:
            raise yaml.constructor.ConstructorError(
                None, None, f"an integer of {digits} digits (at most {MAX_INT_DIGITS})",
                node.start_mark)
        return super().construct_yaml_int(node)  # type: ignore[no-untyped-call, no-any-return]

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[object, object]:
        seen: set[object] = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)  # type: ignore[no-untyped-call]
            try:
                duplicate = key in seen
                seen.add(key)
            except TypeError:  # an unhashable key (a list): the base class says so
                break
            if duplicate:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {shown(key)}", key_node.start_mark)
        return super().construct_mapping(node, deep=deep)


_Loader.add_constructor("tag:yaml.org,2002:int", _Loader.construct_yaml_int)
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def yaml_load(source: str) -> object:
    """Parse YAML text with :class:`_Loader` (no anchors or aliases, bounded nesting).

    Raises
    ------
    yaml.YAMLError
        Bad syntax, a duplicate key, an anchor or alias, nesting too deep, a huge integer.
    """
    return yaml.load(source, Loader=_Loader)  # a SafeLoader subclass: no arbitrary objects


def default_config_dir() -> Path:
    """The ``config/`` directory shipped in the package (``lar_sim_node/resources/config``) [path].

    Found with :mod:`importlib.resources` (:mod:`lar_sim_node.config.search`), so it is
    there in a wheel install as in a checkout.
    """
    from lar_sim_node.config.search import shipped_config_dir

    return shipped_config_dir()


def read_yaml(path: str | Path) -> object:
    """Parse one YAML file.

    Raises
    ------
    LarConfigError
        ``"<path>: file not found"``, ``"<path>:<line>: YAML syntax error: <problem>"``, or
        ``"<path>:<line>: invalid YAML: duplicate key 'speed_mps'"``.
    """
    p = Path(path)
    try:
        size = p.stat().st_size
        if size > MAX_YAML_BYTES:
            raise LarConfigError(f"{p}: {size} bytes, more than a configuration file may "
                                 f"have ({MAX_YAML_BYTES} bytes)")
        raw = p.read_bytes()
    except FileNotFoundError:
        raise LarConfigError(f"{p}: file not found") from None
    except OSError as exc:
        raise LarConfigError(f"{p}: cannot read ({exc.strerror or exc.__class__.__name__})"
                             ) from None
    if b"\0" in raw:
        raise LarConfigError(f"{p}: a binary file, not YAML text")
    try:
        source = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise LarConfigError(f"{p}: not UTF-8 text (byte {exc.start})") from None
    try:
        return yaml_load(source)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f":{mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        problem = str(problem)[: 2 * SHOWN_CHARS]
        syntax = yaml.scanner.ScannerError | yaml.parser.ParserError | yaml.reader.ReaderError
        kind = "YAML syntax error" if isinstance(exc, syntax) else "invalid YAML"
        raise LarConfigError(f"{p}{line}: {kind}: {problem}") from None


def read_mapping(path: Path) -> dict[str, object]:
    """A YAML file whose top level must be a mapping (an empty file is ``{}``)."""
    data = read_yaml(path)
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise LarConfigError(f"{path}: expected a mapping of keys at the top, "
                             f"got {type(data).__name__}")
    return data


def _named(raw: object, schema: Mapping[str, Field], where: Where) -> dict[str, dict[str, object]]:
    if not isinstance(raw, Mapping) or not raw:
        raise where.error(f"expected a non-empty mapping of named entries, got {shown(raw)}")
    return {str(name): check_section(body, schema, where.child(str(name)))
            for name, body in raw.items()}


def unknown_name_error(kind: str, name: str, available: Sequence[str],
                       where: Where) -> LarConfigError:
    """``"unknown <kind> 'x' (did you mean 'y'? available: a, b)"`` at ``where``."""
    close = difflib.get_close_matches(name, list(available), n=1, cutoff=0.6)
    hint = f"did you mean {shown(close[0])}? " if close else ""
    return where.error(f"unknown {kind} {shown(name)} "
                       f"({hint}available: {', '.join(sorted(available))})")


_Named = dict[str, dict[str, object]]


def _load_line_types(path: Path) -> tuple[_Named, _Named]:
    data = read_mapping(path)
    where = Where(str(path))
    for key in data:
        if key not in ("materials", "line_types"):
            raise where.child(str(key)).error(
                unknown_key_message(str(key), ["materials", "line_types"]))
    materials = (_named(data["materials"], MATERIAL, where.child("materials"))
                 if "materials" in data else {})
    lines = _named(data.get("line_types"), LINE, where.child("line_types"))
    for name, line in lines.items():
        _complete_line(line, materials, where.child("line_types").child(name))
    return materials, lines


def _complete_line(line: dict[str, object], materials: _Named, where: Where) -> None:
    """Check a line type's material and core, and derive E and ρ_t π d_c²/4 (eq. 3.3) from
    the material when the line omits them."""
    mat = line["material"]
    if mat is not None and mat not in materials:
        raise unknown_name_error("material", str(mat), list(materials), where.child("material"))
    for key in ("youngs_modulus_Pa", "linear_density_kg_m"):
        if line[key] is not None:
            continue
        if mat is None:
            raise where.child(key).error("missing (give it, or a material to derive it from)")
        m = Values(materials[str(mat)])
        area = math.pi * Values(line).num("core_diameter_m") ** 2 / 4.0
        line[key] = (m.num("youngs_modulus_Pa") if key == "youngs_modulus_Pa"
                     else m.num("density_kg_m3") * area)
    check_core(line, where)


def check_core(line: Mapping[str, object], where: Where) -> None:
    """A line's strength member cannot be wider than the line."""
    core, outer = Values(line).num("core_diameter_m"), Values(line).num("diameter_m")
    if core > outer:
        raise where.child("core_diameter_m").error(
            f"must be <= diameter_m = {outer:g} m, got {core:g}")


def _load_aerostats(path: Path) -> dict[str, dict[str, object]]:
    data = read_mapping(path)
    where = Where(str(path))
    if not data:
        raise where.error("no aerostat defined")
    raw = {str(name): check_section(body, AEROSTAT, where.child(str(name)), fill_defaults=False)
           for name, body in data.items()}
    merged = {name: _merge_base(name, raw, where) for name in raw}
    for name, body in merged.items():
        if body.get("model") is None:
            raise where.child(name).child("model").error("missing required key")
        body.setdefault("description", "")
        for key in AEROSTAT_REQUIRED[str(body["model"])]:
            if body.get(key) is None:
                raise where.child(name).child(key).error(
                    f"missing required key for model {shown(body['model'])}")
    return merged


def _merge_base(name: str, raw: Mapping[str, dict[str, object]], where: Where) -> dict[str, object]:
    """The aerostat ``name`` with the keys of its ``base`` chain filled in (own keys win)."""
    chain: list[str] = [name]
    while (base := raw[chain[-1]].get("base")) is not None:
        if base not in raw:
            w = where.child(chain[-1]).child("base")
            raise unknown_name_error("aerostat", str(base), list(raw), w)
        if base in chain:
            raise where.child(name).child("base").error(
                f"circular inheritance: {' -> '.join([*chain, str(base)])}")
        chain.append(str(base))
    out: dict[str, object] = {}
    for link in reversed(chain):
        out.update(raw[link])
    out.pop("base", None)
    return out


def load_parts(parts_dir: str | Path) -> Parts:
    """Read and validate every parts file of a ``config/`` directory.

    Parameters
    ----------
    parts_dir : str | Path
        Directory holding :data:`PART_FILES`.

    Raises
    ------
    LarConfigError
        A missing file, a YAML error or an invalid key in any parts file.
    """
    d = Path(parts_dir)
    materials, lines = _load_line_types(d / "tethers.yaml")
    aerostats = _load_aerostats(d / "aerostats.yaml")
    single = {name: check_section(read_mapping(d / f"{name}.yaml"), schema,
                                  Where(str(d / f"{name}.yaml")))
              for name, schema in (("platform", PLATFORM), ("winch", WINCH),
                                   ("environment", ENVIRONMENT))}
    return Parts(d, materials, lines, aerostats, single["platform"], single["winch"],
                 single["environment"])
