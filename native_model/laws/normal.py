"""Normal spring + dashpot with a no-tension joint (paper eqs. 3-4)."""
from ..jit import njit


@njit
def normal_spring_dashpot(overlap, v_n, dt, kn, eta_n):
    """Normal contact force of a compressed pair.

    overlap : r_i + r_j - D > 0 (m); the spring force is k_n * overlap, the
              time integral of eq. (3) from first touch.
    v_n     : normal approach rate of i towards j over the last step, du_n / dt
              (m/s), eq. (1).
    Returns (f_n, dissipated): f_n >= 0 is the compressive force (eq. 4,
    clipped at zero: the no-tension joint), dissipated the energy the dashpot
    took in this step (J), >= 0.
    """
    spring = kn * overlap
    f = spring + eta_n * v_n
    if f < 0.0:
        f = 0.0
    return f, (f - spring) * v_n * dt
