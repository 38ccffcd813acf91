"""Tensile Maxwell link: spring k_t in series with dashpot eta_t (sec. 2.3, eq. 11)."""
import math

from ..jit import njit


@njit
def _x_plus_expm1_neg(x):
    """x - (1 - exp(-x)), accurate for small x."""
    if x < 1e-4:
        return x * x * (0.5 - x * (1.0 / 6.0 - x / 24.0))
    return x + math.expm1(-x)


@njit
def maxwell_link(f_old, dsep, dt, kt, eta_t):
    """Advance the link force over one step of constant separation rate.

    The Maxwell element obeys df/dt = k_t d(sep)/dt - f / tau, tau = eta_t/k_t.
    Over a step with constant rate v = dsep/dt its exact solution is
        f_new = f_old a + eta_t v (1 - a),  a = exp(-dt/tau),
    stable for any tau; eta_t = inf is a plain spring, f_new = f_old + k_t dsep.
    Returns (f_new, dissipated): ``dissipated`` is the dashpot's share of the
    work done on the link in the step (J, >= 0), exact for a constant rate.
    """
    if math.isinf(eta_t):
        return f_old + kt * dsep, 0.0
    tau = eta_t / kt
    x = dt / tau
    one_minus_a = -math.expm1(-x)
    v = dsep / dt
    f_new = f_old * (1.0 - one_minus_a) + eta_t * v * one_minus_a
    # work = integral of f v dt over the step, minus the change of spring energy
    work = v * (f_old * tau * one_minus_a + eta_t * v * tau * _x_plus_expm1_neg(x))
    stored = (f_new * f_new - f_old * f_old) / (2.0 * kt)
    return f_new, work - stored


@njit
def maxwell_slack_loss(f_old, dsep, dt, kt, eta_t):
    """Dashpot loss (J) of a step in which a closing link goes slack: the Maxwell force falls from
    f_old >= 0 to zero at t* inside the step (constant rate v = dsep/dt < 0) and the link carries
    nothing after it.  Its spring gives back f_old^2 / (2 k_t); the work of the motion on it up to
    t* is W* = v (f_old tau (1 - a*) + eta_t v (t* - tau (1 - a*))), a* = exp(-t*/tau); the loss is
    W* + f_old^2 / (2 k_t) (zero for a plain spring: it returns all it held)."""
    if math.isinf(eta_t) or f_old <= 0.0:
        return 0.0
    tau = eta_t / kt
    v = dsep / dt
    one_minus_a = f_old / (f_old - eta_t * v)       # f(t*) = 0: a* = -eta v / (f_old - eta v)
    t_star = -tau * math.log1p(-one_minus_a)
    work = v * (f_old * tau * one_minus_a + eta_t * v * (t_star - tau * one_minus_a))
    return work + f_old * f_old / (2.0 * kt)
