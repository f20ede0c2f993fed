"""The LAR rig: physics core (tethers, platform, leash, aerostat), sensor and winch
emulation, plant node, recorder/player, launcher and the ``lar`` command line.

Core modules never import rclpy; only ``*_node.py`` modules and the launcher do.
"""

__all__ = ["__version__"]

__version__ = "0.1.0"
"""The version of a source tree (``lar --version`` reads the installed metadata first)."""
