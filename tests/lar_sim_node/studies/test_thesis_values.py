"""config/thesis/values.yaml (shipped in lar_sim_node/resources): schema, and every printed value
found in the seed text."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest
import yaml

from lar_sim_node.studies.thesis import thesis_table, values_path

SEED_NAME = "000_cdfe664e11223e76.txt"
WINDOW = 40  # lines either side of a table's anchor (caption) searched for its values


def seed_text() -> str | None:
    """The thesis text: ``shared/seed`` beside the clone (CI), or above a worktree."""
    root = Path(__file__).resolve().parents[3]  # the checkout
    for base in (root, *root.parents):
        p = base / "shared" / "seed" / SEED_NAME
        if base != root and p.is_file():
            return p.read_text(encoding="utf-8")
    return None


NUMBER = r"-?\d+(?:\.\d+)?"


def printed_number(key: str, printed: str, unit: str = "") -> float | None:
    """The number a ``printed`` string states for entry ``key`` (in ``unit``), or None when it
    cannot say.

    A plain number; ``10^{n}``; one number followed by the entry's unit ("peak at 2 Hz");
    a complex pair ``a \\pm bi`` gives ``a`` to a ``re``/``real`` key, ``b`` to ``im``/``imag``.
    Anything else ("-5/3", "E = 5 GPa" for a value in Pa) is only searched for in the seed.
    """
    if re.fullmatch(NUMBER, printed):
        return float(printed)
    if m := re.fullmatch(r"10\^\{(-?\d+)\}", printed):
        return 10.0 ** int(m.group(1))
    if unit and (m := re.fullmatch(rf"(?:.*\s)?({NUMBER})\s*{re.escape(unit)}", printed)) \
            and len(re.findall(NUMBER, printed)) == 1:
        return float(m.group(1))
    if m := re.fullmatch(rf"({NUMBER})\s*\\pm\s*({NUMBER})\s*i", printed):
        part = key.rsplit(".", 1)[-1]
        return float(m.group(1) if part in ("re", "real") else m.group(2)) \
            if part in ("re", "real", "im", "imag") else None
    return None


def test_printed_number_forms():
    assert printed_number("a", "-0.145") == -0.145
    assert printed_number("q", "10^{6}") == 1e6
    assert printed_number("eigenvalue.real", "-0.145 \\pm 0.850i") == -0.145
    assert printed_number("x.im", "0.0034 \\pm 0.0005 i") == 0.0005
    assert printed_number("x", "0.0034 \\pm 0.0005 i") is None
    assert printed_number("slope", "-5/3") is None
    assert printed_number("f", "peak at 2 Hz", "Hz") == 2.0
    assert printed_number("v", "12 cm/s", "m/s") is None
    assert printed_number("E", "E = 5 GPa", "Pa") is None


DATA = yaml.safe_load(values_path().read_text(encoding="utf-8"))
TABLES = sorted(DATA)


@pytest.mark.parametrize("table", TABLES)
def test_every_entry_has_a_finite_value_and_a_unit(table):
    entry = DATA[table]
    assert isinstance(entry.get("caption"), str) and entry["caption"]
    rows = thesis_table(table)
    assert rows
    for key, tv in rows.items():
        assert math.isfinite(tv.value), key
        assert isinstance(tv.unit, str) and tv.unit.strip(), key
        if not tv.printed:
            assert tv.note, f"{key}: neither printed nor a note saying why not"
        printed = printed_number(key, tv.printed, tv.unit)
        if printed is not None:
            assert printed == tv.value, key


@pytest.mark.parametrize("table", TABLES)
def test_printed_values_appear_near_their_anchor_in_the_seed(table):
    text = seed_text()
    assert text is not None, (
        f"the thesis text shared/seed/{SEED_NAME} must sit beside the checkout (CI lays "
        "shared/ next to the clone); without it no transcribed value can be checked")
    anchor = DATA[table].get("anchor")
    lines = text.splitlines()
    assert anchor, f"{table}: no anchor"
    at = [i for i, line in enumerate(lines) if anchor in line]
    assert at, f"{table}: anchor {anchor!r} not in the seed text"
    block = "\n".join(lines[max(at[0] - WINDOW, 0):at[0] + WINDOW])
    missing = [k for k, tv in thesis_table(table).items() if tv.printed and not re.search(
        r"(?<![\d.])" + re.escape(tv.printed) + r"(?![\d])", block)]
    assert not missing, f"{table}: not found near {anchor!r}: {missing}"


def test_flight_scenarios_carry_table_4_1_and_4_2(scenario):
    flights = {"flight_1": "flight_2004_03_11", "flight_2": "flight_2004_03_23",
               "flight_3": "flight_2004_04_21", "flight_4": "flight_2004_06_15"}
    t41, t42 = thesis_table("table_4_1"), thesis_table("table_4_2")
    for f, name in flights.items():
        sc = scenario(name)
        g = sc.geometry
        assert g.base_radius == t41[f"{f}.base_radius"].value
        assert math.degrees(g.zenith) == pytest.approx(t41[f"{f}.zenith"].value)
        assert math.degrees(g.azimuth) == pytest.approx(t41[f"{f}.azimuth"].value)
        assert sc.aerostat.net_lift == t41[f"{f}.net_lift"].value
        assert g.platform_target()[2] == pytest.approx(t41[f"{f}.platform_height"].value,
                                                       abs=0.1)
        assert sc.wind.speed == t42[f"{f}.wind_speed"].value
        assert math.degrees(sc.wind.direction) == pytest.approx(t42[f"{f}.wind_direction"].value)
        assert sc.wind.turbulence_intensity == t42[f"{f}.turbulence_intensity"].value
