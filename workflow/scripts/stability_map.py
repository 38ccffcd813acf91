"""Stable / unstable over dt and damping ratio for the element-wall normal contact, with the
import sys
sys.stderr = open(snakemake.log[0], "w")
predicted bound drawn over it (native engine; snakemake script)."""
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from native_model import Simulation, UnstableRun, scene_from_dict  # noqa: E402
from native_model.stability import spring_dashpot_bound  # noqa: E402

R, RHO, KN, G = 1e-3, 2650.0, 12000.0, 9.81
M = 4 / 3 * math.pi * R ** 3 * RHO
OMEGA = math.sqrt(KN / M)


def stable(zeta, h):
    c = 2 * zeta * math.sqrt(KN * M)
    d = {"name": "stability", "mass": {"model": "sphere"}, "gravity": [0, -G],
         "time": {"dt": h, "duration": 3000 * h}, "output": {"every": 50 * h},
         "materials": {"soil": {"density": RHO, "kn": 1200, "ks": 0, "eta_n": 0, "eta_s": 0, "mu": 0.5},
                       "wall": {"kn": KN, "ks": 0, "eta_n": c, "eta_s": 0, "mu": 0.5}},
         "particles": [{"x": 0.0, "y": R - M * G / KN, "r": R, "material": "soil", "vy": -1e-5}],
         "walls": [{"from": [-0.01, 0.0], "to": [0.01, 0.0], "material": "wall"}],
         "checks": {"initial_overlap_tolerance": 0.1}}
    try:
        Simulation(scene_from_dict(d, "<map>"), allow_unstable_dt=True).run()
        return True
    except UnstableRun:
        return False


rows = []
for zeta in [0.0, 0.1, 0.3, 0.6, 1.0, 2.0, 5.0, 10.0, 30.0]:
    b = spring_dashpot_bound(KN, 2 * zeta * math.sqrt(KN * M), M)
    for frac in np.round(np.arange(0.6, 1.45, 0.05), 3):
        rows.append({"zeta": zeta, "dt_over_bound": frac, "omega_dt": OMEGA * b * frac,
                     "stable": stable(zeta, b * frac)})
df = pd.DataFrame(rows)
df.to_csv(snakemake.output.table, index=False)
fig, ax = plt.subplots(figsize=(6.5, 4.5))
z = np.maximum(df["zeta"], 1e-2)
ax.scatter(z[df["stable"]], df["omega_dt"][df["stable"]], marker="o", c="tab:green", label="ran stably")
ax.scatter(z[~df["stable"]], df["omega_dt"][~df["stable"]], marker="x", c="tab:red", label="blew up (stopped)")
zz = np.logspace(-2, 1.6, 200)
ax.plot(zz, 2 * (np.sqrt(1 + zz ** 2) - zz), "k-", label=r"predicted: $\omega\,dt = 2(\sqrt{1+\zeta^2}-\zeta)$")
ax.set_xscale("log")
ax.set_yscale("log")
ax.set_xlabel(r"damping ratio $\zeta$ (0 drawn at 0.01)")
ax.set_ylabel(r"$\omega\,dt$")
ax.set_title("element-wall normal contact, native engine")
ax.legend(fontsize=8)
ax.grid(alpha=0.3, which="both")
fig.tight_layout()
fig.savefig(snakemake.output.plot, dpi=120)
