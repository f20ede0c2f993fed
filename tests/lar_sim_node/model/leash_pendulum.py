"""Test helper: the aerostat on an elastic leash from a fixed ground point.

The leash is one visco-elastic element (eqs. 3.4–3.7, tension only): stiffness ``EA``
[N], unstretched length chosen so the trim force stretches it to ``L`` [m], damping
``b·l`` [N·s]; its lower end is fixed so that the trim is an equilibrium.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from lar_sim_node.kernels import aerostat as ak


def leash_pendulum_rhs(tr: object, P: np.ndarray, wind: np.ndarray, *, EA: float = 6.7e5,
                       L: float = 160.0, b_l: float = 2000.0
                       ) -> Callable[[float, np.ndarray], np.ndarray]:
    """``f(t, s) -> ṡ`` of the 12-state rigid body on the leash, about trim ``tr``."""
    T0 = float(np.linalg.norm(tr.force))  # type: ignore[attr-defined]
    base = -L * tr.force / T0  # type: ignore[attr-defined]
    Lu = L / (1.0 + T0 / EA)

    def f(t: float, s: np.ndarray) -> np.ndarray:
        o6 = np.zeros(6)
        ak.attachment_kinematics(s, P, o6)
        d = o6[:3] - base
        ln = np.linalg.norm(d)
        e = d / ln
        T = max(EA * (ln - Lu) / Lu + b_l / Lu * (o6[3:] @ e), 0.0)
        out = np.zeros(12)
        ak.body_rhs(t, s, -T * e, wind, P, out)
        return out

    return f
