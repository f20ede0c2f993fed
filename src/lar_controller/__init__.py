"""Control laws (PID eqs. 3.23–3.24, LQR/LQG, Kalman filter with Gauss–Markov shaping,
Friedland feedforward eq. 6.33), design tools and controller nodes.

Design functions take a linear model (A, B, G, C and the operating point) as data and
never import the plant. The design module (SciPy, python-control) is imported lazily by
the controllers that need it; ``import lar_controller`` stays light."""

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

#: where each name of ``__all__`` lives; imported on first access (PEP 562), so that
#: ``import lar_controller.registry`` (the ``lar`` command checking a controller name)
#: does not pull in NumPy through the gain sets and the manager
_HOMES = {
    "ControllerConfigError": "errors", "DesignError": "errors",
    "GainCompatibilityError": "errors", "UnknownControllerError": "errors",
    "GainSet": "gains", "check_compatible": "gains", "geometry_hash": "gains",
    "Controller": "interface", "ControllerContext": "interface", "Measurement": "interface",
    "ControllerManager": "manager",
    "CONTROLLERS": "registry", "ControllerInfo": "registry",
    "available_controllers": "registry", "controller_info": "registry",
    "make_controller": "registry",
}


def __getattr__(name: str) -> object:
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module 'lar_controller' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(f"lar_controller.{home}"), name)
