"""The ``blade`` section: a vertical tine moved in +x, a polygon of wall segments
(``builders.blade_polygon``)."""
import math

from .. import builders
from .. import scene_keys as K
from .checks import material_ref
from .model import add_walls

BLADE_KEYS = K.names(K.BLADE)
# body: the blade polygon is one wall body (an element touches it once); segments: each of its four
# segments is a contact of its own, as YADE's facets are (twice the contact at the tip)
BLADE_CONTACTS = ("body", "segments")


def parse_blade(v, ctx, out):
    if "block" not in out:
        ctx.fail("blade", "needs a block to cut", "add a block section")
    ctx.mapping(v, "blade", BLADE_KEYS, ("material", "depth", "speed"))
    mat = material_ref(v["material"], "blade.material", ctx, out)
    if out["materials"][v["material"]].get("kt", 0.0) > 0:
        ctx.fail(f"materials.{v['material']}.kt", "a wall material carries no tension", "remove kt")
    info = blade_info(v, ctx)
    blk = out["block"]
    check_blade_shape(info, ctx, blk["size"][1])
    top = blk["origin"][1] + blk["size"][1]
    front = blk["origin"][0] - info["start_gap"]
    segs = builders.blade_polygon(front, top - info["depth"], info["thickness"], info["tip_angle"],
                                  info["height"], info["bevel"])
    contacts = v.get("contacts", "body")
    if contacts not in BLADE_CONTACTS:
        ctx.fail("blade.contacts", f"{contacts!r} is not known",
                 "use body (one contact per element, default) or segments (one per segment, as YADE's facets)")
    info["contacts"] = contacts
    add_walls(out, [(a, b, "blade") for a, b in segs], mat, body="blade" if contacts == "body" else None)
    out["blade"] = info


def blade_info(v, ctx):
    """The tine's keys of a blade section with their defaults (2D and 3D)."""
    return {"material": v["material"], "bevel": v.get("bevel", "back"),
            "thickness": ctx.number(v.get("thickness", 5.0e-3), "blade.thickness", 0.0, strict=True),
            "tip_angle": ctx.number(v.get("tip_angle", 11.3), "blade.tip_angle", 0.0, strict=True),
            "depth": ctx.number(v["depth"], "blade.depth", 0.0, strict=True),
            "speed": ctx.number(v["speed"], "blade.speed", 0.0, strict=True),
            "start_gap": ctx.number(v.get("start_gap", 5.0e-3), "blade.start_gap", 0.0),
            "ramp": ctx.number(v.get("ramp", 0.0), "blade.ramp", 0.0),
            "height": ctx.number(v.get("height", 0.06), "blade.height", 0.0, strict=True)}


def check_blade_shape(info, ctx, block_height):
    """The tine's outline makes sense: a tip angle below 90 deg, a known bevel shorter than the
    blade, a depth within the block and a blade that reaches above the soil (2D and 3D)."""
    if info["tip_angle"] >= 90:
        ctx.fail("blade.tip_angle", f"{info['tip_angle']:g} deg is not a tip angle", "give degrees below 90")
    if info["bevel"] not in builders.BEVELS:
        ctx.fail("blade.bevel", f"{info['bevel']!r} is not a side of the blade",
                 "use back (vertical front face, default), front (the bevel faces the soil) or both")
    bevel = builders.bevel_length(info["thickness"], info["tip_angle"], info["bevel"])
    if bevel >= info["height"]:
        ctx.fail("blade.tip_angle", f"{info['tip_angle']:g} deg makes a bevel {bevel:.3g} m long, longer than the "
                 f"blade ({info['height']:g} m)",
                 f"give tip_angle > {math.degrees(math.atan(info['thickness'] / info['height'])):.3g} deg "
                 "or a taller blade (blade.height)")
    if info["depth"] >= block_height:
        ctx.fail("blade.depth", f"{info['depth']:g} m is not less than the block's height {block_height:g} m: "
                 "the tip would run below the floor", f"give a depth below {block_height:g} m")
    if info["height"] <= info["depth"]:
        ctx.fail("blade.height", f"{info['height']:g} m does not reach above the soil (depth {info['depth']:g} m)",
                 "give a blade taller than the cutting depth")
