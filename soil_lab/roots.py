"""A root's axial (tensile) stiffness, the reading that carries a root from 2D to 3D.

A 2D root is a band of disks ``diameter`` wide in the x-y plane, each disk standing for the mass
model's depth (42 mm at Table 3's element mass): a sheet of root that deep.  The 3D counterpart
(issue 30's plane-strain layout) is a sheet of spheres ``diameter`` thick across the slab's width.
The reading is the same for both: a sample of the root's material alone, packed as the scene's
block packs (the hex or FCC lattice, jittered as asked), every pair within the material's reach
(1 + c_d)(r_i + r_j) linked (the roots' links at t = 0), pulled in direct tension (``protocols.tension``) at a slow rate; EA is the slope of
the pull against the nominal strain over 0.1 % .. ``strain`` (N per unit strain), and per metre of
the root sheet's depth (2D: the mass model's depth; 3D: the sheet's width), the number two engines
compare.
"""
import numpy as np

from native_model import SceneError, form_links

from .cell import check_material, depth
from .lab import new_cell, three as is_3d
from .protocols import Settings, tension


def axial_stiffness(scene, material, diameter, height, width=0.042, seed=1, jitter=0.0, strain=0.005,
                    rate=0.05, settings=None):
    """EA of a straight root sample of ``material`` (2D: ``diameter`` x ``height``; 3D: ``diameter``
    x ``width`` x ``height``, a sheet).  Returns a dict: ea (N), ea_per_m (N per unit strain per metre
    of sheet depth), the sample's size, elements and links."""
    check_material(scene, material)
    if not 0.001 < strain <= 0.05:
        raise SceneError(scene.source, "--strain", f"{strain:g}: the slope is read over 0.1 % .. strain",
                         "give --strain between 0.002 and 0.05")
    three = is_3d(scene)
    st = settings or Settings(servo_steps=20, record_every=2)
    cell = new_cell(scene, material, (diameter, width, height) if three else (diameter, height), seed, jitter)
    links = form_links(cell.sim, float(scene.materials[material].get("cd", 0.0)))   # the roots' rule: within reach at t = 0
    if links == 0:
        raise SceneError(scene.source, f"materials.{material}.kt", "the root material has no links to pull",
                         "give it kt and cd")
    rows, geo = tension(cell, rate, 1.2 * strain, st)
    e = np.array([r["strain"] for r in rows])
    f = np.array([r["force"] for r in rows])
    sel = (e > 0.001) & (e <= strain)
    ea = float(np.polyfit(e[sel], f[sel], 1)[0])
    sheet = geo["width"] if three else depth(scene)
    return {"ea": ea, "ea_per_m": ea / sheet, "sheet_depth": sheet, "geometry": geo, "dimensions": 3 if three else 2,
            "n_elements": int(cell.sim.scene.n_particles), "links": int(links),
            "links_at_end": int(rows[-1]["n_links"]), "rows_fitted": int(np.count_nonzero(sel))}
