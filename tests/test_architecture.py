"""Guards of the architecture: the import graph of ``src/`` (read with ``ast``, never by
importing) has no cycle, no upward import against the declared layers, no rclpy outside
the ROS rooms, and ``tests/`` mirrors ``src/``.

The declared order is data, here, once. Every import statement counts: module level,
inside functions and under ``TYPE_CHECKING``. ``from a.b import c`` is an edge to
``a.b.c`` when that is a module of ours, else to ``a.b``.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from dataclasses import dataclass
from functools import cache
from pathlib import Path

# ------------------------------------------------------------------ the declared architecture
#: which of our other packages each package may import
PACKAGE_IMPORTS: dict[str, frozenset[str]] = {
    "lar_msgs": frozenset(),
    "lar_wind": frozenset({"lar_msgs"}),
    "lar_controller": frozenset({"lar_msgs"}),
    "lar_sim_node": frozenset({"lar_msgs", "lar_wind", "lar_controller"}),
}
#: layers inside lar_sim_node, lowest first: a module may import its own layer and those
#: before it, never one after it
SIM_NODE_LAYERS: tuple[tuple[str, ...], ...] = (
    ("errors", "seeds"),
    ("model",),
    ("config",),
    ("kernels",),
    ("statics",),
    ("plant",),
    ("analysis", "devices"),
    ("design",),
    ("sim",),
    ("io", "studies"),
    ("ros",),
    ("nodes", "launch"),
    ("bench",),
    ("cli",),
)
#: where rclpy may be imported: every package's nodes/, and these rooms
RCLPY_ROOMS: tuple[str, ...] = ("lar_sim_node.launch", "lar_sim_node.ros", "lar_msgs.ros")
#: what the scripts/ (clients of the libraries) may not import
SCRIPTS_MAY_NOT_IMPORT: tuple[str, ...] = ("lar_sim_node.cli",)


ROOT = Path(__file__).resolve().parents[1]
SRC, TESTS, SCRIPTS = ROOT / "src", ROOT / "tests", ROOT / "scripts"
OURS = frozenset(PACKAGE_IMPORTS)


# ------------------------------------------------------------------ reading the import graph
@dataclass(frozen=True)
class Edge:
    """One import statement: ``source`` imports ``target`` at ``file:line``."""

    source: str
    target: str
    file: str
    line: int

    def __str__(self) -> str:
        return f"{self.source} -> {self.target} ({self.file}:{self.line})"


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


@cache
def modules() -> dict[str, Path]:
    """Every module of ours under src/: dotted name -> file."""
    return {_module_name(p): p for p in sorted(SRC.glob("*/**/*.py"))
            if p.relative_to(SRC).parts[0] in OURS}


def _imports(tree: ast.AST, name: str, is_package: bool) -> Iterator[tuple[str, int]]:
    """(imported dotted name, line) of every import in ``tree``, relative ones resolved."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, node.lineno
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                here = name.split(".") if is_package else name.split(".")[:-1]
                anchor = here[:len(here) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            for alias in node.names:
                full = f"{base}.{alias.name}"
                yield (full if full in modules() else base), node.lineno


def _edges_of(path: Path, name: str) -> list[Edge]:
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    rel = str(path.relative_to(ROOT))
    return [Edge(name, target, rel, line)
            for target, line in _imports(tree, name, path.name == "__init__.py")]


@cache
def edges() -> tuple[Edge, ...]:
    """Every import statement of src/ (including those of other libraries)."""
    return tuple(e for name, path in modules().items() for e in _edges_of(path, name))


def _ours(target: str) -> str | None:
    """The module of ours that ``target`` names (itself or its closest parent), or None."""
    parts = target.split(".")
    while parts:
        candidate = ".".join(parts)
        if candidate in modules():
            return candidate
        parts.pop()
    return None


@cache
def graph() -> dict[str, dict[str, Edge]]:
    """Module -> {imported module of ours -> first import statement}."""
    g: dict[str, dict[str, Edge]] = {name: {} for name in modules()}
    for e in edges():
        target = _ours(e.target)
        if target is not None and target != e.source:
            g[e.source].setdefault(target, e)
    return g


# ------------------------------------------------------------------ the rules
def import_cycles() -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan), each sorted."""
    g = graph()
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in g[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(g):
        if v not in index:
            visit(v)
    return sorted(found)


def cycle_path(component: list[str]) -> str:
    """One closed walk through a cycle, with the import lines: ``a -> b (file:line) -> a``."""
    g, members = graph(), set(component)
    start = component[0]
    seen = {start}
    # depth-first search for a walk back to start inside the component
    def walk(v: str) -> list[Edge] | None:
        for w, e in sorted(g[v].items()):
            if w == start:
                return [e]
            if w in members and w not in seen:
                seen.add(w)
                rest = walk(w)
                if rest is not None:
                    return [e, *rest]
        return None
    steps = walk(start) or []
    path = [start, *[f"{e.target} ({e.file}:{e.line})" for e in steps]]
    return " -> ".join(path)


def sim_node_layer(module: str) -> int | None:
    """Rank of a lar_sim_node module in :data:`SIM_NODE_LAYERS` (-1 for the package itself)."""
    parts = module.split(".")
    if parts[0] != "lar_sim_node":
        return None
    if len(parts) == 1:
        return -1
    for rank, names in enumerate(SIM_NODE_LAYERS):
        if parts[1] in names:
            return rank
    raise AssertionError(f"{module}: lar_sim_node.{parts[1]} is not in SIM_NODE_LAYERS")


def upward_imports() -> list[tuple[str, Edge]]:
    """(key, edge) of every import against the package rules or the lar_sim_node layers."""
    bad: list[tuple[str, Edge]] = []
    for source, targets in graph().items():
        package = source.split(".")[0]
        for target, e in targets.items():
            other = target.split(".")[0]
            if other != package and other not in PACKAGE_IMPORTS[package]:
                bad.append((f"package: {source} -> {target}", e))
            elif package == other == "lar_sim_node":
                rs, rt = sim_node_layer(source), sim_node_layer(target)
                assert rs is not None and rt is not None
                if rt > rs:
                    bad.append((f"upward: {source} -> {target}", e))
    return bad


def in_rclpy_room(module: str) -> bool:
    """True for modules allowed to import rclpy: ``<package>.nodes`` and :data:`RCLPY_ROOMS`."""
    parts = module.split(".")
    return (len(parts) > 1 and parts[1] == "nodes") or any(
        module == room or module.startswith(room + ".") for room in RCLPY_ROOMS)


def rclpy_outside_rooms() -> list[Edge]:
    """Import statements of rclpy outside the ROS rooms."""
    return [e for e in edges() if (e.target == "rclpy" or e.target.startswith("rclpy."))
            and not in_rclpy_room(e.source)]


def script_imports() -> list[tuple[str, Edge]]:
    """(key, edge) of imports from scripts/ into :data:`SCRIPTS_MAY_NOT_IMPORT`."""
    bad: list[tuple[str, Edge]] = []
    for path in sorted(SCRIPTS.glob("*.py")):
        rel = str(path.relative_to(ROOT))
        for e in _edges_of(path, path.stem):
            if any(e.target == m or e.target.startswith(m + ".") for m in SCRIPTS_MAY_NOT_IMPORT):
                bad.append((f"script: {rel} -> {e.target}", Edge(rel, e.target, rel, e.line)))
    return bad


def all_violation_keys() -> set[str]:
    keys = {"cycle: " + ", ".join(c) for c in import_cycles()}
    keys |= {k for k, _ in upward_imports()} | {k for k, _ in script_imports()}
    keys |= {f"rclpy: {e.source}" for e in rclpy_outside_rooms()}
    return keys


# ------------------------------------------------------------------ the tests
def test_the_graph_is_read() -> None:
    """The reader sees relative, function-level and TYPE_CHECKING imports (else the rules
    below could pass on an empty graph)."""
    assert len(modules()) > 100 and "lar_sim_node.cli.cmd_simulate" in modules()
    g = graph()
    assert "lar_sim_node.plant" in g["lar_sim_node.studies.passive"]  # module level
    assert "lar_sim_node.launch" in g["lar_sim_node.cli.cmd_run"]  # inside run()
    assert "lar_msgs.errors" in g["lar_wind.errors"]
    rclpy_users = {e.source for e in edges() if e.target.split(".")[0] == "rclpy"}
    assert "lar_msgs.ros.node" in rclpy_users and all(in_rclpy_room(m) for m in
                                                      ("lar_controller.nodes.controller_node",
                                                       "lar_sim_node.launch.launcher"))
    assert not any(in_rclpy_room(m) for m in ("lar_sim_node.plant", "lar_msgs.rosbag_like",
                                              "lar_msgs.topics", "lar_sim_node.launcher"))
    code = ("from . import recorder\nfrom ..errors import LarError\n"
            "if TYPE_CHECKING:\n    from ..model import scenario\n"
            "def f():\n    import lar_wind.spec\n")
    got = sorted(_imports(ast.parse(code), "lar_sim_node.io.player", is_package=False))
    assert got == [("lar_sim_node.errors", 2), ("lar_sim_node.io.recorder", 1),
                   ("lar_sim_node.model.scenario", 4), ("lar_wind.spec", 6)]
    assert sorted(_imports(ast.parse("from .loader import x"), "lar_sim_node.config",
                           is_package=True)) == [("lar_sim_node.config.loader", 1)]


def test_layer_table_covers_every_subpackage() -> None:
    declared = {name for names in SIM_NODE_LAYERS for name in names}
    present = {p.stem if p.is_file() else p.name for p in (SRC / "lar_sim_node").iterdir()
               if (p.suffix == ".py" and p.stem != "__init__") or (p / "__init__.py").is_file()}
    assert present == declared, f"undeclared: {present - declared}, gone: {declared - present}"


def test_no_import_cycle() -> None:
    cycles = [c for c in import_cycles()]
    assert not cycles, "import cycles:\n" + "\n".join(cycle_path(c) for c in cycles)


def test_no_upward_import() -> None:
    bad = [str(e) for _key, e in upward_imports()]
    assert not bad, "imports against the declared layers:\n" + "\n".join(bad)


def test_rclpy_only_in_ros_rooms() -> None:
    bad = [str(e) for e in rclpy_outside_rooms()]
    assert not bad, "rclpy outside */nodes/, launch/, ros/, lar_msgs/ros/:\n" + "\n".join(bad)


def test_scripts_use_the_libraries_not_the_cli() -> None:
    bad = [str(e) for _key, e in script_imports()]
    assert not bad, "scripts importing CLI modules:\n" + "\n".join(bad)


#: test folders that mirror no package on purpose: the network-namespace harness and the
#: tests across hosts (they exercise the launcher, the CLI and ``ros/env.py`` together)
NOT_MIRRORED = {Path("lar_sim_node/net")}


def test_tests_mirror_src() -> None:
    stray = []
    for d in sorted(p for p in TESTS.rglob("*") if p.is_dir() and p.name != "__pycache__"
                    and not any(part.startswith(".") for part in p.parts)):
        rel = d.relative_to(TESTS)
        if not any(d.rglob("*.py")) or rel in NOT_MIRRORED:  # test data (a fuzz corpus)
            continue
        if not (SRC / rel / "__init__.py").is_file():
            stray.append(f"tests/{rel}/ has no package src/{rel}/")
    assert not stray, "\n".join(stray)



#: the longest a node module may be (docs/architecture.md: nodes are thin shells over core modules)
NODE_MAX_LINES = 150


def test_node_modules_are_thin() -> None:
    fat = [f"{p.relative_to(ROOT)}: {n} lines"
           for p in sorted(SRC.glob("*/nodes/*_node.py"))
           if (n := len(p.read_text(encoding="utf-8").splitlines())) > NODE_MAX_LINES]
    assert len(list(SRC.glob("*/nodes/*_node.py"))) >= 6
    assert not fat, f"node modules over {NODE_MAX_LINES} lines:\n" + "\n".join(fat)
