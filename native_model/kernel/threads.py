"""Thread planning: the pair list cut into one block of equal work per thread, and the threaded
step (every block's pair forces and the kick of the elements no other block touches, in one
parallel region).  Per-block sums are added in block order: the same thread count gives the
same bits on every run.
"""
import numpy as np

from numba import prange

from ..jit import njit, njit_parallel
from ..state import BONDED, TOUCHING
from .integrate import kick_drift_range
from .layout import DISS, EL, MAXOVERLAP, NBROKEN, NCONTACT, NLINK
from .pairs import pair_forces

# plan_split: the cost of a pair in contact (or linked), and of an element's kick, in units of a
# pair out of reach (settle_2856's end state: 3.7 ns a pair out of reach, 6 ns a kick)
BLOCK_WEIGHT = 4
KICK_WEIGHT = 2


@njit
def _zero_chunk(acc, meas):
    """(The chunk's force buffers were zeroed by the last kick, kick_drift_range.)"""
    acc[:] = 0.0
    meas[:] = 0.0


@njit
def _block_weight(pairs, k):
    """The work of pair k in the pair loop, in units of a pair out of reach, with the kicks of
    the elements from the last pair's i up to its own (a block kicks its range of elements)."""
    before = pairs.i[k - 1] if k > 0 else 0
    w = BLOCK_WEIGHT if pairs.flags[k] & (TOUCHING | BONDED) else 1
    return w + KICK_WEIGHT * (np.int64(pairs.i[k]) - np.int64(before))


@njit
def plan_split(pairs, work):
    """Cut the pair list (sorted by i) into one block per thread (ThreadWork.bounds), of equal
    work rather than equal pairs (a pair in contact or linked counts BLOCK_WEIGHT pairs out of
    reach, which stop at the distance test; an element's kick KICK_WEIGHT), each cut where i
    changes.  Block b then writes straight into the particle arrays for its elements below the
    next block's first i (work.side[b, 0], its ``split``), which no other block writes, and into
    its own buffers for the elements from there on, up to work.side[b, 1] (the kick adds them);
    work.kick says which of its elements it kicks inside the parallel region (pair_kick_split)."""
    nb = work.F.shape[0]
    n = pairs.n[0]
    nel = work.F.shape[1]
    total = KICK_WEIGHT * (nel - np.int64(pairs.i[n - 1])) if n > 0 else 0
    for k in range(n):
        total += _block_weight(pairs, k)
    work.bounds[0] = 0
    b = 1
    run = 0
    k = 0
    while k < n and b < nb:
        run += _block_weight(pairs, k)
        k += 1
        if run * nb >= total * b:
            while k < n and pairs.i[k] == pairs.i[k - 1]:     # a block ends where i changes
                run += _block_weight(pairs, k)
                k += 1
            work.bounds[b] = k
            b += 1
    for c in range(b, nb + 1):
        work.bounds[c] = n
    nxt = nel                              # the first i of the next non-empty block
    for c in range(nb - 1, -1, -1):
        lo = work.bounds[c]
        hi = work.bounds[c + 1]
        jmax = -1
        for q in range(lo, hi):
            if pairs.j[q] > jmax:
                jmax = pairs.j[q]
        work.side[c, 0] = nxt
        work.side[c, 1] = jmax             # empty (lo > hi) when no j reaches the next block
        if hi > lo:
            nxt = pairs.i[lo]
    # the elements each block kicks: its own, from the last block's next first i up to its own
    # (work.side[c, 0]); those an earlier block's buffers reach (up to the highest side[., 1]
    # before it) wait for every block, the rest it kicks as soon as its pairs are done
    start = 0
    reached = -1
    for c in range(nb):
        end = work.side[c, 0]
        work.kick[c, 0] = start
        work.kick[c, 1] = min(max(start, reached + 1), end)
        work.kick[c, 2] = end
        reached = max(reached, work.side[c, 1])
        start = end


@njit_parallel
def pair_kick_split(p, pairs, P, dt, use_tension, relink, use_rolling, form, cap_dashpot, contact_arm, measure,
                    acc, meas, vsync, tw, gx, gy, do_drift, lim, lam):
    """The threaded step in one parallel region: each thread computes its block's pair forces
    (plan_split), then kicks and drifts its elements that no other block touches (no other
    thread reads or writes them: an element of block b is met only by block b's pairs and by
    the earlier blocks whose buffers reach it, work.kick); the elements the buffers reach are
    kicked after the region.  Per-block sums are added in block order (reproducible).  The wall
    forces must be in p.force before (_advance).  Returns kick_drift_range's sums."""
    nb = tw.F.shape[0]
    for b in prange(nb):
        _zero_chunk(tw.acc[b], tw.meas[b])
        pair_forces(p, pairs, P, dt, use_tension, relink, use_rolling, form, cap_dashpot, contact_arm,
                    measure, tw.acc[b], tw.meas[b], p.force, p.torque, p.fcontact,
                    tw.F[b], tw.T[b], tw.FC[b], tw.side[b, 0], tw.bounds[b], tw.bounds[b + 1])
        w, ke, pe, fin, reb, lost = kick_drift_range(p, dt, gx, gy, measure, vsync, tw.F, tw.T, tw.FC, tw.side, nb,
                                                     do_drift, lim, tw.kick[b, 1], tw.kick[b, 2], lam)
        _store(tw.red[b], w, ke, pe, fin + 2 * reb, lost)
    _reduce_blocks(tw, nb, measure, acc, meas)
    work = 0.0
    ke = 0.0
    pe = 0.0
    lost = 0.0
    finite = 1
    rebuild = 0
    for b in range(nb):
        work += tw.red[b, 0]
        ke += tw.red[b, 1]
        pe += tw.red[b, 2]
        flag = int(tw.red[b, 3])
        finite &= flag & 1
        rebuild |= (flag & 2) >> 1
        lost += tw.red[b, 4]
    for b in range(nb):         # the elements the blocks' buffers reach, every block done
        w, k, e, fin, reb, l_ = kick_drift_range(p, dt, gx, gy, measure, vsync, tw.F, tw.T, tw.FC, tw.side, nb,
                                                 do_drift, lim, tw.kick[b, 0], tw.kick[b, 1], lam)
        work += w
        ke += k
        pe += e
        finite &= fin
        rebuild |= reb
        lost += l_
    return work, ke, pe, finite, rebuild, lost


@njit
def _reduce_blocks(work, nb, measure, acc, meas):
    for c in range(nb):
        acc[DISS] += work.acc[c, DISS]
        acc[NBROKEN] += work.acc[c, NBROKEN]
        if measure:
            meas[EL] += work.meas[c, EL]
            meas[NCONTACT] += work.meas[c, NCONTACT]
            meas[NLINK] += work.meas[c, NLINK]
            if work.meas[c, MAXOVERLAP] > meas[MAXOVERLAP]:
                meas[MAXOVERLAP] = work.meas[c, MAXOVERLAP]


@njit
def _store(row, a, b, c, d, e):
    row[0] = a
    row[1] = b
    row[2] = c
    row[3] = d
    row[4] = e
