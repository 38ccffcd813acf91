"""Where the stages put things, computed from element positions (standard library only: the YADE
script imports it inside yade, the LIGGGHTS adapter in the project's Python).  The same rules as
the native engine's run (native_model/run/blade.py: block_surface, place_blade, cutting_duration;
run/boundaries.py: fix_base); tests/test_placement.py holds them equal on every cut scene."""
import math


def base_elements(elements, block):
    """Indices of the free elements of the bottom layer (lower edge within half a radius of the
    floor): the soil bin's floor, fixed at form_links.  elements: [(x, y, r, fixed)]."""
    y0, r0 = block["origin"][1], block["radius"]
    return [k for k, (x, y, r, fixed) in enumerate(elements) if not fixed and y - r < y0 + 0.5 * r0]


def surface(elements, block):
    """Height of the consolidated surface: the median over columns (4 r wide, the middle 80 % of
    the block) of the highest top of a free element."""
    x0, L, r0 = block["origin"][0], block["size"][0], block["radius"]
    lo, w = x0 + 0.1 * L, 4 * r0
    ncol = int(math.floor((0.8 * L + 1e-12) / w))
    tops = {}
    for x, y, r, fixed in elements:
        if fixed or not lo <= x < lo + ncol * w:
            continue
        c = int((x - lo) // w)
        tops[c] = max(tops.get(c, -math.inf), y + r)
    vals = sorted(tops.values())
    n = len(vals)
    return vals[n // 2] if n % 2 else 0.5 * (vals[n // 2 - 1] + vals[n // 2])


def blade_start(elements, block, blade):
    """(surface, tip_y, front_x, the blade's four corners counter-clockwise): the tip at the cutting
    depth below the surface, the front face start_gap before the leftmost free element above the
    tip; a vertical tine with its bevel on the back (a vertical front face), the front (facing the
    soil) or both sides (a wedge, each face at half the tip angle): blade.bevel."""
    top = surface(elements, block)
    tip_y = top - blade["depth"]
    front = min(x - r for x, y, r, fixed in elements if not fixed and y + r > tip_y) - blade["start_gap"]
    t, h = blade["thickness"], blade["height"]
    side, a = blade.get("bevel", "back"), math.radians(blade["tip_angle"])
    if side == "back":
        rise = min(t / math.tan(a), h)
        pts = [(front, tip_y), (front, tip_y + h), (front - t, tip_y + h), (front - t, tip_y + rise)]
    elif side == "front":
        rise = min(t / math.tan(a), h)
        pts = [(front - t, tip_y), (front, tip_y + rise), (front, tip_y + h), (front - t, tip_y + h)]
    else:
        rise = min(0.5 * t / math.tan(0.5 * a), h)
        pts = [(front - 0.5 * t, tip_y), (front, tip_y + rise), (front, tip_y + h), (front - t, tip_y + h),
               (front - t, tip_y + rise)]
    return top, tip_y, front, pts


def cutting_duration(block, blade):
    """Until the back face has passed the block's far edge (plus the ramp's lag)."""
    travel = blade["start_gap"] + 1.1 * block["size"][0] + blade["thickness"]
    return travel / blade["speed"] + 0.5 * blade["ramp"]
