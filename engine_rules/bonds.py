"""When a scene's tension links are YADE CohFrictMat bonds (standard library only: run_scene.py
imports it inside yade, the pipeline in the project's Python)."""
import math

from .adapter_io import num


def bond_problem(scene):
    """Why the scene's tension links are not CohFrict bonds (None if they are): a bond is a
    spring k_t = k_n without dashpot, cut at a force (ft_max) before any distance, with a shear
    strength (fs_max, laws/bond.py), formed only
    by form_links, never re-formed, between elements of one radius per material."""
    if scene["links"].get("relink", True) or scene["links"].get("form_on_contact", True):
        return "links re-form on contact (set links: {relink: false, form_on_contact: false})"
    if scene.get("initial_links") or scene.get("initial_link_pairs"):
        return "links exist from t = 0 (roots)"
    radii = {}
    for p in scene["particles"]:
        radii.setdefault(p["material"], set()).add(p["r"])
    for p in scene["contact_pairs"]:
        kt = num(p["kt"])
        if kt == 0:
            continue
        a, b = p["materials"]
        if num(p["eta_t"]) != float("inf"):
            return f"the {a}-{b} link has a tensile dashpot (eta_t)"
        if abs(kt - num(p["kn"])) > 1e-9 * kt:
            return f"the {a}-{b} link has k_t != k_n"
        if num(p["eta_n"]) or num(p["eta_s"]):
            return f"the {a}-{b} contact has dashpots (CohFrict has none: use integrator.local_damping)"
        fmax = num(p["ft_max"])
        r = min(min(radii.get(a, {1.0})), min(radii.get(b, {1.0})))
        if not math.isfinite(fmax) or fmax > kt * num(p["cd"]) * 2 * r:
            return f"the {a}-{b} link is cut by distance, not by a strength ft_max"
        if not num(p.get("fs_max", 0.0)) > 0:
            return (f"the {a}-{b} link pulls only (a CohFrict bond also carries shear: "
                    f"give the materials a shear strength fs_max)")
    for m, rs in radii.items():
        if len(rs) > 1 and any(num(p["kt"]) > 0 for p in scene["contact_pairs"] if m in p["materials"]):
            return f"material {m} has elements of several radii (CohFrict's k_n follows E r)"
    return None



