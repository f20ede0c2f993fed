"""Gain sets: the matrices of a model-based controller plus where they came from.

A :class:`GainSet` is what ``lar design`` writes and what the LQG / feedforward
controllers read. It carries its provenance (scenario, geometry hash, control rate,
weights, noise levels, winch model) so that :func:`check_compatible` can refuse gains
designed for another geometry or rate — a gain matrix of a 10 Hz design applied at
100 Hz, or one from a 50° zenith model at 0°, is wrong without looking wrong.

Files are NumPy ``.npz`` archives (no pickle): one array per matrix and a JSON string
``meta`` for the scalars and strings.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field, fields
from enum import StrEnum
from pathlib import Path

import numpy as np

from lar_controller.errors import ControllerConfigError, GainCompatibilityError

__all__ = ["FORMAT_VERSION", "DesignKind", "GainSet", "check_compatible", "geometry_hash"]

FORMAT_VERSION = 1

_ARRAYS = ("K", "Kff", "Kff_payout", "Ad", "Bd", "Cz", "M", "P", "platform_position", "leash_force",
           "winch_positions", "Q_y", "R")


class DesignKind(StrEnum):
    """What a gain set is designed for (chapter 6); the value is the name on disk and on
    the command line (``lar design --controller KIND``).

    ``lqr``: state feedback only (section 6.3.2); ``lqg``: + Kalman filter (6.3.5);
    ``ff_lqg``: + Friedland feedforward (6.4.1, eq. 6.33); ``ff_pid``: the feedforward
    gain for the field PID (6.4.2).
    """

    LQR = "lqr"
    LQG = "lqg"
    FF_LQG = "ff_lqg"
    FF_PID = "ff_pid"

    @property
    def estimates(self) -> bool:
        """True when the design includes a Kalman filter (``lqg``, ``ff_lqg``)."""
        return self in (DesignKind.LQG, DesignKind.FF_LQG)

    @property
    def feeds_forward(self) -> bool:
        """True when the design includes the eq. 6.33 feedforward (``ff_lqg``, ``ff_pid``)."""
        return self in (DesignKind.FF_LQG, DesignKind.FF_PID)

    @property
    def has_state_feedback(self) -> bool:
        """False for ``ff_pid``, whose loop is the field PID (its K is not used)."""
        return self is not DesignKind.FF_PID

    @classmethod
    def parse(cls, value: object) -> DesignKind:
        """``value`` as a kind; :class:`ControllerConfigError` naming the valid ones."""
        try:
            return cls(str(value))
        except ValueError:
            valid = ", ".join(k.value for k in cls)
            raise ControllerConfigError(
                f"design kind must be one of {valid}, got {value!r}") from None


def _empty() -> np.ndarray:
    return np.zeros((0, 0))


@dataclass(frozen=True, eq=False)
class GainSet:
    """Matrices of a designed controller and their provenance.

    Attributes
    ----------
    controller : str
        Design kind: ``"lqr"``, ``"lqg"``, ``"ff_lqg"`` or ``"ff_pid"``.
    rate_hz : float
        Control rate the discrete design is for [Hz].
    K : numpy.ndarray, shape (m, n_aug) or (m, n_e)
        State feedback ``u̇_c = −K x̃`` on the winch-augmented state (eq. 6.9); an
        ``lqg`` design with disturbance feedback has ``K = [K_x K_s]`` on the whole
        estimator state ``[x̃; s]`` (eq. 6.21); (0, 0) for ``ff_pid``.
    Kff : numpy.ndarray, shape (m, 3)
        Feedforward gain of eq. 6.33, ``u̇_ff = −K_ff w`` with ``w`` the leash-force
        deviation per unit platform mass [m/s²]; (0, 0) if none.
    Kff_payout : numpy.ndarray, shape (m, 3)
        Payout-level feedforward of the FF+PID (``u_ff = −K_ff,u w`` [m]): eq. 6.33
        on the tether-only model with ``K = 0``, i.e. the payouts that cancel the static
        platform displacement caused by ``w``; (0, 0) if none.
    Ad, Bd, Cz : numpy.ndarray
        Discrete estimator model (augmented state + shaping filter, eq. 6.21) and the
        measurement matrix of ``z = [platform position; payouts]``.
    M : numpy.ndarray, shape (n_e, n_z)
        Innovation (current-estimator) gain: ``x̂ = x̂⁻ + M (z − Cz x̂⁻)``.
    P : numpy.ndarray, shape (n_e, n_e)
        Steady-state prior error covariance of the estimator.
    platform_position : numpy.ndarray, shape (3,)
        Operating point: equilibrium platform position [m].
    leash_force : numpy.ndarray, shape (3,)
        Operating point: equilibrium leash force on the platform [N].
    platform_mass : float
        Platform mass m_p [kg]; ``w = (F_leash − F_eq)/m_p`` (eq. 6.2).
    winch_positions : numpy.ndarray, shape (n, 3)
        Winch positions of the design geometry [m].
    Q_y, R : numpy.ndarray
        Output and input weights of eq. 6.9.
    scenario, geometry_hash : str
        Provenance: scenario name and hash of its geometry.
    sigma_gps, sigma_u : float
        Measurement noise standard deviations used by the Kalman design [m] (eq. 6.16).
    winch_zeta, winch_omega_n : float
        Winch model of eq. 6.3 [-], [rad/s].
    n_aug : int
        Number of winch-augmented states (177 for 3×10 tethers); the estimator state
        is ``[x̃ (n_aug); shaping states]``.
    notes : str
        Free text (e.g. the shaping-filter parameters), JSON-safe.
    """

    controller: str
    rate_hz: float
    K: np.ndarray = field(default_factory=_empty)
    Kff: np.ndarray = field(default_factory=_empty)
    Kff_payout: np.ndarray = field(default_factory=_empty)
    Ad: np.ndarray = field(default_factory=_empty)
    Bd: np.ndarray = field(default_factory=_empty)
    Cz: np.ndarray = field(default_factory=_empty)
    M: np.ndarray = field(default_factory=_empty)
    P: np.ndarray = field(default_factory=_empty)
    platform_position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    leash_force: np.ndarray = field(default_factory=lambda: np.zeros(3))
    platform_mass: float = 17.9
    winch_positions: np.ndarray = field(default_factory=_empty)
    Q_y: np.ndarray = field(default_factory=_empty)
    R: np.ndarray = field(default_factory=_empty)
    scenario: str = ""
    geometry_hash: str = ""
    sigma_gps: float = 0.005
    sigma_u: float = 0.001
    winch_zeta: float = 0.44
    winch_omega_n: float = 200.0
    n_aug: int = 0
    notes: str = ""

    @property
    def has_estimator(self) -> bool:
        """True if the set holds a Kalman estimator (LQG designs)."""
        return self.M.size > 0

    @property
    def has_feedforward(self) -> bool:
        """True if the set holds a feedforward gain."""
        return self.Kff.size > 0

    def save(self, path: str | Path) -> Path:
        """Write the set to ``path`` (``.npz`` appended if missing); return the path."""
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_name(path.name + ".npz")
        meta = {f.name: getattr(self, f.name) for f in fields(self) if f.name not in _ARRAYS}
        meta["format_version"] = FORMAT_VERSION
        arrays = {name: np.asarray(getattr(self, name), dtype=float) for name in _ARRAYS}
        np.savez(path, meta=np.array(json.dumps(meta)), **arrays)  # type: ignore[arg-type]
        return path

    def save_mat(self, path: str | Path) -> Path:
        """Write the set as a MATLAB ``.mat`` file (``scipy.io.savemat``; ``.mat`` appended
        if missing): one variable per matrix, the scalars and strings as variables of
        the same names, ``notes`` as its JSON text. For MATLAB users of the thesis'
        tools (``load('gains.mat')``); :meth:`load` reads ``.npz`` only."""
        import scipy.io

        path = Path(path)
        if path.suffix != ".mat":
            path = path.with_name(path.name + ".mat")
        data: dict[str, object] = {f.name: getattr(self, f.name) for f in fields(self)}
        data = {k: (np.asarray(v, dtype=float) if k in _ARRAYS else v) for k, v in data.items()}
        data["format_version"] = FORMAT_VERSION
        scipy.io.savemat(path, data, oned_as="column")
        return path

    def compensator_ss(self, *, feedforward: bool | None = None) -> object:
        """The LQG compensator as a discrete python-control ``StateSpace`` (``dt = 1/rate``).

        State ``x̂⁻`` (the prior estimate), input the measurement deviation
        ``z = [platform position − r_op; payouts]`` [m], output the commanded payout
        rate ``u̇_c`` [m/s] — exactly the update of :mod:`lar_controller.laws.lqg`
        without the drive limits::

            x̂ = (I − M C_z) x̂⁻ + M z,   u̇_c = −K x̂ (− K_ff w),   x̂⁻' = A_D x̂ + B_D u̇_c

        so ``A_c = (A_D − B_D K)(I − M C_z)``, ``B_c = (A_D − B_D K) M``,
        ``C_c = −K (I − M C_z)``, ``D_c = −K M`` (``K`` padded with zeros on the
        shaping states it does not act on). The output already carries the minus sign
        of ``u = −K x̂``: close the loop with ``control.feedback(plant, comp, sign=1)``.

        Parameters
        ----------
        feedforward : bool, optional, keyword-only
            Add the leash-force inputs ``w_x, w_y, w_z`` [m/s²] (the deviation per unit
            platform mass, eq. 6.2) through ``D = −K_ff`` (eq. 6.33). Default: when the
            set has a feedforward gain.

        Returns
        -------
        control.StateSpace
            Inputs ``z_x, z_y, z_z, z_u1 …`` (+ ``w_x, w_y, w_z``), outputs
            ``udot_c1 …``, states ``xhat0 …``; named ``"<controller>_compensator"``.

        Raises
        ------
        ControllerConfigError
            The set has no estimator (``lqr``, ``ff_pid``): its law is static.
        """
        import control

        if not self.has_estimator or self.K.size == 0:
            msg = (f"compensator_ss: {self.controller!r} gains have no Kalman estimator "
                   "(lqg or ff_lqg needed)")
            raise ControllerConfigError(msg)
        n_e, n_z = self.M.shape
        m = self.K.shape[0]
        Kx = np.hstack([self.K, np.zeros((m, n_e - self.K.shape[1]))])
        T_e = np.eye(n_e) - self.M @ self.Cz
        F = self.Ad - self.Bd @ Kx
        A, B, C, D = F @ T_e, F @ self.M, -Kx @ T_e, -Kx @ self.M
        inputs = ["z_x", "z_y", "z_z"] + [f"z_u{i + 1}" for i in range(n_z - 3)]
        ff = self.has_feedforward if feedforward is None else bool(feedforward)
        if ff:
            if not self.has_feedforward:
                msg = f"compensator_ss: {self.controller!r} gains have no feedforward gain"
                raise ControllerConfigError(msg)
            B = np.hstack([B, -self.Bd @ self.Kff])
            D = np.hstack([D, -self.Kff])
            inputs += ["w_x", "w_y", "w_z"]
        return control.ss(A, B, C, D, 1.0 / self.rate_hz, inputs=inputs,
                          outputs=[f"udot_c{i + 1}" for i in range(m)],
                          states=[f"xhat{i}" for i in range(n_e)],
                          name=f"{self.controller}_compensator")

    @classmethod
    def load(cls, path: str | Path) -> GainSet:
        """Read a set written by :meth:`save`.

        Raises
        ------
        ControllerConfigError
            Missing file, not a gain set, or another format version.
        """
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as data:
                meta = json.loads(str(data["meta"]))
                arrays = {name: np.array(data[name]) for name in _ARRAYS}
        except (OSError, KeyError, ValueError) as exc:
            msg = f"gain set {str(path)!r}: cannot read ({exc})"
            raise ControllerConfigError(msg) from None
        version = meta.pop("format_version", None)
        if version != FORMAT_VERSION:
            msg = f"gain set {str(path)!r}: format version {version!r}, expected {FORMAT_VERSION}"
            raise ControllerConfigError(msg)
        return cls(**meta, **arrays)


def geometry_hash(winch_positions: np.ndarray, platform_position: np.ndarray,
                  *extra: float) -> str:
    """A short, stable hash of a geometry (winches, operating point, extra numbers).

    Values are rounded to the millimetre so that re-solving the same equilibrium gives
    the same hash. A gain set may carry any other string (e.g. a hash of the scenario's
    geometry block); only equality matters.
    """
    values = np.concatenate([np.ravel(winch_positions), np.ravel(platform_position),
                             np.asarray(extra, dtype=float)])
    text = ",".join(f"{v:.3f}" for v in np.round(values, 3) + 0.0)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def check_compatible(
    gains: GainSet,
    geometry_hash: str,
    rate_hz: float,
    force: bool = False,
    *,
    winch_positions: np.ndarray | None = None,
    setpoint: np.ndarray | None = None,
    tol_m: float = 0.01,
) -> list[str]:
    """Refuse gains designed for another geometry or control rate.

    Parameters
    ----------
    gains : GainSet
        The gains to use.
    geometry_hash : str
        Hash of the geometry in use; ``""`` skips the hash comparison.
    rate_hz : float
        Control rate in use [Hz]; must equal ``gains.rate_hz`` (relative 1e-9).
    force : bool
        If true, return the mismatches instead of raising (the caller logs them).
    winch_positions : numpy.ndarray, optional, keyword-only
        Winch positions in use [m]; compared within ``tol_m``.
    setpoint : numpy.ndarray, optional, keyword-only
        Desired platform position [m]; must be the design operating point within
        ``tol_m`` (the linear controllers regulate about it).
    tol_m : float, keyword-only
        Position tolerance [m].

    Returns
    -------
    list of str
        The mismatches (empty if compatible); only returned when ``force`` is set or
        there are none.

    Raises
    ------
    GainCompatibilityError
        On any mismatch unless ``force``.
    """
    problems: list[str] = []
    if not math.isclose(float(rate_hz), float(gains.rate_hz), rel_tol=1e-9):
        problems.append(f"designed for {gains.rate_hz:g} Hz, used at {float(rate_hz):g} Hz")
    if geometry_hash and gains.geometry_hash and geometry_hash != gains.geometry_hash:
        problems.append(
            f"designed for geometry {gains.geometry_hash!r}, used with {geometry_hash!r}"
        )
    if winch_positions is not None and gains.winch_positions.size:
        W = np.asarray(winch_positions, dtype=float)
        if W.shape != gains.winch_positions.shape:
            problems.append(
                f"designed for {gains.winch_positions.shape[0]} winches, used with {W.shape[0]}"
            )
        elif np.max(np.abs(W - gains.winch_positions)) > tol_m:
            worst = float(np.max(np.abs(W - gains.winch_positions)))
            problems.append(f"winch positions differ from the design by up to {worst:.3f} m")
    if setpoint is not None:
        d = float(np.linalg.norm(np.asarray(setpoint, dtype=float) - gains.platform_position))
        if d > tol_m:
            problems.append(f"set point is {d:.3f} m from the design operating point")
    if problems and not force:
        origin = f" (scenario {gains.scenario!r})" if gains.scenario else ""
        msg = (f"{gains.controller} gains{origin} do not fit: " + "; ".join(problems)
               + "; redesign them or pass force=True")
        raise GainCompatibilityError(msg)
    return problems
