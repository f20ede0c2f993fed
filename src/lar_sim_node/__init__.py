"""The LAR rig: physics core (tethers, platform, leash, aerostat), sensor and winch
emulation, plant node, recorder/player, launcher and the ``lar`` command line.

Core modules never import rclpy; only ``*_node.py`` modules and the launcher do.

:func:`version` (also ``lar_sim_node.__version__``) is the installed ``lar-sim``
distribution's version; every JSON document and ``.npz`` file the ``lar`` command writes
records it as ``lar_sim_version``. This module imports nothing of ours, so every layer may
use it; the version is looked up on first use (importing the package stays cheap).
"""

from functools import cache as _cache

__all__ = ["__version__", "version"]

#: the version when the package runs from a source tree that was never installed
FALLBACK_VERSION = "0.0.0+unknown"


@_cache
def version() -> str:
    """The ``lar-sim`` version from :mod:`importlib.metadata`; :data:`FALLBACK_VERSION`
    (``"0.0.0+unknown"``) when the distribution is not installed."""
    from importlib import metadata

    try:
        return metadata.version("lar-sim")
    except metadata.PackageNotFoundError:
        return FALLBACK_VERSION


def __getattr__(name: str) -> str:
    """``lar_sim_node.__version__``, computed on first access (PEP 562)."""
    if name == "__version__":
        return version()
    raise AttributeError(f"module 'lar_sim_node' has no attribute {name!r}")
