"""``lar wind generate | psd | fit`` end to end (in-process, real scenario files)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from lar_sim_node.cli import main
from lar_sim_node.config.loader import load_scenario
from lar_sim_node.plant import build_scenario_wind


def test_generate_writes_documented_npz_same_as_simulate(tmp_path: Path) -> None:
    out = tmp_path / "w.npz"
    assert main(["wind", "generate", "flight_2004_03_11", "--duration", "60", "--seed", "3",
                 "--out", str(out), "--heights", "100,300"]) == 0
    with np.load(out) as z:
        d = {k: z[k] for k in z.files}
    meta = json.loads(str(d["metadata"]))
    assert meta["scenario"] == "flight_2004_03_11" and meta["seed"] == 3
    np.testing.assert_allclose(d["heights"], [100.0, 175.4, 300.0])
    assert d["t"].shape == (601,) and d["wind"].shape == (601, 3, 3)
    assert int(d["reference_index"]) == 1
    # the same field the plant builds for this scenario and seed
    sc = load_scenario("flight_2004_03_11")
    field = build_scenario_wind(sc, duration=60.0, seed=3)
    np.testing.assert_array_equal(d["wind"], field.series(d["t"], d["points"]))
    # components: the wind in the mean-wind frame (θ_w = 185°)
    th = math.radians(185.0)
    u = d["wind"][..., 0] * math.cos(th) + d["wind"][..., 1] * math.sin(th)
    np.testing.assert_allclose(d["components"][..., 0], u, rtol=1e-12, atol=1e-12)
    assert d["mean_speed"][1] == pytest.approx(4.94, rel=1e-6)
    assert d["sigma_target"][1, 0] == pytest.approx(0.14 * 4.94, rel=1e-6)


def test_psd_png_and_fit_round_trip(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "w.npz"
    assert main(["wind", "generate", "flight_2004_03_11", "--duration", "600", "--out", str(out),
                 "--heights", "175.4", "--dt", "0.2"]) == 0
    png = tmp_path / "psd.png"
    assert main(["wind", "psd", str(out), "--out", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = capsys.readouterr().out
    slopes = [float(s.split()[1].rstrip(",")) for s in text.split("slopes ")[1].split(", ")[:3]
              if s]
    assert all(abs(s + 5.0 / 3.0) < 0.15 for s in slopes), text
    # write the platform record as the anemometer would and fit it back
    with np.load(out) as z:
        t, w = z["t"], z["wind"][:, 0, :]
    csv = tmp_path / "rec.csv"
    np.savetxt(csv, np.column_stack([t, np.hypot(w[:, 0], w[:, 1]),
                                     np.degrees(np.arctan2(w[:, 1], w[:, 0]))]),
               delimiter=",", header="time_s,speed_mps,direction_deg", comments="")
    assert main(["wind", "fit", str(csv), "--height", "175.4", "--degree", "0", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["scenario_wind"]["speed_mps"] == pytest.approx(4.94, rel=0.05)
    assert abs(math.remainder(res["scenario_wind"]["direction_deg"] - 185.0, 360.0)) < 3.0
    # a 600-s record: σ_u within 25 % of the scenario's intensity 0.14
    assert res["turbulence_intensity"] == pytest.approx(0.14, rel=0.25)


@pytest.mark.parametrize(
    ("argv", "status", "match"),
    [
        (["wind", "generate", "calm", "--duration", "-1"], 2, r"--duration must be > 0 s"),
        (["wind", "generate", "calm", "--duration", "5", "--heights", "a,b"], 2,
         r"--heights: expected comma-separated metres"),
        (["wind", "generate", "flight_2004_03_11", "--duration", "5", "--set",
          "wind.turbulence_intensity=-1"], 2, r"wind.turbulence_intensity: must be in \[0, 1\]"),
        (["wind", "fit", "nowhere.csv"], 2, r"wind record nowhere.csv: cannot read"),
        (["wind", "psd", "nowhere.npz"], 2, r"nowhere.npz: not a readable wind .npz file"),
    ],
)
def test_cli_errors_are_one_line(argv: list[str], status: int, match: str,
                                 capsys: pytest.CaptureFixture[str], tmp_path: Path,
                                 monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(argv) == status
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    import re

    assert re.search(match, err), err


def test_psd_of_steady_wind_is_an_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "calm.npz"
    assert main(["wind", "generate", "symmetric", "--duration", "60", "--out", str(out),
                 "--set", "wind.turbulence_intensity=0"]) == 0
    assert main(["wind", "psd", str(out)]) == 2  # the user's input: exit 2
    assert "steady wind (no turbulence) has no gust PSD" in capsys.readouterr().err
