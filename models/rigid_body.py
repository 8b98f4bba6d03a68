"""Rigid-body equations of motion (docs/models/rcam.md sec. 4): flat, non-rotating earth, body axes.

Frames: body F_b (x forward, y right, z down, origin at the CG); runway frame (x along the runway in
the landing direction, 0 at the threshold; y right of the centreline; z down); Euler angles 3-2-1
(psi relative to the runway heading).
"""

from __future__ import annotations

import casadi as ca

__all__ = ["dcm_body_to_runway", "rigid_body_rates", "euler_rates"]


def dcm_body_to_runway(phi: ca.SX, theta: ca.SX, psi: ca.SX) -> ca.SX:
    """Direction cosine matrix C (3x3) with v_runway = C v_body, for Euler angles [rad]."""
    sf, cf, st, ct, sp, cp = ca.sin(phi), ca.cos(phi), ca.sin(theta), ca.cos(theta), ca.sin(psi), ca.cos(psi)
    return ca.vertcat(
        ca.horzcat(ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp),
        ca.horzcat(ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp),
        ca.horzcat(-st, sf * ct, cf * ct),
    )


def euler_rates(omega: ca.SX, phi: ca.SX, theta: ca.SX) -> ca.SX:
    """phi', theta', psi' [rad/s] from body rates (p, q, r) [rad/s] (3-2-1 kinematics)."""
    p, q, r = omega[0], omega[1], omega[2]
    sf, cf = ca.sin(phi), ca.cos(phi)
    qr = q * sf + r * cf
    return ca.vertcat(p + qr * ca.tan(theta), q * cf - r * sf, qr / ca.cos(theta))


def rigid_body_rates(V_b: ca.SX, omega: ca.SX, C_rb: ca.SX, force: ca.SX, moment: ca.SX, mass: ca.SX,
                     Ixx: ca.SX, Iyy: ca.SX, Izz: ca.SX, Ixz: ca.SX, g: float) -> tuple[ca.SX, ca.SX]:
    """(V_b', omega') [m/s^2, rad/s^2] for a body force [N] and a moment about the CG [N m].

    V_b' = F / m + g_b - omega x V_b and omega' = I^-1 (M - omega x I omega), with
    I = [[Ixx, 0, -Ixz], [0, Iyy, 0], [-Ixz, 0, Izz]] [kg m^2] and g_b the third row of C_rb times g.
    """
    g_b = g * C_rb[2, :].T
    V_dot = force / mass + g_b - ca.cross(omega, V_b)
    p, q, r = omega[0], omega[1], omega[2]
    I_omega = ca.vertcat(Ixx * p - Ixz * r, Iyy * q, Izz * r - Ixz * p)
    rhs = moment - ca.cross(omega, I_omega)
    det = Ixx * Izz - Ixz**2
    omega_dot = ca.vertcat((Izz * rhs[0] + Ixz * rhs[2]) / det, rhs[1] / Iyy, (Ixz * rhs[0] + Ixx * rhs[2]) / det)
    return V_dot, omega_dot
