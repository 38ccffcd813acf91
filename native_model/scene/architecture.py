"""Root architectures in the ``roots`` section (``architecture: cplantbox | rsml``): a grown or
measured root system cut to the model (``root_architecture.py``)."""
from pathlib import Path

import numpy as np

from .. import root_architecture as ra
from .. import scene_keys as K
from .checks import check_seed, material_ref

ARCH_KEYS = K.names(K.ARCHITECTURE)
PLANT_KEYS = K.names(K.PLANTS)


def plant_positions(v, ctx, blk):
    """(x, y) of the plants (m, x from the block's left edge, y across the section plane): positions
    given, or a grid of spacing [sx, sy] over the block's width and |y| <= reach (default 0.15 m)."""
    ctx.mapping(v, "roots.plants", PLANT_KEYS)
    if "positions" in v:
        pos = v["positions"]
        if not isinstance(pos, list) or not pos or not all(isinstance(q, list) and len(q) == 2 for q in pos):
            ctx.fail("roots.plants.positions", "must be a list of [x, y] (m)", "write positions: [[0.03, 0.0]]")
        return [(blk["origin"][0] + ctx.number(q[0], "roots.plants.positions", None), ctx.number(q[1],
                 "roots.plants.positions", None)) for q in pos]
    if "spacing" not in v:
        ctx.fail("roots.plants", "needs spacing [sx, sy] (m) or positions", "write plants: {spacing: [0.03, 0.03]}")
    sp = v["spacing"]
    if not isinstance(sp, list) or len(sp) != 2:
        ctx.fail("roots.plants.spacing", "must be [sx, sy] (m)", "write spacing: [0.03, 0.03]")
    sx = ctx.number(sp[0], "roots.plants.spacing", 0.0, strict=True)
    sy = ctx.number(sp[1], "roots.plants.spacing", 0.0, strict=True)
    reach = ctx.number(v.get("reach", 0.15), "roots.plants.reach", 0.0)
    xs = np.arange(0.5 * sx, blk["size"][0], sx) + blk["origin"][0]
    m = np.floor(reach / sy + 1e-9)
    ys = np.arange(-m, m + 1) * sy
    return [(float(a), float(b)) for a in xs for b in ys]


def parse_architecture(v, ctx, out):
    """roots: {architecture: cplantbox | rsml, ...}: a grown or measured root system cut to the model
    (native_model/root_architecture.py): the block's elements along its roots become root material,
    linked along each root from t = 0."""

    arch = v["architecture"]
    need = ("material", "parameters", "age", "plants") if arch == "cplantbox" else ("material", "file")
    ctx.mapping(v, "roots", ARCH_KEYS, ("architecture",) + need)
    mat = material_ref(v["material"], "roots.material", ctx, out)
    blk = out["block"]
    k0 = out["block_first"]
    x, y, r = out["x"][k0:], out["y"][k0:], out["r"][k0:]
    surface = float(np.max(y + r))
    thickness = out["thickness"] if out["thickness"] else 2.0 * float(np.mean(r))
    y0 = ctx.number(v.get("section_y", 0.0), "roots.section_y", None)
    try:
        if arch == "cplantbox":
            age = ctx.number(v["age"], "roots.age", 0.0, strict=True)
            seed = check_seed(v.get("seed", 1), ctx)
            system = ra.grow_cplantbox(v["parameters"], age, seed, plant_positions(v["plants"], ctx, blk))
        else:
            f = Path(str(v["file"]))
            if not f.is_absolute() and not f.exists() and (Path(ctx.source).parent / f).exists():
                f = Path(ctx.source).parent / f          # relative to the scene file
            elif not f.exists():
                f = ra.shipped_file(str(v["file"]))       # or one CPlantBox ships
            system = ra.read_rsml(f, v.get("unit"))
            system = ra.placed(system, blk["origin"][0] + 0.5 * blk["size"][0], 0.0)
    except ImportError as exc:
        ctx.fail("roots.architecture", f"{arch} needs CPlantBox ({exc})", "pip install cplantbox==2.1.1 (tools/setup.sh)")
    except ra.RootError as exc:
        ctx.fail("roots.parameters" if arch == "cplantbox" else "roots.file", str(exc), "see README: Real roots")
    system = ra.placed(system, 0.0, surface)
    chains = ra.section(system, y0, thickness, 0.5 * float(np.min(r)))
    cd = float(out["materials"][v["material"]].get("cd", 0.0))
    owner, pairs = ra.root_elements(chains, x, y, r, system, lambda i, j: (1.0 + cd) * (r[i] + r[j]))
    if not (owner >= 0).any():
        ctx.fail("roots", f"the root system misses the block: no root of it lies in the {1e3 * thickness:.3g} mm "
                 f"slab around y = {y0:g} m inside the block", "move the plants (roots.plants) or section_y")
    out["material"][k0:][owner >= 0] = mat
    length = ra.slab_length(chains, blk["origin"][0], blk["origin"][0] + blk["size"][0], blk["origin"][1], surface)
    out["roots"] = {"material": v["material"], "architecture": arch, **system.source,
                    "count": int(len(set(owner[owner >= 0].tolist()))), "elements": int((owner >= 0).sum()),
                    "links_at_start": len(pairs), "slab_thickness": thickness, "section_y": y0,
                    "length_in_slab": length,
                    "root_length_density_cm_per_cm3": ra.root_length_density(
                        length, blk["size"][0], surface - blk["origin"][1], thickness)}
    out["initial_link_pairs"] = [(k0 + i, k0 + j) for i, j in pairs]
