"""The ``none`` controller: zero payout-velocity commands (open loop, winches held)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from lar_controller.errors import ControllerConfigError
from lar_controller.interface import ControllerContext, Measurement
from lar_controller.params import ParamSpec

__all__ = ["NullController"]


class NullController:
    """Commands zero payout velocity on every winch.

    Used for open-loop runs (section 4.2: the flights without control) and as the
    safe controller to switch to. It accepts no parameters.
    """

    name = "none"
    schema: tuple[ParamSpec, ...] = ()

    def __init__(self) -> None:
        self._n: int | None = None

    def configure(self, context: ControllerContext, params: Mapping[str, object]) -> None:
        """Store the number of winches; any parameter is an error."""
        if params:
            msg = f"none: takes no parameters, got {sorted(params)}"
            raise ControllerConfigError(msg)
        self._n = context.n_tethers

    def activate(self, m: Measurement) -> None:
        """Nothing to initialise."""
        if self._n is None:
            self._n = int(np.size(m.payout))

    def update(self, m: Measurement, dt: float) -> np.ndarray:
        """Return zeros, one per winch [m/s]."""
        n = self._n if self._n is not None else int(np.size(m.payout))
        return np.zeros(n)

    def set_params(self, params: Mapping[str, object]) -> None:
        """Any parameter is an error (the controller has none)."""
        if params:
            msg = f"none: takes no parameters, got {sorted(params)}"
            raise ControllerConfigError(msg)

    def deactivate(self) -> None:
        """Nothing to release."""
