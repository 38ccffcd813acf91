"""The ``roots`` section: straight roots (large elements, chains, or the block's own elements on
the lattice), or a root architecture (``architecture.py``)."""
import numpy as np

from .. import builders
from .. import scene_keys as K
from ..root_architecture import root_length_density
from .architecture import parse_architecture
from .checks import material_ref
from .model import add_particles

ROOT_KEYS = K.names(K.ROOTS)
# large: elements of the root's diameter replace the soil they overlap; chain: two rows of quarter-
# diameter elements, likewise; lattice: the block's elements within d/2 of the axis become roots
ROOT_FORMS = ("large", "chain", "lattice")


def straight_density(count, orientation, blk, out):
    """Root length density of straight roots (cm / cm^3): each root runs the block's height (vertical)
    or width, one root per slab of the out-of-plane depth the mass model stands for."""

    t = out["thickness"] if out["thickness"] else 2.0 * float(np.mean(out["r"]))
    w, h = blk["size"]
    length = count * (h if orientation == "vertical" else w)
    return {"length_in_slab": length, "slab_thickness": t,
            "root_length_density_cm_per_cm3": root_length_density(length, w, h, t)}


def root_basics(v, ctx, out):
    """(material index, diameter, spacing) of a straight roots section, checked (2D and 3D)."""
    mat = material_ref(v["material"], "roots.material", ctx, out)
    if "density" not in out["materials"][v["material"]]:
        ctx.fail(f"materials.{v['material']}.density", "missing: root elements need a density",
                 "add density (kg/m^3)")
    d = ctx.number(v["diameter"], "roots.diameter", 0.0, strict=True)
    sp = ctx.number(v["spacing"], "roots.spacing", 0.0, strict=True)
    if sp < d:
        ctx.fail("roots.spacing", f"{sp:g} m is less than the diameter {d:g} m", "space roots at least a diameter apart")
    return mat, d, sp


def parse_roots(v, ctx, out):
    if "block" not in out:
        ctx.fail("roots", "needs a block to grow in", "add a block section")
    if isinstance(v, dict) and "architecture" in v and v["architecture"] != "straight":
        if v["architecture"] not in ("cplantbox", "rsml"):
            ctx.fail("roots.architecture", f"unknown architecture {v['architecture']!r}",
                     "use straight (the paper's columns), cplantbox or rsml")
        return parse_architecture(v, ctx, out)
    if isinstance(v, dict):
        v = {k: val for k, val in v.items() if k != "architecture"}
    ctx.mapping(v, "roots", ROOT_KEYS, ("material", "diameter", "spacing"))
    mat, d, sp = root_basics(v, ctx, out)
    orient = v.get("orientation", "vertical")
    if orient not in ("vertical", "horizontal"):
        ctx.fail("roots.orientation", f"unknown orientation {orient!r}", "use vertical or horizontal")
    form = v.get("form", "large")
    if form not in ROOT_FORMS:
        ctx.fail("roots.form", f"unknown form {form!r}", f"use one of: {', '.join(ROOT_FORMS)}")
    first = ctx.number(v["first"], "roots.first", 0.0) if "first" in v else None
    blk = out["block"]
    across = blk["size"][0] if orient == "vertical" else blk["size"][1]
    if first is not None and not (0.5 * d <= first <= across - 0.5 * d):
        ctx.fail("roots.first", f"a root at {first:g} m sticks out of the block (0 to {across:g} m across)",
                 f"give first between {0.5 * d:g} and {across - 0.5 * d:g} m")
    if form == "lattice":                # the block's own elements become root material
        lattice_roots(v, ctx, out, mat, d, sp, orient, first)
        return
    rx, ry, rr, ids = builders.root_elements(blk["origin"], blk["size"], d, sp, orient, form, first)
    if len(rx) == 0:
        ctx.fail("roots", "no root fits in the block", "reduce roots.spacing or roots.first")
    # soil elements of the block that a root element overlaps make way
    k0 = out["block_first"]
    keep = np.ones(len(out["r"]), bool)
    keep[k0:] = builders.clear_overlaps(out["x"][k0:], out["y"][k0:], out["r"][k0:], rx, ry, rr)
    for c in ("x", "y", "r", "vx", "vy", "omega", "material", "fixed"):
        out[c] = out[c][keep]
    add_particles(out, rx, ry, rr, mat)
    out["roots"] = {"material": v["material"], "diameter": d, "spacing": sp, "orientation": orient,
                    "form": form, "count": int(ids.max()) + 1, "elements": int(len(rx)),
                    **straight_density(int(ids.max()) + 1, orient, blk, out)}
    out["initial_links"] = [(v["material"], v["material"])]


