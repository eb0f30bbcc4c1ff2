"""The numbers the docs quote are the numbers the code gives (10 s runs, a few seconds)."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest

import deltarobot as dr
from deltarobot.studies.pareto import DEFAULT_GRIDS

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


@pytest.fixture(scope="module")
def circle():
    return dr.load_scenario("thesis-circle")


def _mrad(m) -> list[float]:
    return [1e3 * v for v in m.rms_joint_error_rad]


def test_the_simulator_page_quotes_the_measured_joint_rms(circle):
    quoted = re.search(
        r"joint RMS ([\d.]+) / ([\d.]+) / ([\d.]+) mrad both",
        (ROOT / "docs" / "simulator.md").read_text(),
    )
    assert quoted, "docs/simulator.md no longer quotes the joint RMS of thesis-circle"
    for name in ("thesis-circle", "thesis-circle-digital"):
        measured = _mrad(dr.simulate(dr.load_scenario(name)).metrics)
        assert [f"{v:.3f}" for v in measured] == list(quoted.groups()), name


def test_the_readme_run_printout_is_what_run_prints(circle):
    row = re.search(r"\nanftsmc  ([\d.]+) ([\d.]+) ([\d.]+)  ([\d.]+) ([\d.]+)", README)
    assert row, "the README's run printout has no anftsmc row"
    m = dr.simulate(circle).metrics
    assert [f"{v:.3g}" for v in _mrad(m)] == list(row.groups()[:3])
    assert [f"{1e3 * v:.3g}" for v in m.rms_xyz_error_m[:2]] == list(row.groups()[3:])


@pytest.mark.parametrize(
    ("label", "scenario", "controller"),
    [
        ("ANFTSMC, tuned gains", "thesis-circle", "anftsmc"),
        ("ANFTSMC, published gains", "thesis-circle", "anftsmc-thesis"),
        ("CSMC, tuned", "thesis-circle", "csmc"),
        ("CSMC, Table 5.2 rescaled to SI", "thesis-circle", "csmc-thesis"),
        ("ANFTSMC tuned, figure-8", "thesis-figure8", "anftsmc"),
        ("ANFTSMC tuned, sampled at 1 kHz", "thesis-circle-digital", "anftsmc"),
    ],
)
def test_the_readme_claims_table_in_mrad(label, scenario, controller):
    row = re.search(rf"\n\| {re.escape(label)}[^|]* \| ([\d.]+) \| ([\d.]+) / ([\d.]+) \|", README)
    assert row, f"README: no row {label!r} with joint RMS [mrad] and X/Y RMS [mm]"
    m = dr.simulate(dr.load_scenario(scenario).with_controller(controller)).metrics
    assert float(row[1]) == pytest.approx(max(_mrad(m)), rel=0.05)
    for quoted, value in zip(row.groups()[1:], m.rms_xyz_error_m[:2], strict=True):
        assert float(quoted) == pytest.approx(1e3 * value, rel=0.1, abs=0.001)


def _range(spec: str) -> tuple[str, int]:
    """``"lam=20:320:5:log"`` as ``("20…320", 5)``."""
    lo, hi, n, _ = spec.split("=")[1].split(":")
    return f"{lo}…{hi}", int(n)


def test_the_studies_page_gives_the_pareto_defaults_of_the_code():
    text = " ".join((ROOT / "docs" / "studies.md").read_text().split())
    (lam, k_s), (k, eps) = DEFAULT_GRIDS["CSMC"], DEFAULT_GRIDS["ANFTSMC"]
    assert DEFAULT_GRIDS["RNFTSMC"] == DEFAULT_GRIDS["ANFTSMC"]
    quoted = (
        f"CSMC `lam × k_s` (Λ {_range(lam)[0]}, K_s {_range(k_s)[0]}), ANFTSMC and RNFTSMC "
        f"`k × epsilon` (k {_range(k)[0]}, tanh ε {_range(eps)[0]})"
    )
    assert quoted in text
    assert {_range(g)[1] * _range(h)[1] for g, h in DEFAULT_GRIDS.values()} == {20}
    assert f"{_range(lam)[1]} × {_range(k_s)[1]} log-spaced points each" in text
    assert text.count("points each") == 2 and "20 points each" in text


# docs/controllers.md is left to its own rework (its results table predates the units)
UNIT_CHECKED = sorted(
    p for p in [ROOT / "README.md", *(ROOT / "docs").glob("*.md")] if p.name != "controllers.md"
)


@pytest.mark.parametrize("doc", UNIT_CHECKED, ids=lambda p: p.name)
def test_joint_errors_are_quoted_in_mrad(doc):
    text = " ".join(doc.read_text().split())
    in_rad = re.findall(r"joint RMS[^.;|]{0,40}?\d(?:\.\d+)?(?:e-\d+)? rad\b(?! \(2 mrad\))", text)
    in_rad = [q for q in in_rad if not q.endswith("0.002 rad")]  # the thesis's own claim
    assert not in_rad, f"{doc.name} quotes joint RMS errors in rad (docs/metrics.md: mrad)"
    assert "joint RMS [rad]" not in text


@pytest.mark.parametrize(
    ("label", "scenario", "controller", "set_up"),
    [
        ("DOB-CSMC, compensated", "thesis-circle-drive-compensated", "dob-csmc", {}),
        ("DOB-ANFTSMC, compensated", "thesis-circle-drive-compensated", "dob-anftsmc", {}),
        (
            "TDE-NFTSMC, delay and gear compensation",
            "thesis-circle-drive",
            "tde-nftsmc",
            {"delay_compensation": "align", "gear_compensation": True},
        ),
    ],
)
def test_the_readme_rows_beyond_the_thesis(label, scenario, controller, set_up):
    row = re.search(
        rf"\n\| {re.escape(label)}[^|]* \| \**([\d.]+)\** \| \**([\d.]+) / ([\d.]+)\** \| (\d+) \|",
        README,
    )
    assert row, f"README: no row {label!r} beyond the thesis"
    sc = dataclasses.replace(dr.load_scenario(scenario), **set_up).with_controller(controller)
    m = dr.simulate(sc).metrics
    assert float(row[1]) == pytest.approx(max(_mrad(m)), rel=0.02)
    for quoted, measured in zip(row.groups()[1:3], m.rms_xyz_error_m[:2], strict=True):
        assert float(quoted) == pytest.approx(1e3 * measured, abs=0.006)
    assert float(row[4]) == pytest.approx(m.chattering_Nm_per_s, rel=0.05)
