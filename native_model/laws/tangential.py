"""Tangential spring with history + dashpot, capped by a Coulomb slider (eq. 5)."""
from ..jit import njit


@njit
def tangential_history_slider(e_old, du_s, dt, ks, eta_s, mu, f_n):
    """Tangential contact force.

    e_old : tangential spring force carried from the last step (N).
    du_s  : tangential relative displacement of the contact point during the
            last step (m), eq. (2).
    f_n   : the normal force of this step (N), >= 0.
    Returns (f_s, e_new, dissipated).  While the spring alone exceeds the
    slider mu f_n the contact slides: the spring is held at the slider and the
    dashpot is off.  Otherwise the dashpot adds its force, itself capped by the
    slider.  ``dissipated`` (J, >= 0) is what the slider and dashpot took.
    """
    e = e_old + ks * du_s
    cap = mu * f_n
    if e > cap or e < -cap:
        e_new = cap if e > 0.0 else -cap
        lost = 0.0
        if ks > 0.0:
            lost = (e * e - e_new * e_new) / (2.0 * ks)
        return e_new, e_new, lost
    f = e + eta_s * du_s / dt
    if f > cap:
        f = cap
    elif f < -cap:
        f = -cap
    return f, e, (f - e) * du_s
