"""Toy rig for the controller tests: three winches, measurement builder (no plant needed)."""

from __future__ import annotations

import numpy as np

from lar_controller.interface import Measurement

R_B = 200.0  # [m] winch-circle radius of the toy rig
WINCHES = np.array(
    [[R_B * np.cos(a), R_B * np.sin(a), 0.0] for a in np.deg2rad([0.0, 120.0, 240.0])]
)
SETPOINT = np.array([0.0, 0.0, 175.0])


def make_measurement(
    position: np.ndarray,
    payout: np.ndarray | None = None,
    payout_rate: np.ndarray | None = None,
    *,
    t: float = 0.0,
    leash_force: np.ndarray | None = None,
) -> Measurement:
    """A measurement with the given platform position and defaults elsewhere."""
    n = WINCHES.shape[0]
    return Measurement(
        t=t,
        platform_position=np.asarray(position, dtype=float),
        aerostat_position=np.full(3, np.nan),
        payout=np.zeros(n) if payout is None else np.asarray(payout, dtype=float),
        payout_rate=np.zeros(n) if payout_rate is None else np.asarray(payout_rate, dtype=float),
        tether_tension=np.full(n, 1000.0),
        leash_tension=2000.0,
        leash_force=np.array([0.0, 0.0, 2000.0]) if leash_force is None else leash_force,
    )




def quasi_static_jacobian(r0: np.ndarray, winches: np.ndarray = WINCHES) -> np.ndarray:
    """∂r/∂u of a rig of straight inextensible tethers at ``r0``.

    Paying out tether ``i`` by ``u_i`` lengthens it by ``u_i``: ``N (r − r0) = u`` with
    ``N`` the unit vectors winch → platform, hence ``r = r0 + N⁻¹ u``.
    """
    N = (r0 - winches) / np.linalg.norm(r0 - winches, axis=1)[:, None]
    return np.linalg.inv(N)


def run_quasi_static(
    controller: object,
    r0: np.ndarray,
    *,
    J: np.ndarray | None = None,
    t_end: float = 60.0,
    rate_hz: float = 10.0,
    activate_at: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Close the loop around ``r = r0 + J u`` with perfect winches (u integrates u̇).

    The controller is activated at ``activate_at`` (default ``r0``). Returns the
    platform positions (k, 3), payouts (k, n) and commands (k, n).
    """
    J = quasi_static_jacobian(r0) if J is None else J
    dt = 1.0 / rate_hz
    u = np.zeros(WINCHES.shape[0])
    u_dot = np.zeros_like(u)
    rs, us, cmds = [], [], []
    controller.activate(make_measurement(r0 if activate_at is None else activate_at, u, u_dot))  # type: ignore[attr-defined]
    for k in range(round(t_end * rate_hz)):
        r = r0 + J @ u
        u_dot = controller.update(make_measurement(r, u, u_dot, t=k * dt), dt)  # type: ignore[attr-defined]
        u = u + u_dot * dt
        rs.append(r)
        us.append(u.copy())
        cmds.append(u_dot.copy())
    return np.array(rs), np.array(us), np.array(cmds)


PLATFORM_MASS = 17.9  # [kg]


def toy_tether_model(
    r0: np.ndarray = SETPOINT, *, k: float = 5000.0, c: float = 60.0, m: float = PLATFORM_MASS
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Linear model of a point-mass platform on three straight elastic tethers.

    States in the eq. 6.2 order ``[ẋ, x, ẏ, y, ż, z]`` (deviations), inputs the payouts
    ``u`` [m] (paying out relaxes tether ``i``: force ``+k u_i n_i``), disturbance the
    leash force per unit mass [m/s²] (eq. 6.2), output the platform position.
    Returns ``A (6×6), B (6×3), G (6×3), C (3×6)``.
    """
    n = (r0 - WINCHES) / np.linalg.norm(r0 - WINCHES, axis=1)[:, None]  # winch -> platform
    Ks = k * n.T @ n
    vel, pos = [0, 2, 4], [1, 3, 5]
    A = np.zeros((6, 6))
    A[np.ix_(vel, pos)] = -Ks / m
    A[np.ix_(vel, vel)] = -c / m * np.eye(3)
    A[pos, vel] = 1.0
    B = np.zeros((6, 3))
    B[vel, :] = k * n.T / m
    G = np.zeros((6, 3))
    G[vel, [0, 1, 2]] = 1.0
    C = np.zeros((3, 6))
    C[[0, 1, 2], pos] = 1.0
    return A, B, G, C


LEASH_EQ = np.array([0.0, 0.0, 2000.0])  # [N] equilibrium leash force of the toy rig


def gm_record(
    rng: np.random.Generator,
    n: int,
    dt: float,
    *,
    tau: tuple[float, float, float] = (4.0, 4.0, 2.0),
    sigma: tuple[float, float, float] = (0.3, 0.3, 1.0),
) -> np.ndarray:
    """First-order Gauss–Markov disturbance record (n, 3) [m/s²], exact discretisation."""
    phi = np.exp(-dt / np.asarray(tau))
    s = np.asarray(sigma)
    e = rng.standard_normal((n, 3)) * s * np.sqrt(1.0 - phi**2)
    w = np.zeros((n, 3))
    w[0] = s * rng.standard_normal(3)
    for k in range(1, n):
        w[k] = phi * w[k - 1] + e[k]
    return w


def simulate_linear(
    controller: object,
    model: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    w: np.ndarray,
    *,
    dt_plant: float = 0.002,
    rate_hz: float = 10.0,
    sigma_gps: float = 0.0,
    rng: np.random.Generator | None = None,
) -> dict[str, np.ndarray]:
    """Close a controller around the toy tether model with eq. 6.3 winches.

    The plant (augmented with the winch dynamics, ZOH at ``dt_plant``) is driven by the
    disturbance record ``w`` (one row per plant step); the controller runs every
    ``1/rate_hz`` s on the platform position (+ GPS noise), payouts, payout rates and
    the leash force ``F_eq + m_p w``. Returns platform deviations, commands, payouts.
    """
    import scipy.linalg

    from lar_controller.design.augment import augment_winch

    A, B, G, C = model
    At, Bt, Gt, Ct = augment_winch(A, B, G, C)
    n, m = At.shape[0], 3
    E = scipy.linalg.expm(np.block([[At, Bt, Gt], [np.zeros((2 * m, n + 2 * m))]]) * dt_plant)
    Ad, Bd, Gd = E[:n, :n], E[:n, n:n + m], E[:n, n + m:]
    iu, iud = n - 9 + 2 + 3 * np.arange(3), n - 9 + 1 + 3 * np.arange(3)
    every = round(1.0 / (rate_hz * dt_plant))
    x = np.zeros(n)
    u_c = np.zeros(m)
    rng = rng or np.random.default_rng(0)
    ys, cmds, pays = [], [], []

    def meas(k: int) -> object:
        r = SETPOINT + Ct @ x + sigma_gps * rng.standard_normal(3)
        return make_measurement(r, x[iu], x[iud], t=k * dt_plant,
                                leash_force=LEASH_EQ + PLATFORM_MASS * w[k])

    controller.activate(meas(0))  # type: ignore[attr-defined]
    for k in range(w.shape[0]):
        if k % every == 0:
            u_c = controller.update(meas(k), 1.0 / rate_hz)  # type: ignore[attr-defined]
            cmds.append(u_c.copy())
        x = Ad @ x + Bd @ u_c + Gd @ w[k]
        ys.append(Ct @ x)
        pays.append(x[iu].copy())
    return {"y": np.array(ys), "cmd": np.array(cmds), "payout": np.array(pays)}
