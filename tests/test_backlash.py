"""TECS's throttle backlash compensation on the nominal approach, compensation on vs off on the same seed
(docs/autoland-setups.md, "Throttle backlash compensation"): what it achieves, the throttle at the demand
and the glide path held whatever the dead band; not a smaller throttle activity (measured there)."""

import numpy as np
import pytest

from mops.core.cases import Case
from setups.autoland_landing import approach
from setups.backlash_figure import PLANTS, fly, main, tracking

_DEG = np.pi / 180.0
_ON_OFF = [{"tecs_bl_comp": 1.0}, {"tecs_bl_comp": 0.0}]


def test_compensation_puts_the_throttle_at_the_demand_in_turbulence():
    """Nominal plant (0.3 deg dead band), turbulence and sensor noise, seed 5: the throttle behind the
    dead band follows the demanded throttle (RMS mismatch at least 50 % smaller; measured 72 %)."""
    on, off = approach(_ON_OFF, [Case("nominal")] * 2, sim="turbulence", duration=35.0, seed=5)
    mismatch = [np.sqrt(np.mean((r["thr1"] - r["ctrl_thr_demand"])[r.t >= 5.0] ** 2)) for r in (on, off)]
    assert mismatch[0] < 0.5 * mismatch[1]


def test_compensation_holds_the_glide_path_behind_a_wide_dead_band():
    """Calm air, a 1 deg dead band (the compensation's width set to it): without compensation the lever
    sits in the band and the glide path wanders; with it the RMS height off the beam is at least 50 %
    smaller (measured 0.44 -> 0.15 m) and no larger than on the nominal 0.3 deg plant plus 0.05 m."""
    wide = {"throttle_backlash": 1.0 * _DEG, "tecs_bl_width": 1.0 * _DEG}
    on, off, nominal = approach([{**_ON_OFF[0], **wide}, {**_ON_OFF[1], **wide}, _ON_OFF[0]],
                                [Case("nominal")] * 3, sim="calm", duration=35.0, seed=5)
    rms = [tracking(r, 5.0)[0] for r in (on, off, nominal)]
    assert rms[0] < 0.5 * rms[1]
    assert rms[0] < rms[2] + 0.05


def test_figure_of_the_compensation(tmp_path, capsys):
    """The thesis's Fig. 6.16 for this plant (:mod:`setups.backlash_figure`), short: with the
    compensation's width at the plant's dead band the compensated approach does not depend on the band
    (0.3 and 1 deg in turbulence alike within 2 %), the uncompensated one does (the lever moves less
    behind the wider band, the path is worse); the command writes the table and the figure."""
    turbulent = [p for p in PLANTS if p.sim == "turbulence"]
    assert [p.band_deg for p in turbulent] == [0.3, 1.0]
    (on_03, off_03), (on_1, off_1) = fly(turbulent, duration=30.0, x_start=-5500.0, seed=5)
    (rms_on_03, d_on_03), (rms_on_1, d_on_1) = tracking(on_03, 5.0), tracking(on_1, 5.0)
    (rms_off_1, d_off_1), d_off_03 = tracking(off_1, 5.0), tracking(off_03, 5.0)[1]
    assert rms_on_1 == pytest.approx(rms_on_03, rel=0.02) and d_on_1 == pytest.approx(d_on_03, rel=0.02)
    assert d_off_1 < 0.7 * d_off_03 and rms_off_1 > rms_on_1
    out = tmp_path / "bl.png"
    assert main(["--out", str(out), "--duration", "12", "--after", "5"]) == 0
    assert out.stat().st_size > 10_000
    assert len(capsys.readouterr().out.splitlines()) == 1 + len(PLANTS)
