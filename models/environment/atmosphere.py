"""International Standard Atmosphere (troposphere) and airspeed conversions, for CasADi SX or floats.

Relations from ISO 2533:1975 / ICAO Doc 7488: geopotential altitude H = r z / (r + z) with
r = 6 356 766 m, T = T0 - L H, p = p0 (T / T0)^(g0 / (L R)), rho = p / (R T), a = sqrt(kappa R T),
with g0 = 9.80665 m/s^2 (the ISA's own constant; the RCAM dynamics keep g = 9.81).

A temperature offset dT_isa [K] shifts the temperature at a given altitude and leaves the pressure of
the standard atmosphere (assumption: the altitude is read as pressure altitude, as is usual in flight
simulation), so that density falls on hot days. Calibrated airspeed from the compressible (subsonic)
pitot relation (Anderson, "Introduction to Flight", isentropic flow, kappa = 1.4).

Functions accept CasADi SX/MX symbols or Python floats (then return floats).
"""

from __future__ import annotations

from typing import NamedTuple, TypeVar

import casadi as ca

from models.parameters import Parameter, ParameterSet

__all__ = [
    "T0", "P0", "RHO0", "A0", "R_AIR", "G0", "KAPPA", "LAPSE", "R_EARTH",
    "ATMOSPHERE_PARAMETERS", "Air", "geopotential_altitude", "isa", "cas_from_tas", "tas_from_cas",
]

S = TypeVar("S", ca.SX, ca.MX, float)

T0 = 288.15  # K, ISA sea-level temperature (ISO 2533)
P0 = 101_325.0  # Pa, ISA sea-level pressure (ISO 2533)
R_AIR = 287.05287  # J/(kg K), specific gas constant of dry air (ISO 2533)
G0 = 9.80665  # m/s^2, standard gravity of the ISA relations (ISO 2533)
KAPPA = 1.4  # ratio of specific heats of air (ISO 2533)
LAPSE = 0.0065  # K/m, tropospheric lapse rate (ISO 2533)
R_EARTH = 6_356_766.0  # m, earth radius for geopotential altitude (ISO 2533)
RHO0 = P0 / (R_AIR * T0)  # kg/m^3, 1.2250 (the published RCAM's constant density)
A0 = (KAPPA * R_AIR * T0) ** 0.5  # m/s, 340.29 sea-level speed of sound
_EXPONENT = G0 / (LAPSE * R_AIR)  # 5.2559, pressure exponent of the troposphere

ATMOSPHERE_PARAMETERS = ParameterSet([
    Parameter("airport_elevation", 0.0, "m", "environment",
              "docs/models/rcam.md sec. 6 (atmosphere); range from docs/models/autoland.md sec. 5 (0 to 1800 m) widened",
              lower=-500.0, upper=4000.0,
              description="geometric elevation of the runway threshold above mean sea level"),
    Parameter("isa_dT", 0.0, "K", "environment",
              "docs/models/rcam.md sec. 6; range from docs/models/autoland.md sec. 5 (-15 to +30 K) widened",
              lower=-40.0, upper=45.0, description="temperature offset from ISA"),
])


class Air(NamedTuple):
    """Static air state: temperature T [K], pressure p [Pa], density rho [kg/m^3], sound speed a [m/s]."""

    T: S
    p: S
    rho: S
    a: S


def geopotential_altitude(z: S) -> S:
    """Geopotential altitude [m] of the geometric altitude z [m] above mean sea level."""
    return R_EARTH * z / (R_EARTH + z)


def isa(z: S, dT_isa: S = 0.0) -> Air:
    """ISA troposphere at geometric altitude z [m] (valid below 11 km) with temperature offset [K]."""
    T_std = T0 - LAPSE * geopotential_altitude(z)
    p = P0 * ca.exp(_EXPONENT * ca.log(T_std / T0))
    T = T_std + dT_isa
    return Air(T=T, p=p, rho=p / (R_AIR * T), a=ca.sqrt(KAPPA * R_AIR * T))


def cas_from_tas(V_tas: S, air: Air) -> S:
    """Calibrated airspeed [m/s] from true airspeed [m/s] in the given air (subsonic pitot relation)."""
    k = 1.0 + 0.2 * V_tas**2 / air.a**2  # 1 + (kappa - 1)/2 M^2
    q_c = air.p * (k**3 * ca.sqrt(k) - 1.0)  # impact pressure, (.)^3.5 written exactly
    return A0 * ca.sqrt(5.0 * (ca.exp(ca.log(q_c / P0 + 1.0) / 3.5) - 1.0))


def tas_from_cas(V_cas: S, air: Air) -> S:
    """True airspeed [m/s] from calibrated airspeed [m/s] in the given air (inverse of cas_from_tas)."""
    k0 = 1.0 + 0.2 * V_cas**2 / A0**2
    q_c = P0 * (k0**3 * ca.sqrt(k0) - 1.0)
    return air.a * ca.sqrt(5.0 * (ca.exp(ca.log(q_c / air.p + 1.0) / 3.5) - 1.0))
