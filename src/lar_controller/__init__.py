"""Control laws (PID eqs. 3.23–3.24, LQR/LQG, Kalman filter with Gauss–Markov shaping,
Friedland feedforward eq. 6.33), design tools and controller nodes.

Design functions take a linear model (A, B, G, C and the operating point) as data and
never import the plant. The design module (SciPy, python-control) is imported lazily by
the controllers that need it; ``import lar_controller`` stays light."""

from lar_controller.errors import (
    ControllerConfigError,
    DesignError,
    GainCompatibilityError,
    UnknownControllerError,
)
from lar_controller.gains import GainSet, check_compatible, geometry_hash
from lar_controller.interface import Controller, ControllerContext, Measurement
from lar_controller.manager import ControllerManager
from lar_controller.registry import (
    CONTROLLERS,
    ControllerInfo,
    available_controllers,
    controller_info,
    make_controller,
)

__all__ = [
    "CONTROLLERS",
    "Controller",
    "ControllerConfigError",
    "ControllerContext",
    "ControllerInfo",
    "ControllerManager",
    "DesignError",
    "GainCompatibilityError",
    "GainSet",
    "Measurement",
    "UnknownControllerError",
    "available_controllers",
    "check_compatible",
    "controller_info",
    "geometry_hash",
    "make_controller",
]
