"""Linear model of the plant about its static equilibrium (section 3.8, eqs. 3.30–3.33;
section 6.2, eqs. 6.1–6.2).

The nonlinear right-hand side ẋ = F(x, u) of the compiled kernel is differentiated by
central differences: each state and each winch input perturbed by ±Δ (eq. 3.33), at the
equilibrium in the steady wind (no turbulence). The wind is held at its equilibrium values
at the element midpoints (the height dependence over a perturbation is negligible).

Two models:

* **tether-only** (eq. 6.1): the aerostat and leash removed, the leash force ``w`` applied
  at the platform as an exogenous input (``G`` of eq. 6.2: 1/m_p on the platform velocity
  rows), ``y`` = platform position. 3 × 10 elements → 168 states, the platform at rows
  163–168 (1-based) in the per-node order (ẋ, x, ẏ, y, ż, z);
* **full**: the complete model with the leash and the rigid-body aerostat (186 states
  for 3 × 10), for modal analysis (section 5.3, Table 5.4). ``G`` then applies w at the
  platform too (a disturbance there), which is only used for comparisons.

``u`` is the change of each bottom element's unstretched length (eq. 3.25), the input of
eq. 3.31; the winch dynamics and velocity input of eqs. 6.3–6.8 are added by
:func:`lar_controller.design.augment.augment_winch`.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass

import numpy as np

from lar_sim_node.model import layout
from lar_sim_node.model.assembly import Mode
from lar_sim_node.model.scenario import AerostatModel, LeashForceMode, Scenario
from lar_sim_node.plant import Plant, build_scenario_wind

__all__ = ["LinearModel", "Mode_", "geometry_hash", "linearize", "modes", "tether_only"]

Mode_ = Mode  # re-export for callers that pick a model


@dataclass(frozen=True)
class LinearModel:
    """ẋ = A x + B u + G w, y = C x about the equilibrium ``x0`` (deviations).

    Attributes
    ----------
    A : (n, n) [1/s, 1/s²]  State matrix (eq. 3.32).
    B : (n, m)  Input matrix for the bottom-element length changes u [m] (eq. 3.32).
    G : (n, 3)  Disturbance matrix for w [N] applied at the platform (eq. 6.2 scaled by
        1/m_p: the input is a force, as measured; divide w by m_p to get eq. 6.2's units).
    C : (3, n)  Platform position output.
    x0 : (n,)  Equilibrium state.
    w0 : (3,) [N]  Equilibrium leash force on the platform (tether-only model) or at the top.
    platform_rows : (6,) int  Indices of (ẋ, x, ẏ, y, ż, z) of the platform in the state.
    mode : str  ``"platform"`` (tether-only) or ``"body"``/``"top"`` (full).
    scenario : str  Scenario name; ``geometry_hash`` ties gains to the geometry.
    """

    A: np.ndarray
    B: np.ndarray
    G: np.ndarray
    C: np.ndarray
    x0: np.ndarray
    w0: np.ndarray
    platform_rows: np.ndarray
    mode: str
    scenario: str
    geometry_hash: str
    platform_mass: float
    winch_positions: np.ndarray
    platform_position: np.ndarray

    @property
    def n_states(self) -> int:
        return self.A.shape[0]

    def save(self, path: str) -> None:
        """Write the matrices and the operating point as ``.npz`` (with ``lar_sim_version``)."""
        from lar_sim_node import version

        np.savez_compressed(path, A=self.A, B=self.B, G=self.G, C=self.C, x0=self.x0,
                            w0=self.w0, platform_rows=self.platform_rows,
                            winch_positions=self.winch_positions,
                            platform_position=self.platform_position,
                            lar_sim_version=np.array(version()),
                            meta_json=np.array(json.dumps(self._meta())))

    def _meta(self) -> dict[str, object]:
        from lar_sim_node import version

        return {"mode": self.mode, "scenario": self.scenario,
                "geometry_hash": self.geometry_hash, "platform_mass": self.platform_mass,
                "lar_sim_version": version()}

    def save_mat(self, path: str) -> None:
        """Write the matrices, the operating point and the metadata as a MATLAB ``.mat``
        file (``scipy.io.savemat``): variables ``A, B, G, C, x0, w0, platform_rows``
        (1-based, as MATLAB indexes), ``winch_positions, platform_position`` and
        ``mode, scenario, geometry_hash, platform_mass``."""
        import scipy.io

        scipy.io.savemat(path, {"A": self.A, "B": self.B, "G": self.G, "C": self.C,
                                "x0": self.x0, "w0": self.w0,
                                "platform_rows": self.platform_rows + 1,
                                "winch_positions": self.winch_positions,
                                "platform_position": self.platform_position, **self._meta()},
                         oned_as="column")

    def to_ss(self) -> object:
        """The model as a continuous python-control ``StateSpace`` (eq. 3.32 / 6.1).

        Inputs ``u1 … u_m`` — the change of each bottom element's unstretched length
        [m] (eq. 3.25) — then ``w_x, w_y, w_z``, the leash force deviation at the
        platform [N] (``G``; divide by ``platform_mass`` for eq. 6.2's m/s²); outputs
        ``x, y, z``, the platform position deviation [m]; ``D = 0``. States are named
        ``x0 …`` in the model's order (the platform's at :attr:`platform_rows`). The
        winch dynamics of eqs. 6.3–6.8 are not in it; see docs/control.md for closing
        the loop with a :meth:`lar_controller.gains.GainSet.compensator_ss`.
        """
        import control

        m = self.B.shape[1]
        return control.ss(self.A, np.hstack([self.B, self.G]), self.C,
                          np.zeros((3, m + 3)),
                          inputs=[f"u{i + 1}" for i in range(m)] + ["w_x", "w_y", "w_z"],
                          outputs=["x", "y", "z"], states=[f"x{i}" for i in range(self.n_states)],
                          name=f"{self.scenario}_{self.mode}")


def geometry_hash(sc: Scenario) -> str:
    """Short hash of what a controller design depends on: geometry, parts, discretisation."""
    keys = {"geometry": dataclasses.asdict(sc.geometry),
            "discretization": dataclasses.asdict(sc.discretization),
            "tether": dataclasses.asdict(sc.tether), "leash": dataclasses.asdict(sc.leash),
            "platform": dataclasses.asdict(sc.platform)}
    blob = json.dumps(keys, sort_keys=True, default=str).encode()
    return hashlib.sha256(blob).hexdigest()[:16]


def tether_only(sc: Scenario) -> Scenario:
    """The scenario with the aerostat and leash replaced by a force at the platform (6.2)."""
    lf = dataclasses.replace(sc.leash_force, mode=LeashForceMode.PLATFORM)
    aero = dataclasses.replace(sc.aerostat, model=AerostatModel.PRESCRIBED)
    return dataclasses.replace(sc, leash_force=lf, aerostat=aero)


def linearize(sc: Scenario, *, full: bool = False, delta: float = 1e-6) -> LinearModel:
    """Central-difference linearisation (eq. 3.33) about the static equilibrium.

    Parameters
    ----------
    sc : Scenario
    full : bool  Complete model (aerostat and leash) instead of the tether-only model.
    delta : float  Perturbation Δ [m, m/s, rad] (10⁻⁶ as in section 3.8).
    """
    model_sc = sc if full else tether_only(sc)
    wind = build_scenario_wind(model_sc, duration=1.0, steady=True)
    plant = Plant(model_sc, wind=wind, duration=1.0)
    s = plant.system
    x0 = plant.state
    w0 = plant.equilibrium.top_force.copy()
    w_applied = w0 if s.mode is not Mode.BODY else np.zeros(3)
    # the wind held at its equilibrium values (steady field: no gusts, no trend)
    A, B = plant.jacobian(x0, np.zeros(s.n_tethers), delta=delta,
                          workspace=plant.workspace(x0, force=w_applied))
    n = len(x0)
    p = s.platform_node
    rows = np.arange(6 * p, 6 * p + 6)
    mp = sc.platform.mass
    G = np.zeros((n, 3))
    C = np.zeros((3, n))
    for k in range(3):
        # the platform's lumped mass includes its share of the element masses
        G[rows[2 * k], k] = 1.0 / _platform_lumped_mass(plant)
        C[k, rows[2 * k + 1]] = 1.0
    return LinearModel(A, B, G, C, x0, w0, rows, s.mode.value, sc.name, geometry_hash(sc), mp,
                       plant.equilibrium.winch_positions, plant.equilibrium.platform_position)


def _platform_lumped_mass(plant: Plant) -> float:
    """Mass of the platform node [kg]: 17.9 kg plus half of each adjoining element."""
    s = plant.system
    nt = s.n_tethers
    nn = s.n_free + nt + 1
    mass = np.zeros(nn)
    p = s.platform_node
    for e in range(s.EI.shape[0]):
        if p in (s.EI[e, 0], s.EI[e, 1]):
            mass[p] += 0.5 * s.E[e, layout.E_MU] * s.E[e, layout.E_LU0]
    return float(mass[p] + s.C[layout.C_MPLAT])


def modes(lm: LinearModel, *, fmin: float = 0.0, fmax: float = np.inf) -> list[dict[str, object]]:
    """Oscillatory modes (one per complex-conjugate pair) with their frequency, damping and
    the platform's share of the mode shape.

    Returns a list sorted by frequency of dicts with ``freq_hz`` (damped, |Im λ|/2π),
    ``damping_ratio`` (−Re λ/|λ|), ``eigenvalue`` (re, im), and ``platform_share_xyz``:
    the platform's x, y, z eigenvector magnitudes divided by their sum (Table 5.4 style).
    """
    ev, V = np.linalg.eig(lm.A)
    rows = lm.platform_rows
    out = []
    for k in np.where(ev.imag > 1e-9)[0]:
        lam = ev[k]
        f = abs(lam.imag) / (2 * np.pi)
        if not fmin <= f <= fmax:
            continue
        v = V[:, k]
        amp = np.abs(v[rows[[1, 3, 5]]])
        share = amp / amp.sum() if amp.sum() > 0 else amp
        out.append({"freq_hz": float(f), "damping_ratio": float(-lam.real / abs(lam)),
                    "eigenvalue": [float(lam.real), float(lam.imag)],
                    "platform_share_xyz": share.tolist(),
                    "platform_amplitude": float(np.linalg.norm(amp) / np.linalg.norm(v))})
    return sorted(out, key=lambda d: d["freq_hz"])  # type: ignore[arg-type, return-value]
