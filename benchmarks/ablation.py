"""What the physics costs, one piece at a time: the bare kernel, then the bare kernel with one piece of
the native contact law added, on the same contacts.

    python -m benchmarks.ablation scene.yaml [--steps 50] [--reps 11]   (prints one JSON line)

The bare kernel is benchmarks/ceiling.py's ``bare_pair_forces`` (one material, radii as arms, a
tangential spring capped by the slider, no energy accounting), whose flags add the pieces.  The
pieces, each added alone and then all together:

* ``arm``: moment arms to the contact point, r - overlap / 2 (the bench's cuts and settle use them);
* ``materials``: the parameters read per pair from the material table (soil, roots, blade);
* ``new_contact``: the pair's touching flag, read and stored, and the new contact's share of the step;
* ``dashpot``: the tangential dashpot beside the spring, and the sliding branch the slider then needs;
* ``energy``: the normal and tangential dashpots' and the slider's dissipation, summed every step.

Each variant, and the native pair pass with the scene's own laws (links and bonds when it has them),
advances ``steps`` steps with a kick from copies of the scene's end state, interleaved, medians of
``reps``: us a step and the ratio to the bare kernel.  What is left between ``all`` and native is what
the native step carries beyond these pieces (links, bonds, local damping, the energies at t_n).
"""
import sys

import numpy as np

from native_model.jit import njit

from .ceiling import _bare, _check, bare_steps, bare_timer, end_state_main, native_timer


# One entry point per variant, the pieces as literal constants (as kernel.ADVANCE does for the physics):
# the pieces left out are not in the loop at all.
@njit
def _arm(p, pairs, es, flags, P, dt, gx, gy, acc, nsteps):
    bare_steps(p, pairs, es, flags, P, dt, gx, gy, acc, nsteps, True, False, False, False, False)


@njit
def _materials(p, pairs, es, flags, P, dt, gx, gy, acc, nsteps):
    bare_steps(p, pairs, es, flags, P, dt, gx, gy, acc, nsteps, False, True, False, False, False)


@njit
def _new_contact(p, pairs, es, flags, P, dt, gx, gy, acc, nsteps):
    bare_steps(p, pairs, es, flags, P, dt, gx, gy, acc, nsteps, False, False, True, False, False)


@njit
def _dashpot(p, pairs, es, flags, P, dt, gx, gy, acc, nsteps):
    bare_steps(p, pairs, es, flags, P, dt, gx, gy, acc, nsteps, False, False, False, True, False)


@njit
def _energy(p, pairs, es, flags, P, dt, gx, gy, acc, nsteps):
    bare_steps(p, pairs, es, flags, P, dt, gx, gy, acc, nsteps, False, False, False, False, True)


@njit
def _dashpot_energy(p, pairs, es, flags, P, dt, gx, gy, acc, nsteps):
    bare_steps(p, pairs, es, flags, P, dt, gx, gy, acc, nsteps, False, False, False, True, True)


@njit
def _all(p, pairs, es, flags, P, dt, gx, gy, acc, nsteps):
    bare_steps(p, pairs, es, flags, P, dt, gx, gy, acc, nsteps, True, True, True, True, True)


VARIANTS = {"bare": _bare, "arm": _arm, "materials": _materials, "new_contact": _new_contact, "dashpot": _dashpot,
            "energy": _energy, "dashpot+energy": _dashpot_energy, "all": _all}


def measure(sim, steps=50, reps=11):
    """us a step of each variant and of the native pair pass + kick on sim's current state (one thread),
    and each one's ratio to the bare kernel."""
    _check(sim)
    runs = dict({name: bare_timer(sim, fn) for name, fn in VARIANTS.items()}, native=native_timer(sim))
    for run in runs.values():
        run(1)                      # compile (or load the cache) outside the timing
    times = {name: [] for name in runs}
    for _ in range(reps):
        for name, run in runs.items():
            times[name].append(run(steps))
    us = {name: float(np.median(t)) / steps * 1e6 for name, t in times.items()}
    return {"us_per_step": us, "over_bare": {name: u / us["bare"] for name, u in us.items()}}


def main(argv=None):
    return end_state_main("python -m benchmarks.ablation", __doc__, measure, 11, argv)


if __name__ == "__main__":
    sys.exit(main())
