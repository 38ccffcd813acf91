"""The ``block`` section: a generated block of elements (a hex lattice, jittered or not, or a poured
block) and its container (``builders.py`` builds them)."""
import math

import numpy as np

from .. import builders
from .. import scene_keys as K
from .checks import check_count, check_seed, material_ref
from .model import add_particles, add_walls

BLOCK_KEYS = K.names(K.BLOCK)


def parse_block(v, ctx, out):
    ctx.mapping(v, "block", BLOCK_KEYS, ("packing", "size", "radius", "material"))
    if v["packing"] not in ("hex", "poured"):
        ctx.fail("block.packing", f"unknown packing {v['packing']!r}", "use hex or poured")
    origin = ctx.vector2(v.get("origin", [0.0, 0.0]), "block.origin")
    size = ctx.vector2(v["size"], "block.size")
    for c, val in zip("xy", size):
        if val <= 0:
            ctx.fail("block.size", "must be positive", "give [length, height] in m")
    radius = ctx.number(v["radius"], "block.radius", 0.0, strict=True)
    mat = material_ref(v["material"], "block.material", ctx, out)
    if "density" not in out["materials"][v["material"]]:
        ctx.fail(f"materials.{v['material']}.density", "missing: free elements need a density",
                 "add density (kg/m^3)")
    fb = v.get("fixed_base", False)
    if not isinstance(fb, bool):
        ctx.fail("block.fixed_base", f"must be true or false, got {fb!r}", "write fixed_base: true")
    info = {"packing": v["packing"], "origin": origin, "size": size, "radius": radius,
            "material": v["material"], "fixed_base": fb}
    if size[0] < 4.0 * radius or size[1] < 2.0 * radius:
        ctx.fail("block.size", f"{size[0]:g} x {size[1]:g} m holds no block of elements of radius {radius:g} m",
                 "give a size of several element diameters, or a smaller radius")
    if v["packing"] == "hex":
        if "polydispersity" in v:
            ctx.fail("block.polydispersity", "only a poured block has it", "remove it or use packing: poured")
        check_jitter_pair(v, ctx, "a hex block")
        rows = None
        if "rows" in v:
            rows_f = ctx.number(v["rows"], "block.rows", 1.0)
            if rows_f != int(rows_f):
                ctx.fail("block.rows", f"must be a whole number, got {rows_f:g}", "write rows: 48")
            rows = int(min(rows_f, 1e15))
        per_row = size[0] / (2.0 * radius)
        n_rows = rows if rows is not None else (size[1] - 2.0 * radius) / (math.sqrt(3.0) * radius) + 1.0
        check_count(ctx, "block", per_row * n_rows)
        x, y, r = builders.hex_block(origin, size, radius, rows)
        out["lattice"] = (x, y, radius)        # the sites before any jitter: roots are chosen on them
        jitter = parse_jitter(v, ctx, info)
        if jitter:
            x, y, r = builders.jitter_block(x, y, r, *jitter)
    else:
        if "rows" in v:
            ctx.fail("block.rows", "only a hex block has rows", "remove rows or use packing: hex")
        poly, seed = parse_poured(v, ctx, info, "hex")
        check_count(ctx, "block", 0.82 * size[0] * size[1] / (math.pi * radius ** 2))
        x, y, r = builders.poured_block(origin, size, radius, poly, seed)
    out["block_first"] = len(out["r"])
    add_particles(out, x, y, r, mat)
    if "container" in v:
        c = ctx.mapping(v["container"], "block.container", K.names(K.CONTAINER), K.required(K.CONTAINER))
        cmat = material_ref(c["material"], "block.container.material", ctx, out)
        top = float(np.max(y + r)) - origin[1]
        height = ctx.number(c.get("height", 1.25 * top), "block.container.height", 0.0, strict=True)
        if height < top:
            ctx.fail("block.container.height", f"{height:g} m is lower than the block ({top:.4g} m of elements)",
                     f"give a height of at least {top:.4g} m, or leave it out (1.25 x the block)")
        add_walls(out, builders.container_walls(origin, size, height, 0.5 * size[0]), cmat)
        info["container"] = {"material": c["material"], "height": height}
    out["block"] = info


def check_jitter_pair(v, ctx, noun):
    """A lattice block is jittered with both a seed and a jitter, or neither."""
    if ("seed" in v) != ("jitter" in v):
        have, lack = ("seed", "jitter") if "seed" in v else ("jitter", "seed")
        ctx.fail(f"block.{have}", f"{noun} with {have} needs {lack} too (a jittered lattice)",
                 "give both, e.g. jitter: 0.05, seed: 1, or neither")


def parse_jitter(v, ctx, info):
    """(jitter, seed) of a jittered lattice block, into info; None when it is not jittered."""
    if "jitter" not in v:
        return None
    jitter = ctx.number(v["jitter"], "block.jitter", 0.0)
    if jitter >= 0.5:
        ctx.fail("block.jitter", f"{jitter:g} is too wide", "keep it below 0.5 (a fraction of the radius)")
    seed = check_seed(v["seed"], ctx)
    info.update(jitter=jitter, seed=seed)
    return jitter, seed


def parse_poured(v, ctx, info, lattice):
    """(polydispersity, seed) of a poured block (2D and 3D), into info; a jitter is the lattice's."""
    poly = ctx.number(v.get("polydispersity", 0.0), "block.polydispersity", 0.0)
    if poly >= 0.5:
        ctx.fail("block.polydispersity", f"{poly:g} is too wide", "keep it below 0.5")
    if "jitter" in v:
        ctx.fail("block.jitter", f"only a {lattice} block is jittered", f"remove jitter or use packing: {lattice}")
    seed = check_seed(v.get("seed", 0), ctx)
    info.update(polydispersity=poly, seed=seed)
    return poly, seed
