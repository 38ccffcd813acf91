"""Tangential spring with history + dashpot, capped by a Coulomb slider (eq. 5)."""
from ..jit import njit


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
