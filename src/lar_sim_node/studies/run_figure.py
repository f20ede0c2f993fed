"""The picture of a run (``summary.png``): platform about the set point, tensions,
payouts, aerostat attitude -- from a run's histories, a run folder or any bag.

``lar run`` and ``lar simulate`` save :func:`summary_figure` of their histories into the
run folder; ``lar plot BAG|RUN_DIR`` draws the same from a bag (any bag of the LAR
topics, also one written before bags carried their provenance) or a run folder.
The figure is built without ``pyplot`` (no backend chosen, no global state): the
command saves it.

Panels (titles fixed, tests read them): ``platform position about the set point``
(x, y, z − r_d [m]; about the mean when the set point is unknown, and then titled
``platform position about its mean``), ``tether tensions at the load cells`` (T_1..T_n
[N], the top element of each tether, section 3.2), ``winch payouts`` (u_i [m]),
``aerostat attitude`` (roll, pitch, yaw [deg]; empty without an aerostat body).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["PANEL_TITLES", "RunSeries", "series_from_bag", "series_from_histories",
           "series_from_path", "series_from_run_dir", "summary_figure"]

PANEL_TITLES = ("platform position about the set point", "tether tensions at the load cells",
                "winch payouts", "aerostat attitude")


@dataclass(frozen=True)
class RunSeries:
    """The time series the summary figure draws (SI units, world frame).

    Attributes
    ----------
    title : str  Figure title.
    t : (k,) [s] and platform : (k, 3) [m]  Platform position samples.
    setpoint : (3,) [m] or None  Set point r_d (None: unknown, the mean is used).
    t_tension : (j,) [s] and tension : (j, n) [N]  Load cells of the tethers.
    t_payout : (i,) [s] and payout : (i, n) [m]  Winch payouts.
    t_attitude : (h,) [s] and euler : (h, 3) [rad]  Aerostat roll, pitch, yaw (NaN: none).
    """

    title: str
    t: np.ndarray
    platform: np.ndarray
    setpoint: np.ndarray | None
    t_tension: np.ndarray
    tension: np.ndarray
    t_payout: np.ndarray
    payout: np.ndarray
    t_attitude: np.ndarray
    euler: np.ndarray


def series_from_histories(hist: Mapping[str, np.ndarray], setpoint: np.ndarray | None,
                          title: str, *, every: int = 10) -> RunSeries:
    """Series of a run's 1 kHz histories (:class:`~lar_sim_node.sim.loop.RunResult`),
    every ``every``-th row (10: the rows the graph publishes as its 100 Hz truth)."""
    cut = slice(every - 1, None, every)
    t = np.asarray(hist["t"])[cut]
    n = np.asarray(hist["tether_tension_top"]).shape[1]
    euler = np.asarray(hist.get("aerostat_euler", np.full((len(hist["t"]), 3), np.nan)))[cut]
    payout = np.asarray(hist.get("payout", np.full((len(hist["t"]), n), np.nan)))[cut]
    return RunSeries(title, t, np.asarray(hist["platform_position"])[cut],
                     None if setpoint is None else np.asarray(setpoint, dtype=float),
                     t, np.asarray(hist["tether_tension_top"])[cut], t, payout, t, euler)


def series_from_bag(path: str | Path) -> RunSeries:
    """Series of a bag of the LAR topics: ``/lar/truth/platform`` and
    ``/lar/truth/aerostat`` (header stamps), ``/lar/load_cells``, ``/lar/winch/state``
    (each batch's samples at 2 ms); the set point from the bag's provenance, if any."""
    from lar_msgs import convert as cv
    from lar_msgs import topics as tp
    from lar_sim_node.errors import LarConfigError
    from lar_sim_node.io.bag import bag_topics, default_typestore, read_messages
    from lar_sim_node.io.provenance import bag_provenance

    types = bag_topics(path)
    if tp.TRUTH_PLATFORM not in types:
        raise LarConfigError(f"bag {path} has no {tp.TRUTH_PLATFORM}: not a bag of the LAR "
                             "graph (lar plot needs the platform truth)")
    ts = default_typestore()
    wanted = [n for n in (tp.TRUTH_PLATFORM, tp.TRUTH_AEROSTAT, tp.LOAD_CELLS, tp.WINCH_STATE)
              if n in types]
    rows: dict[str, list[tuple[float, np.ndarray]]] = {n: [] for n in wanted}
    for m in read_messages(path, wanted):
        msg: Any = ts.deserialize_cdr(m.data, m.msgtype)
        if m.topic == tp.TRUTH_PLATFORM:
            t, p, _ = cv.pose_from_msg(msg)
            rows[m.topic].append((t, p))
        elif m.topic == tp.TRUTH_AEROSTAT:
            t, _, e = cv.pose_from_msg(msg)
            o = msg.pose.orientation  # NaN without an aerostat body (the clamp hides it)
            rows[m.topic].append((t, e if np.isfinite([o.x, o.y, o.z, o.w]).all()
                                  else np.full(3, np.nan)))
        elif m.topic == tp.LOAD_CELLS:
            t, tension, _ = cv.load_cells_from_msg(msg)
            rows[m.topic].append((t, tension))
        else:
            b = cv.winch_state_from_msg(msg)
            for j in range(b.n_samples):
                rows[m.topic].append((b.t0 + j * 0.002, b.payout[j]))

    def arrays(name: str, width: int) -> tuple[np.ndarray, np.ndarray]:
        r = sorted(rows.get(name, []), key=lambda x: x[0])
        if not r:
            return np.zeros(0), np.zeros((0, width))
        return np.array([x[0] for x in r]), np.array([x[1] for x in r])

    t_pos, platform = arrays(tp.TRUTH_PLATFORM, 3)
    t_att, euler = arrays(tp.TRUTH_AEROSTAT, 3)
    t_ten, tension = arrays(tp.LOAD_CELLS, 1)
    t_pay, payout = arrays(tp.WINCH_STATE, 1)
    prov = bag_provenance(path)
    sp = None if prov is None else np.asarray(prov.setpoint_m, dtype=float)
    if sp is not None and not np.all(np.isfinite(sp)):
        sp = None
    name = f"{prov.scenario}, {prov.controller}, seed {prov.seed}" if prov else Path(path).name
    return RunSeries(f"{name} (bag {Path(path).name})", t_pos, platform, sp, t_ten, tension,
                     t_pay, payout, t_att, euler)


def series_from_run_dir(run_dir: str | Path) -> RunSeries:
    """Series of a ``lar run`` folder (the plant's histories,
    :func:`lar_sim_node.sim.chunks.load_histories`; the set point from ``params.yaml``)."""
    import yaml

    from lar_sim_node.errors import LarConfigError
    from lar_sim_node.sim.chunks import load_histories

    run_dir = Path(run_dir)
    hist = load_histories(run_dir)
    if hist is None:
        raise LarConfigError(f"{run_dir}: the plant wrote no histories")
    sp = None
    params = run_dir / "params.yaml"
    if params.is_file():
        doc = yaml.safe_load(params.read_text()) or {}
        ctrl = (doc.get("lar_controller") or {}).get("ros__parameters") or {}
        if "setpoint" in ctrl:
            sp = np.asarray(ctrl["setpoint"], dtype=float)
    return series_from_histories(hist, sp, f"run {run_dir.name}")


def series_from_path(path: str | Path) -> RunSeries:
    """Series of a bag (folder or ``.mcap``) or of a run folder (plant histories, else the
    one bag inside it). Raises ``LarConfigError`` when ``path`` is neither."""
    from lar_sim_node.errors import LarConfigError

    path = Path(path)
    if not path.exists():
        raise LarConfigError(f"{path} does not exist")
    if path.is_file() or (path / "metadata.yaml").is_file() or any(path.glob("*.mcap")):
        return series_from_bag(path)
    from lar_sim_node.sim.chunks import has_histories

    if has_histories(path):
        return series_from_run_dir(path)
    bags = sorted(p.parent for p in path.glob("*/metadata.yaml"))
    if len(bags) == 1:
        return series_from_bag(bags[0])
    raise LarConfigError(f"{path} is neither a bag nor a run folder (no plant histories, "
                         f"{len(bags)} bags inside)")


def summary_figure(s: RunSeries) -> Figure:
    """The four panels of the module docstring, 2 × 2, sharing the time axis [s]."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 7.5), layout="constrained")
    ax = fig.subplots(2, 2, sharex=True)
    ref = s.setpoint
    title = PANEL_TITLES[0]
    if ref is None:
        ref = np.nanmean(s.platform, axis=0) if len(s.platform) else np.zeros(3)
        title = "platform position about its mean"
    for k, name in enumerate("xyz"):
        ax[0, 0].plot(s.t, s.platform[:, k] - ref[k], label=f"{name} − {ref[k]:.3f} m", lw=0.8)
    ax[0, 0].set_title(title)
    ax[0, 0].set_ylabel("m")
    for i in range(s.tension.shape[1] if s.tension.size else 0):
        ax[0, 1].plot(s.t_tension, s.tension[:, i], label=f"T{i + 1}", lw=0.8)
    ax[0, 1].set_title(PANEL_TITLES[1])
    ax[0, 1].set_ylabel("N")
    for i in range(s.payout.shape[1] if s.payout.size else 0):
        ax[1, 0].plot(s.t_payout, s.payout[:, i], label=f"u{i + 1}", lw=0.8)
    ax[1, 0].set_title(PANEL_TITLES[2])
    ax[1, 0].set_ylabel("m")
    att = PANEL_TITLES[3]
    if s.euler.size and np.any(np.isfinite(s.euler)):
        for k, name in enumerate(("roll", "pitch", "yaw")):
            ax[1, 1].plot(s.t_attitude, np.degrees(s.euler[:, k]), label=name, lw=0.8)
    else:
        ax[1, 1].text(0.5, 0.5, "no aerostat body in this run", ha="center", va="center",
                      transform=ax[1, 1].transAxes)
    ax[1, 1].set_title(att)
    ax[1, 1].set_ylabel("deg")
    for a in ax.ravel():
        a.grid(True, lw=0.3)
        if a.get_lines():
            a.legend(loc="upper right", fontsize=8)
    for a in ax[1]:
        a.set_xlabel("t [s]")
    fig.suptitle(s.title)
    return fig
