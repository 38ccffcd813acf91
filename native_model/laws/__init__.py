"""Registry of contact laws: a law's name, its function, the material keys it reads.

A scene's physics is the list of laws it uses (``Scene.laws``, derived from
what its materials define and written to meta.json); the kernel runs exactly
those.  Adding a law is one function in its own module plus one row here (and
its branch in ``kernel/pairs.py`` and ``kernel/walls.py``).
"""
from typing import Callable, NamedTuple, Tuple

from .bond import bond_shear
from .normal import normal_spring_dashpot
from .rolling import rolling_resistance
from .tangential import tangential_history_slider
from .tension import maxwell_link


class Law(NamedTuple):
    function: Callable
    keys: Tuple[str, ...]        # material keys the law reads
    required: Tuple[str, ...]    # keys a material must give when it uses the law; of an optional law
                                 # the first switches it on (> 0): the scene's validator reads these
    summary: str


LAWS = {
    "normal_spring_dashpot": Law(
        normal_spring_dashpot, ("kn", "eta_n"), ("kn", "eta_n"),
        "linear normal spring + dashpot, no-tension joint (eqs. 1, 3, 4)"),
    "tangential_history_slider": Law(
        tangential_history_slider, ("ks", "eta_s", "mu"), ("ks", "eta_s", "mu"),
        "incremental tangential spring + dashpot, Coulomb slider (eqs. 2, 5)"),
    "maxwell_tension": Law(
        maxwell_link, ("kt", "eta_t", "cd", "ft_max"), ("kt", "cd"),
        "tensile Maxwell link k_t + eta_t for r_i+r_j < D <= (1+c_d)(r_i+r_j) (sec. 2.3)"),
    "bond_shear": Law(
        bond_shear, ("fs_max",), ("fs_max", "kt"),
        "a link also carries shear up to fs_max + mu f_n, then breaks (YADE CohFrict's fragile bond)"),
    "rolling_resistance": Law(
        rolling_resistance, ("kr", "mu_r"), ("kr", "mu_r"),
        "elastic-plastic rolling resistance k_r, capped at mu_r r_eff f_n (sec. 4.2's proposal)"),
}

# laws every contact runs; the others are switched on by the material keys they read
ALWAYS = ("normal_spring_dashpot", "tangential_history_slider")
