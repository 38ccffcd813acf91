"""Tangential spring with history + dashpot, capped by a Coulomb slider (eq. 5).

The 3D forms (and bond.bond_shear_3d, rolling.rolling_resistance_3d) are inlined by Numba
(``njit_inline``): called out of line, their six- and seven-value returns went through memory on
every contact, 10-15 % of the 3D step on the settling bench block (measured); the scalar 2D forms
are inlined by LLVM as they are."""
import math

from ..jit import njit, njit_inline


@njit
def tangential_history_slider(e_old, v_s, dt, ks, eta_s, mu, f_n, cap_dashpot):
    """Tangential contact force.

    e_old : tangential spring force carried from the last step (N).
    v_s   : tangential rate of the contact point over the last step, du_s / dt
            (m/s), eq. (2); the spring takes du_s = v_s dt.
    f_n   : the normal force of this step (N), >= 0.
    Returns (f_s, e_new, dissipated).  While the spring alone exceeds the
    slider mu f_n the contact slides: the spring is held at the slider and the
    dashpot is off; the slider takes the mean spring force times the slip,
    (e_old + e_new) / 2 * (du_s - (e_new - e_old) / k_s).  Otherwise the
    dashpot adds its force and takes its force times du_s; with cap_dashpot
    the sum is capped by the slider too (the slider in series with spring and
    dashpot, the paper's Fig. 2), without it the dashpot's force adds on top
    (YADE's ViscEl and LIGGGHTS' tangential history do that).  ``dissipated``
    (J, >= 0) is what the slider and dashpot took.
    """
    du_s = v_s * dt
    e = e_old + ks * du_s
    cap = mu * f_n
    if e > cap or e < -cap:
        e_new = cap if e > 0.0 else -cap
        slip = du_s - (e_new - e_old) / ks      # ks > 0 here: e_old is within the old cap
        return e_new, e_new, 0.5 * (e_old + e_new) * slip
    f = e + eta_s * v_s
    if cap_dashpot:
        if f > cap:
            f = cap
        elif f < -cap:
            f = -cap
    return f, e, (f - e) * du_s


@njit_inline
def capped_spring_3d(ox, oy, oz, dx, dy, dz, k, cap):
    """A vector spring's step (3D): the trial o + k d, and when its magnitude passes ``cap`` the
    spring held at the cap along its own direction.  Returns (s_x, s_y, s_z, lost, capped): the new
    spring, the energy the slip took, (o + s)/2 . (d - (s - o)/k), and whether it was capped (the
    slider slides, the rolling contact rolls, the bond breaks).  Shared by the 3D forms of the
    tangential slider, rolling resistance and a bond's shear."""
    tx = ox + k * dx
    ty = oy + k * dy
    tz = oz + k * dz
    mag2 = tx * tx + ty * ty + tz * tz
    if mag2 > cap * cap:
        s = cap / math.sqrt(mag2)
        tx *= s
        ty *= s
        tz *= s
        lost = 0.5 * ((ox + tx) * (dx - (tx - ox) / k) + (oy + ty) * (dy - (ty - oy) / k)
                      + (oz + tz) * (dz - (tz - oz) / k))
        return tx, ty, tz, lost, True
    return tx, ty, tz, 0.0, False


@njit_inline
def tangential_history_slider_3d(ex, ey, ez, vx, vy, vz, dt, ks, eta_s, mu, f_n, cap_dashpot):
    """The same law for a tangential spring that is a vector in the contact's tangent plane (3D).

    (ex, ey, ez): the spring force carried from the last step, already turned into this step's
    tangent plane (``kernel/contact.py: tangent_history``); (vx, vy, vz): the tangential rate of
    the contact point, du_s / dt.  The slider caps the spring's magnitude, |e| <= mu f_n, along
    its own direction (LIGGGHTS' tangential history, YADE's Law2_ScGeom_FrictPhys); the slip is
    the vector du_s - (e_new - e_old) / k_s.  For a rate along one tangent this is the 2D law to
    round-off.  Returns (f_x, f_y, f_z, e_x, e_y, e_z, dissipated)."""
    dux = vx * dt
    duy = vy * dt
    duz = vz * dt
    cap = mu * f_n
    tx, ty, tz, lost, sliding = capped_spring_3d(ex, ey, ez, dux, duy, duz, ks, cap)
    if sliding:
        return tx, ty, tz, tx, ty, tz, lost
    fx = tx + eta_s * vx
    fy = ty + eta_s * vy
    fz = tz + eta_s * vz
    if cap_dashpot:
        f2 = fx * fx + fy * fy + fz * fz
        if f2 > cap * cap:
            s = cap / math.sqrt(f2)
            fx *= s
            fy *= s
            fz *= s
    return fx, fy, fz, tx, ty, tz, (fx - tx) * dux + (fy - ty) * duy + (fz - tz) * duz
