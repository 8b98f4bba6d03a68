"""Calm simulations are calm from their first frame, and the SCA's alpha filter starts on the measured
alpha (models.scenarios.landing.LandingModel.initial_state)."""

from __future__ import annotations

import numpy as np
import pytest

from models.scenarios.landing import autoland_landing_model

LOG = ("wind_z", "meas_alpha", "ctrl_alpha_hat")
SECONDS = 4.0
SEED = 1  # landing 0 of seed 1 started in a 0.25 m/s vertical gust, the calm ones too


@pytest.fixture(scope="module")
def model():
    return autoland_landing_model()


def _fly(model, calm: bool) -> dict[str, np.ndarray]:
    batch = model.prepare_designs([{}], [{}], SECONDS, seed=SEED, calm=calm)
    dist = np.zeros_like(batch.disturbances) if calm else batch.disturbances
    raw = model.simulator(LOG, batch.n_frames).run(batch.x0, batch.params, dist, batch.sample)
    turbulence = batch.x0[model.nxc:][model.xd_slices["turbulence"]]
    return {**{k: v[0] for k, v in raw.logs.items()}, "turbulence": turbulence[:, 0]}


def test_a_calm_landing_has_no_gust_at_any_frame(model) -> None:
    calm = _fly(model, calm=True)
    assert np.all(calm["turbulence"] == 0.0)
    assert np.all(calm["wind_z"] == 0.0)  # the mean wind has no vertical part: any wind_z is a gust


def test_a_turbulent_landing_starts_in_its_drawn_gust(model) -> None:
    gusty = _fly(model, calm=False)
    assert np.any(gusty["turbulence"] != 0.0) and abs(gusty["wind_z"][0]) > 0.05  # [m/s]


@pytest.mark.parametrize("calm", [True, False], ids=["calm", "turbulence"])
def test_the_alpha_filter_starts_on_the_measured_alpha(model, calm: bool) -> None:
    run = _fly(model, calm)
    # frame 0: the law's alpha^ equals the vane's reading (before: the inertial alpha, 0.2 deg off in
    # landing 0 of seed 1); quantised readings, so within one sensor step is no transient
    gap0 = abs(run["ctrl_alpha_hat"][0] - run["meas_alpha"][0])
    assert gap0 < np.radians(0.01)