def lattice_roots(v, ctx, out, mat, d, sp, orient, first):
    """Straight roots of the block's own elements.  On a hex block (jittered or not) the sites are
    chosen on the lattice and every pair of one root's elements that are lattice neighbours (sites
    2r apart, along the root and across it) is linked at t = 0 at its present gap; on a poured block
    the elements in each root's band, linked where they are within the link's reach at t = 0."""
    blk = out["block"]
    k0 = out["block_first"]
    x, y, r = out["x"][k0:], out["y"][k0:], out["r"][k0:]
    lattice = out.get("lattice")
    if lattice is not None:
        lx, ly, lr = lattice
        root = builders.lattice_roots(lx, ly, blk["origin"], blk["size"], d, sp, orient, first)
        pairs = builders.root_neighbour_pairs(root, lx, ly, lambda i, j: 2.0 * lr * (1.0 + 1e-6))
    else:
        root = builders.band_roots(x, y, blk["origin"], blk["size"], d, sp, orient, first)
        cd = float(out["materials"][v["material"]].get("cd", 0.0))
        pairs = builders.root_neighbour_pairs(root, x, y, lambda i, j: (1.0 + cd) * (r[i] + r[j]))
    if not (root >= 0).any():
        ctx.fail("roots", "no root fits in the block", "reduce roots.spacing or roots.first")
    out["material"][k0:][root >= 0] = mat
    count = int(root.max()) + 1
    out["roots"] = {"material": v["material"], "diameter": d, "spacing": sp, "orientation": orient,
                    "form": "lattice", "count": count, "elements": int((root >= 0).sum()),
                    "sites": "lattice" if lattice is not None else "band",
                    **straight_density(count, orient, blk, out)}
    out["initial_link_pairs"] = [(k0 + i, k0 + j) for i, j in pairs]


def parse_roots3(v, ctx, out):
    """3D straight roots: vertical cylinders on a square grid, or sheets across the whole width, of
    the block's own elements: on an FCC block its sites (``builders.fcc_roots``), every pair of one
    root's sites that are lattice neighbours (2r apart) linked at t = 0 at its present gap; on a
    poured block the elements in each root's cross-section (``builders.band_roots3``), linked where
    they lie within the link's reach (1 + c_d)(r_i + r_j) at t = 0, as 2D's."""
    if "block" not in out:
        ctx.fail("roots", "needs a block to grow in", "add a block section (packing: fcc or poured)")
    if isinstance(v, dict) and v.get("architecture", "straight") != "straight":
        ctx.fail("roots.architecture", f"{v['architecture']!r}: grown and RSML roots are 2D's only so far",
                 "use straight roots (layout: grid or sheet) in a 3D scene")
    ctx.mapping(v, "roots", K.names(K.ROOTS_3D), K.required(K.ROOTS_3D))
    mat, d, sp = root_basics(v, ctx, out)
    layout = v.get("layout", "grid")
    if layout not in ("grid", "sheet"):
        ctx.fail("roots.layout", f"unknown layout {layout!r}", "use grid (cylinders) or sheet (across the width)")
    blk = out["block"]
    L, W, H = blk["size"]
    first = ctx.number(v["first"], "roots.first", 0.0) if "first" in v else None
    if first is not None and not (0.5 * d <= first <= L - 0.5 * d):
        ctx.fail("roots.first", f"a root at {first:g} m sticks out of the block (0 to {L:g} m along the cut)",
                 f"give first between {0.5 * d:g} and {L - 0.5 * d:g} m")
    k0, k1 = blk["elements"]
    if out.get("lattice3") is not None:          # an FCC block: the sites nearest each axis, lattice links
        x, y, z, r = out["lattice3"]
        root = builders.fcc_roots(x, y, z, blk["origin"], blk["size"], d, sp, layout, first)
        reach = lambda i, j: 2.0 * r * (1.0 + 1e-6)                               # noqa: E731
    else:                                        # a poured block: the elements in each root's cross-section
        x, y, z, r = out["x"][k0:k1], out["y"][k0:k1], out["z"][k0:k1], out["r"][k0:k1]
        root = builders.band_roots3(x, y, blk["origin"], blk["size"], d, sp, layout, first)
        cd = float(out["materials"][v["material"]].get("cd", 0.0))
        reach = lambda i, j: (1.0 + cd) * (r[i] + r[j])                          # noqa: E731
    if not (root >= 0).any():
        ctx.fail("roots", "no root fits in the block", "reduce roots.spacing or roots.first")
    out["material"][k0:k1][root >= 0] = mat
    pairs = builders.root_neighbour_pairs(root, x, y, reach, z=z)
    count = int(root.max()) + 1
    length = count * H if layout == "grid" else 0.0
    out["roots"] = {"material": v["material"], "diameter": d, "spacing": sp, "layout": layout, "form": "lattice",
                    "count": count, "elements": int((root >= 0).sum()),
                    "sites": "lattice" if out.get("lattice3") is not None else "band",
                    **({"root_length_density_cm_per_cm3": root_length_density(length, L, H, W)}
                       if layout == "grid" else {"sheet_volume_fraction": count * d / L})}
    out["initial_link_pairs"] = [(k0 + i, k0 + j) for i, j in pairs]
