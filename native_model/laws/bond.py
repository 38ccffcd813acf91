"""Shear capacity of a bond (YADE CohFrictMat's fragile cohesive contact)."""
from ..jit import njit, njit_inline
from .tangential import capped_spring_3d


@njit
def bond_shear(e_old, v_s, dt, ks, eta_s, fs_max, mu, f_n):
    """Tangential force of a linked pair, in contact or apart.

    v_s is the tangential rate du_s / dt (m/s), as in tangential_history_slider.
    While the link holds, the tangential spring keeps its history across
    D = r_i + r_j and is limited by the bond's strength, not by the slider:
        e = e_old + k_s du_s,   |e| <= max(0, fs_max + mu f_n),
    f_n the normal force (> 0 pushes, < 0 the link pulls: tension lowers the
    strength, as in YADE's Law2_ScGeom6D_CohFrictPhys_CohesionMoment).
    Returns (f_s, e_new, dissipated, intact).  When the trial spring exceeds
    the strength the bond breaks: intact = False and nothing else is
    decided here (the caller cuts the link and goes on with the contact's
    own slider, or with no tangential force when the pair is apart).
    """
    du_s = v_s * dt
    e = e_old + ks * du_s
    cap = fs_max + mu * f_n
    if cap < 0.0:
        cap = 0.0
    if e > cap or e < -cap:
        return 0.0, e_old, 0.0, False
    f = e + eta_s * v_s
    return f, e, (f - e) * du_s, True


@njit_inline
def bond_shear_3d(ex, ey, ez, vx, vy, vz, dt, ks, eta_s, fs_max, mu, f_n):
    """The same law with the tangential spring a vector in the tangent plane (3D): the bond holds
    while |e| <= max(0, fs_max + mu f_n).  Returns (f_x, f_y, f_z, e_x, e_y, e_z, dissipated,
    intact); a broken bond returns its old spring and intact = False, as in 2D."""
    dux = vx * dt
    duy = vy * dt
    duz = vz * dt
    cap = fs_max + mu * f_n
    if cap < 0.0:
        cap = 0.0
    tx, ty, tz, _, broken = capped_spring_3d(ex, ey, ez, dux, duy, duz, ks, cap)
    if broken:
        return 0.0, 0.0, 0.0, ex, ey, ez, 0.0, False
    fx = tx + eta_s * vx
    fy = ty + eta_s * vy
    fz = tz + eta_s * vz
    return fx, fy, fz, tx, ty, tz, (fx - tx) * dux + (fy - ty) * duy + (fz - tz) * duz, True
