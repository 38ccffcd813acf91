"""Elastic-plastic rolling resistance (the paper's own proposal, sec. 4.2).

Like YADE's ``momentRotationLaw`` and LIGGGHTS' ``rolling_friction epsd``: a
rolling spring k_r (N m/rad) on the relative rotation of the two elements,
capped at mu_r r_eff f_n.
"""
from ..jit import njit, njit_inline
from .tangential import capped_spring_3d


@njit
def rolling_resistance(m_old, dtheta, kr, mu_r, r_eff, f_n):
    """Rolling moment of a contact.

    m_old  : rolling moment carried from the last step (N m), acting on i as -m.
    dtheta : relative rotation of i against j in the last step (rad).
    Returns (m_new, dissipated): past the cap mu_r r_eff f_n the contact rolls
    plastically and the cap takes the mean moment times the plastic rotation.
    """
    m = m_old + kr * dtheta
    cap = mu_r * r_eff * f_n
    if m > cap or m < -cap:
        m_new = cap if m > 0.0 else -cap
        return m_new, 0.5 * (m_old + m_new) * (dtheta - (m_new - m_old) / kr)
    return m, 0.0


@njit_inline
def rolling_resistance_3d(mx, my, mz, dx, dy, dz, kr, mu_r, r_eff, f_n):
    """The same law on the rolling part of the relative rotation vector (3D).

    (mx, my, mz): the moment carried from the last step, turned into this step's tangent plane;
    (dx, dy, dz): the relative rotation of i against j in the last step with its twist about the
    normal taken out (YADE's momentRotationLaw without twist).  The cap limits the magnitude.
    Returns (m_x, m_y, m_z, dissipated)."""
    tx, ty, tz, lost, _ = capped_spring_3d(mx, my, mz, dx, dy, dz, kr, mu_r * r_eff * f_n)
    return tx, ty, tz, lost
