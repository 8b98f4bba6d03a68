"""The flight control computer's measurements: 50 Hz sampling, transport delay, noise, bias, quantisation.

The sensor set follows the thesis's Table 2.2 and docs/models/rcam.md sec. 6: air data, inertial data, ILS
deviations, radio and barometric altitude, engine thrust. At every frame each channel is sampled as
``quantise(true + bias + sd * n)`` with ``n`` a unit normal sample (a disturbance input, drawn from
the landing's own generator), and the computer reads the sample taken ``fcc_delay_frames`` frames
earlier (2 frames = 0.04 s by default; the Monte Carlo set draws 2 to 4).

Noise levels and quanta are project assumptions (typical of ARINC 429 data words and transport
sensors); biases follow docs/models/autoland.md sec. 5.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np

from models.environment.units import DEG, FT, KT
from models.parameters import Parameter, ParameterSet

__all__ = ["Channel", "FCC_CHANNELS", "CHANNEL_NAMES", "NOISY_CHANNELS", "MAX_DELAY_FRAMES",
           "SENSOR_PARAMETERS", "sample", "delay", "initial_buffer"]

MAX_DELAY_FRAMES = 4  # the longest transport delay the buffer holds (docs/models/autoland.md sec. 5: 2 to 4)


@dataclass(frozen=True)
class Channel:
    """A measured signal: ``name``, ``unit``, resolution ``quantum`` (same unit; 0 = none), and the
    names of its noise standard deviation and bias parameters (None = noise-free / unbiased)."""

    name: str
    unit: str
    quantum: float
    noise: str | None = None
    bias: str | None = None


_ANGLE_Q = 180.0 / 2**15 * DEG  # rad: 15-bit BNR angle word (assumption)
_RATE_Q = 0.01 * DEG  # rad/s (assumption)
FCC_CHANNELS: tuple[Channel, ...] = (
    Channel("Vcas", "m/s", 0.0625 * KT, noise="noise_airspeed"),
    Channel("Vtas", "m/s", 0.0625 * KT, noise="noise_airspeed"),
    Channel("Vgnd", "m/s", 0.0625 * KT),
    Channel("p", "rad/s", _RATE_Q), Channel("q", "rad/s", _RATE_Q), Channel("r", "rad/s", _RATE_Q),
    Channel("phi", "rad", _ANGLE_Q), Channel("theta", "rad", _ANGLE_Q), Channel("psi", "rad", _ANGLE_Q),
    Channel("nx", "1", 0.001), Channel("ny", "1", 0.001), Channel("nz", "1", 0.001),
    Channel("gamma", "rad", _ANGLE_Q), Channel("chi", "rad", _ANGLE_Q),
    Channel("alpha", "rad", _ANGLE_Q, noise="noise_alpha", bias="bias_alpha"),
    Channel("h_dot", "m/s", 1.0 * FT / 60.0),
    Channel("gs_dev", "uA", 0.1, noise="noise_gs"),
    Channel("loc_dev", "uA", 0.1, noise="noise_loc"),
    Channel("h_radio", "m", 0.125 * FT, noise="noise_radio_altimeter", bias="bias_radio_altimeter"),
    Channel("h_baro", "m", 1.0 * FT, bias="bias_baro"),
    Channel("thrust1", "N", 10.0), Channel("thrust2", "N", 10.0),
)
CHANNEL_NAMES = tuple(c.name for c in FCC_CHANNELS)
NOISY_CHANNELS = tuple(c.name for c in FCC_CHANNELS if c.noise)  # one unit normal per frame each

_AS = "assumption: typical transport sensor, white at 50 Hz"
SENSOR_PARAMETERS = ParameterSet([
    Parameter("fcc_delay_frames", 2.0, "frames", "known",
              "docs/models/rcam.md sec. 6 (2 frames of 50 Hz); docs/models/autoland.md sec. 5: uniform 2 to 4", 0.0, MAX_DELAY_FRAMES,
              "transport delay of every measurement, whole frames"),
    Parameter("noise_airspeed", 0.2, "m/s", "known", _AS, 0.0, 5.0, "sd of Vcas and Vtas noise"),
    Parameter("noise_alpha", 0.05 * DEG, "rad", "known", _AS, 0.0, 2 * DEG, "sd of angle-of-attack noise"),
    Parameter("bias_alpha", 0.0, "rad", "uncertain", "docs/models/autoland.md sec. 5: normal, sd 0.2 deg", -2 * DEG, 2 * DEG),
    Parameter("noise_gs", 2.0, "uA", "environment", _AS, 0.0, 30.0, "sd of glide slope receiver noise"),
    Parameter("noise_loc", 2.0, "uA", "environment", _AS, 0.0, 30.0, "sd of localiser receiver noise"),
    Parameter("noise_radio_altimeter", 0.1, "m", "known", _AS, 0.0, 3.0, "sd of radio height noise"),
    Parameter("bias_radio_altimeter", 0.0, "m", "uncertain", "docs/models/autoland.md sec. 5: normal, sd 0.3 m", -3.0, 3.0),
    Parameter("bias_baro", 0.0, "m", "uncertain", "assumption: QFE set correctly (no bias)", -30.0, 30.0,
              "barometric height error"),
])


def _quantise(x: ca.SX, q: float) -> ca.SX:
    return q * ca.floor(x / q + 0.5) if q > 0 else x


def sample(true: Mapping[str, ca.SX], noise: ca.SX, p: Mapping[str, ca.SX],
           channels: Sequence[str] = CHANNEL_NAMES) -> ca.SX:
    """Sampled ``channels`` (a column in that order; all of :data:`CHANNEL_NAMES` by default) from the
    true signals by name, ``noise`` holding one unit normal sample per channel of :data:`NOISY_CHANNELS`."""
    unknown = sorted(set(channels) - set(CHANNEL_NAMES))
    if unknown:
        raise ValueError(f"unknown measurement channel(s) {unknown}; known: {list(CHANNEL_NAMES)}")
    out = []
    for c in (FCC_CHANNELS[CHANNEL_NAMES.index(n)] for n in channels):
        v = true[c.name]
        if c.bias:
            v = v + p[c.bias]
        if c.noise:
            v = v + p[c.noise] * noise[NOISY_CHANNELS.index(c.name)]
        out.append(_quantise(v, c.quantum))
    return ca.vertcat(*out)


def delay(sampled: ca.SX, buffer: ca.SX, frames: ca.SX) -> tuple[ca.SX, ca.SX]:
    """(measurement seen by the computer, next buffer) for a delay of ``frames`` whole frames.

    ``buffer`` holds the samples of the last :data:`MAX_DELAY_FRAMES` frames, newest first
    (``MAX_DELAY_FRAMES * n`` entries); ``frames`` is rounded to the nearest whole frame.
    """
    n = sampled.numel()
    past = [sampled] + [buffer[i * n:(i + 1) * n] for i in range(MAX_DELAY_FRAMES)]
    k = ca.floor(frames + 0.5)
    seen = past[MAX_DELAY_FRAMES]
    for i in reversed(range(MAX_DELAY_FRAMES)):
        seen = ca.if_else(k <= i, past[i], seen)
    return seen, ca.vertcat(*past[:MAX_DELAY_FRAMES])


def initial_buffer(sampled: np.ndarray) -> np.ndarray:
    """A buffer as if the channels had read ``sampled`` (n,) or (n, N) for the last frames."""
    return np.concatenate([np.asarray(sampled, dtype=float)] * MAX_DELAY_FRAMES, axis=0)
