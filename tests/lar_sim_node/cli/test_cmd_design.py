"""``lar design``, ``lar bode``, ``lar fit-gm`` and the gains of a run (gain_design)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from lar_controller.gains import GainSet
from lar_sim_node.analysis.linearize import geometry_hash
from lar_sim_node.cli import main
from lar_sim_node.config.loader import load_scenario
from lar_sim_node.config.search import shipped_config_dir, shipped_data_dir
from lar_sim_node.design.gain_design import cache_path, resolve_controller_params
from lar_sim_node.errors import LarConfigError

REF = shipped_config_dir() / "scenarios" / "chapter6_may27.yaml"
RECORD = shipped_data_dir() / "chapter6_may27_synthetic.csv"


@pytest.fixture(scope="module")
def ff_pid_gains(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, object]]:
    out = tmp_path_factory.mktemp("gains") / "ref_ff_pid"
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["design", str(REF), "--controller", "ff_pid", "--out", str(out),
                     "--json"]) == 0
    return out.with_suffix(".npz"), json.loads(buf.getvalue())


def test_design_writes_gain_set_with_provenance(ff_pid_gains: tuple[Path, dict]) -> None:
    path, report = ff_pid_gains
    g = GainSet.load(path)
    sc = load_scenario(REF)
    assert report["out"] == str(path) and path.exists()
    assert g.controller == "ff_pid" and g.rate_hz == 10.0 and g.scenario == "chapter6_may27"
    assert g.geometry_hash == geometry_hash(sc) == report["geometry_hash"]
    np.testing.assert_allclose(np.diag(g.Q_y), [1e2] * 3)  # section 6.4.2's fictitious LQR
    assert g.n_aug == 177 and report["n_states"] == 168  # eqs. 6.2, 6.8
    # an upward leash-force gust (w_z > 0) is met by reeling in on every winch (docs/control.md)
    assert g.Kff.shape == (3, 3) and np.all(g.Kff[:, 2] > 0)
    np.testing.assert_allclose(g.leash_force, sc.leash_force.steady, atol=1.0)
    notes = json.loads(g.notes)
    assert notes["design"]["shaping_source"] == "table_6_3"


def test_gains_refused_for_another_rate_or_geometry(ff_pid_gains: tuple[Path, dict]) -> None:
    path, _ = ff_pid_gains
    sc = load_scenario(REF)
    ok = resolve_controller_params(sc, "ff_pid", {"gains": str(path)})
    assert ok["geometry_hash"] == geometry_hash(sc) and ok["kp"] == 0.4  # the scenario's PID
    fast = load_scenario(REF, ["controller.rate_hz=100"])
    with pytest.raises(LarConfigError, match="designed for 10 Hz, used at 100 Hz"):
        resolve_controller_params(fast, "ff_pid", {"gains": str(path)})
    wide = load_scenario(REF, ["geometry.base_radius_m=400"])
    with pytest.raises(LarConfigError, match="designed for geometry"):
        resolve_controller_params(wide, "ff_pid", {"gains": str(path)})
    forced = resolve_controller_params(wide, "ff_pid", {"gains": str(path), "force": True})
    assert forced["force"] is True


def test_relative_gains_path_is_relative_to_the_scenario(tmp_path: Path,
                                                          ff_pid_gains: tuple[Path, dict]) -> None:
    path, _ = ff_pid_gains
    sc_dir = tmp_path / "sc"
    sc_dir.mkdir()
    (sc_dir / "g.npz").write_bytes(path.read_bytes())
    text = REF.read_text().replace("../../data/", f"{shipped_data_dir()}/")
    scen = sc_dir / "mine.yaml"
    scen.write_text(text)
    sc = load_scenario(scen)
    out = resolve_controller_params(sc, "ff_pid", {"gains": "g.npz"})
    assert out["gains"] == str(sc_dir / "g.npz")
    with pytest.raises(LarConfigError, match=r"missing\.npz does not exist .*lar design"):
        resolve_controller_params(sc, "ff_pid", {"gains": "missing.npz"})


def test_auto_gains_use_the_cache(monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
                                  ff_pid_gains: tuple[Path, dict]) -> None:
    # a file already in the cache under the design key is used without designing again
    monkeypatch.setenv("LAR_GAINS_CACHE", str(tmp_path))
    sc = load_scenario(REF)
    target = cache_path(sc, "ff_pid")
    assert target.parent == tmp_path and "chapter6_may27-ff_pid-10hz-" in target.name
    target.write_bytes(ff_pid_gains[0].read_bytes())
    out = resolve_controller_params(sc, "ff_pid", {"gains": "auto"})
    assert out["gains"] == str(target)
    # the key depends on what the design depends on, not on the run
    assert cache_path(load_scenario(REF, ["simulation.duration_s=5"]), "ff_pid") == target
    assert cache_path(load_scenario(REF, ["wind.speed_mps=6"]), "ff_pid") != target


@pytest.mark.parametrize(("argv", "message"), [
    (["design", "chapter6_may27", "--controller", "lqg", "--q", "1", "2"],
     "--q takes one or three values"),
    (["design", "chapter6_may27", "--controller", "lqg", "--rate", "0"],
     "--rate must be finite and > 0"),
    (["design", "chapter6_may27", "--controller", "lqg", "--cache", "--q", "5"],
     "--cache stores the default design only"),
    (["bode", "chapter6_may27", "--winch", "4", "--out", "x.png"], r"--winch must be in 1\.\.3"),
    (["bode", "chapter6_may27", "--winch", "1", "--out", "x.txt"], "--out must end in .png"),
    (["fit-gm", "nope.csv"], "nope.csv: file not found"),
    (["fit-gm", str(RECORD), "--orders", "1,3,1"], "--orders: expected three of 1 or 2"),
])
def test_cli_errors_are_one_line_exit_2(argv: list[str], message: str,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    import re

    assert re.search(message, err), err


def test_bode_writes_png_and_reports_static_gain(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "bode.png"
    assert main(["bode", str(REF), "--winch", "1", "--out", str(out), "--json",
                 "--points", "60"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # paying out winch 1 (bearing 20 deg) lets the platform move away from it and drop
    g = rep["static_gain_m_per_m"]
    assert rep["n_states"] == 168 and all(v > 1e-3 for v in g)
    assert g[2] < 2.0  # a metre of payout moves the platform by less than 2 m


def test_fit_gm_recovers_table_6_3_z(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["fit-gm", str(RECORD), "--skip", "20", "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    wz, wy = rep["wz"], rep["wy"]
    assert wz["order"] == 1 and abs(wz["tau_s"] - 15.0) < 0.3 * 15.0
    assert abs(wz["sigma2"] - 6.66) < 0.25 * 6.66
    assert abs(wz["Q"] - 2 * wz["sigma2"] / wz["tau_s"]) < 1e-9  # Q = 2 sigma^2 / tau
    assert wy["order"] == 2 and abs(wy["omega_n_rad_s"] - 1.11) < 0.2 and wy["zeta"] < 0.3
    assert abs(wy["sigma2"] - 3.26) < 0.2 * 3.26


def test_simulate_reference_with_gain_file_and_mismatch(
        ff_pid_gains: tuple[Path, dict], capsys: pytest.CaptureFixture[str]) -> None:
    path, _ = ff_pid_gains
    base = ["simulate", str(REF), "--set", "controller.name=ff_pid",
            "--set", f"controller.gains={path}", "--duration", "3", "--json"]
    assert main(base) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["controller"] == "ff_pid" and rep["scenario"] == "chapter6_may27"
    assert max(rep["platform_std_m"]) < 0.05
    assert main([*base, "--set", "controller.rate_hz=100"]) == 2
    err = capsys.readouterr().err
    assert "designed for 10 Hz, used at 100 Hz" in err and len(err.strip().splitlines()) == 1


def test_design_lqg_disturbance_feedback_flag(tmp_path: Path) -> None:
    import contextlib
    import io

    paths = {}
    for tag, extra in (("df", []), ("plain", ["--no-disturbance-feedback"])):
        paths[tag] = tmp_path / f"lqg_{tag}.npz"
        with contextlib.redirect_stdout(io.StringIO()):
            assert main(["design", str(REF), "--controller", "lqg", "--out", str(paths[tag]),
                         "--json", *extra]) == 0
    df, plain = GainSet.load(paths["df"]), GainSet.load(paths["plain"])
    # K on [x~; s] (177 + 4 Table 6.3 shaping states) against K on x~ only
    assert df.K.shape == (3, 181) and plain.K.shape == (3, 177)
    assert json.loads(df.notes)["disturbance_feedback"] is True
    assert json.loads(plain.notes)["disturbance_feedback"] is False
    np.testing.assert_allclose(df.K[:, :177], plain.K, rtol=1e-6, atol=1e-9)
    # the z column of K_s reels in on every winch for an upward w_z, like K_ff
    assert np.all(df.K[:, 180] > 0)
    # auto detuning: a factor on the 5 mm GPS noise whose predicted command statistics
    # are within budget
    for g in (df, plain):
        det = json.loads(g.notes)["auto_detune"]
        assert det["ok"] and det["command_std_mps"] <= det["budget"]["command_std_mps"]
        assert g.sigma_gps == pytest.approx(det["factor"] * 0.005)
    assert json.loads(df.notes)["auto_detune"]["factor"] > 1.0  # 5 mm itself is too lively


def test_auto_detune_names_the_budget_it_cannot_meet(monkeypatch: pytest.MonkeyPatch) -> None:
    import lar_sim_node.design.gain_design as gd
    from lar_sim_node.errors import LarError

    monkeypatch.setattr(gd, "NOISE_BUDGET", (1e-6, 1e-6))  # no loop is that quiet
    with pytest.raises(LarError, match=r"even 64 x the GPS noise .* over budget"):
        gd.design_for_scenario(load_scenario(REF), "lqg")


def test_design_and_linearize_write_matlab_files(tmp_path: Path,
                                                 ff_pid_gains: tuple[Path, dict]) -> None:
    """``--format mat`` (and a ``.mat`` suffix) write MATLAB files with the same numbers."""
    import contextlib
    import io

    import scipy.io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["design", str(REF), "--controller", "ff_pid", "--out",
                     str(tmp_path / "g"), "--format", "mat", "--json"]) == 0
        assert main(["linearize", str(REF), "--out", str(tmp_path / "lm.mat"), "--json"]) == 0
    mat = scipy.io.loadmat(tmp_path / "g.mat")
    npz = GainSet.load(ff_pid_gains[0])
    np.testing.assert_array_equal(mat["Kff"], npz.Kff)
    np.testing.assert_array_equal(mat["Kff_payout"], npz.Kff_payout)
    assert str(mat["controller"][0]) == "ff_pid"
    lm = scipy.io.loadmat(tmp_path / "lm.mat")
    assert lm["A"].shape == (168, 168) and lm["B"].shape == (168, 3)
    np.testing.assert_array_equal(lm["platform_rows"].ravel(), [163, 164, 165, 166, 167, 168])
    assert str(lm["geometry_hash"][0]) == npz.geometry_hash
