"""The contact sequence: what every compressed contact runs, an element pair's or an element's
against a wall, in this order (paper eqs. 1-7):

1. a new contact loads its tangential spring with only the share of the step spent in contact;
2. the normal spring + dashpot (``laws.normal``);
3. a bond's shear capacity where the contact is a bond (``laws.bond``), else, or when the bond
   shears off, the tangential spring + dashpot with its Coulomb slider (``laws.tangential``);
4. the force on the first body from the normal and tangential forces along (nx, ny).

Pairs and walls differ only in what they do around it (moment arms, links, one contact per wall
body).  The functions are inlined into their callers by Numba; they take and return scalars.
The 3D kernel (``kernel3d/``) runs the same sequence, ``compressed_contact_3d``: the normal law is
the same function, the tangential spring and a bond's shear are their vector forms (the spring
carried from the last step first turned into the new tangent plane, ``tangent_history``).
"""
from ..jit import njit, njit_inline
import math

from ..laws.bond import bond_shear, bond_shear_3d
from ..laws.normal import normal_spring_dashpot
from ..laws.tangential import tangential_history_slider, tangential_history_slider_3d
from ..state import TOUCHING


@njit_inline
def first_touch_share(first_touch, overlap, v_n, dt):
    """Step 1: the share of the step a new contact spent in contact, overlap / (v_n dt) when it
    closed within the step (v_n dt > overlap), else 1.  The division is taken for every contact
    and the share chosen by a select, not a branch: on a packing whose contacts open and close at
    random (the 3D bench's FCC block, 43 % of its pairs within 1e-4 of touching) the branch went
    either way at random; the select takes 5-6 % off the 3D bench cut's pair pass (docs/three_d.md).
    The same bits as the branch: overlap / overlap is exactly 1, and a rate times 1.0 is the rate."""
    den = max(v_n * dt, overlap)
    q = overlap / den if den > 0.0 else 1.0
    return q if first_touch else 1.0


@njit_inline
def compressed_contact(es_old, overlap, v_n, v_s, first_touch, dt, kn, eta_n, ks, eta_s, mu,
                       cap_dashpot, bond, fs_max):
    """Steps 1-3 for a contact of ``overlap`` > 0 (m), approach rate v_n and tangential rate v_s
    (m/s), its tangential spring force es_old (N) from the last step.  ``bond``: the contact is a
    bond of strength fs_max (N).  Returns (f_n, f_s, e_s, dissipated, sheared_off): the normal and
    tangential forces (N), the new spring force, the energy the dashpots and slider took (J), and
    whether the bond sheared off in this step."""
    v_s *= first_touch_share(first_touch, overlap, v_n, dt)
    fn, dn = normal_spring_dashpot(overlap, v_n, dt, kn, eta_n)
    intact = False
    fs = 0.0
    es = es_old
    ds = 0.0
    if bond:
        fs, es, ds, intact = bond_shear(es_old, v_s, dt, ks, eta_s, fs_max, mu, fn)
    if not intact:
        fs, es, ds = tangential_history_slider(es_old, v_s, dt, ks, eta_s, mu, fn, cap_dashpot)
    return fn, fs, es, dn + ds, bond and not intact


@njit_inline
def contact_force(fn, fs, nx, ny):
    """Step 4: the force on the first body (eqs. 6, 7), n pointing from it to the second."""
    return -fn * nx + fs * ny, -fn * ny - fs * nx


@njit_inline
def spring_energy(elastic, kn, overlap, ks, es):
    """``elastic`` plus the energy in a contact's normal and tangential springs (J)."""
    elastic += 0.5 * kn * overlap * overlap
    if ks > 0.0:
        elastic += 0.5 * es * es / ks
    return elastic


@njit
def open_contact(c, k, ks, kr):
    """Contact k of list c (Pairs or WallPairs) opens: its tangential and rolling springs are
    unloaded and it is no longer touching.  Returns the spring energy that is lost."""
    e = 0.0
    if c.es[k] != 0.0:
        e += 0.5 * c.es[k] * c.es[k] / ks
    if c.mr[k] != 0.0:
        e += 0.5 * c.mr[k] * c.mr[k] / kr
    c.es[k] = 0.0
    c.mr[k] = 0.0
    c.flags[k] &= ~TOUCHING
    return e


@njit_inline
def tangent_history(ex, ey, ez, nx, ny, nz):
    """A vector spring (or rolling moment) of the last step turned into the tangent plane of this
    step's normal n: its normal part taken out and its magnitude kept (LIGGGHTS' "rotate and
    rescale" of the shear history).  A contact turning within one plane keeps its spring exactly
    as the 2D scalar does.  The rescale 1 / sqrt(1 - x), x = (e.n)^2 / |e|^2, is taken by its
    series while x < 1e-4 (the normal turns little in a step; the first term left out is below
    round-off there): a square root fewer on the pair loop's longest chain, 8 % of the 3D step
    measured on the settling bench block."""
    en = ex * nx + ey * ny + ez * nz
    old2 = ex * ex + ey * ey + ez * ez
    if en == 0.0 or old2 == 0.0:
        return ex, ey, ez
    tx = ex - en * nx
    ty = ey - en * ny
    tz = ez - en * nz
    x = en * en / old2           # the share of |e|^2 that now lies along n (tiny: the normal turns little a step)
    if x < 1e-4:                 # 1 / sqrt(1 - x) by its series, to round-off (the next term 35 x^4 / 128)
        s = 1.0 + x * (0.5 + x * (0.375 + x * 0.3125))
        return tx * s, ty * s, tz * s
    new2 = tx * tx + ty * ty + tz * tz
    if new2 == 0.0:              # the spring lay along the new normal: nothing of it is tangential
        return 0.0, 0.0, 0.0
    s = math.sqrt(old2 / new2)
    return tx * s, ty * s, tz * s


@njit_inline
def compressed_contact_3d(ex, ey, ez, overlap, v_n, vtx, vty, vtz, first_touch, dt, kn, eta_n, ks, eta_s, mu,
                          cap_dashpot, bond, fs_max):
    """Steps 1-3 for a 3D contact: as ``compressed_contact`` with the tangential rate
    (vtx, vty, vtz) and spring (ex, ey, ez) vectors in the tangent plane.  Returns (f_n, f_t (3),
    e (3), dissipated, sheared_off)."""
    share = first_touch_share(first_touch, overlap, v_n, dt)
    vtx *= share
    vty *= share
    vtz *= share
    fn, dn = normal_spring_dashpot(overlap, v_n, dt, kn, eta_n)
    intact = False
    fx = 0.0
    fy = 0.0
    fz = 0.0
    sx = ex
    sy = ey
    sz = ez
    ds = 0.0
    if bond:
        fx, fy, fz, sx, sy, sz, ds, intact = bond_shear_3d(ex, ey, ez, vtx, vty, vtz, dt, ks, eta_s, fs_max,
                                                           mu, fn)
    if not intact:
        fx, fy, fz, sx, sy, sz, ds = tangential_history_slider_3d(ex, ey, ez, vtx, vty, vtz, dt, ks, eta_s, mu,
                                                                  fn, cap_dashpot)
    return fn, fx, fy, fz, sx, sy, sz, dn + ds, bond and not intact


@njit_inline
def spring_energy_3d(elastic, kn, overlap, ks, ex, ey, ez):
    """``elastic`` plus the energy in a 3D contact's normal and tangential springs (J)."""
    elastic += 0.5 * kn * overlap * overlap
    if ks > 0.0:
        elastic += 0.5 * (ex * ex + ey * ey + ez * ez) / ks
    return elastic
