"""The threaded step's plan (kernel.plan_split) on random sorted pair lists: the blocks cover the
list, and an element a block's thread kicks inside the parallel region is met by no other block's
pair (no other thread reads or writes it while it moves); the rest are kicked after the region.
The forces themselves are checked against the slow reference at 2 threads in test_reference.py."""
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from native_model import kernel
from native_model.state import BONDED, TOUCHING, empty_pairs, thread_work


@st.composite
def pair_lists(draw):
    n = draw(st.integers(2, 60))
    keys = draw(st.sets(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)).filter(lambda t: t[0] < t[1]),
                        max_size=200))
    flags = draw(st.lists(st.sampled_from([0, TOUCHING, BONDED | TOUCHING, BONDED]), min_size=len(keys),
                          max_size=len(keys)))
    return n, sorted(keys), flags, draw(st.integers(2, 4))


@settings(max_examples=200, deadline=None)
@given(pair_lists())
def test_plan_split_kicks_in_the_region_only_elements_no_other_block_meets(case):
    n, keys, flags, nb = case
    pairs = empty_pairs(len(keys) + 1)
    m = len(keys)
    if m:
        pairs.i[:m] = [k[0] for k in keys]
        pairs.j[:m] = [k[1] for k in keys]
        pairs.flags[:m] = flags
    pairs.n[0] = m
    tw = thread_work(nb, n, kernel.NMEAS)
    kernel.plan_split(pairs, tw)
    b, side, kick = tw.bounds, tw.side, tw.kick
    assert b[0] == 0 and b[-1] == m and np.all(np.diff(b) >= 0)
    # the kick ranges partition the elements, in block order
    assert kick[0, 0] == 0 and kick[-1, 2] == n
    assert np.all(kick[1:, 0] == kick[:-1, 2])
    assert np.all((kick[:, 0] <= kick[:, 1]) & (kick[:, 1] <= kick[:, 2]))
    owner = np.repeat(np.arange(nb), kick[:, 2] - kick[:, 0])       # the block whose range holds e
    in_region = np.zeros(n, bool)
    for c in range(nb):
        in_region[kick[c, 1]:kick[c, 2]] = True
    for c in range(nb):
        i, j = pairs.i[b[c]:b[c + 1]], pairs.j[b[c]:b[c + 1]]
        if len(i) == 0:
            continue
        # a block's i are its own elements; its j below its split go straight to the arrays
        assert np.all(owner[i] == c) and np.all(i < side[c, 0])
        assert np.all((j < side[c, 0]) | (j <= side[c, 1]))
        for e in np.concatenate([i, j]):
            # an element kicked inside the region is met by its own block's pairs alone
            assert not in_region[e] or owner[e] == c, (c, e, kick.tolist(), side.tolist())
