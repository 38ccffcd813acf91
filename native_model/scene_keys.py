"""The scene format as a table: every section, every key with its unit, default and allowed values.

The validator (scene.py) takes its key lists from here, the scene reference (docs/scene_reference.md)
is written from it (``reference_markdown``) and so is the JSON Schema editors can use
(``json_schema``; ``python -m native_model schema``).  A key added to a parser but not here is an
unknown key to the validator: the table and the code cannot drift apart.
"""
from typing import NamedTuple, Tuple

REQUIRED = "required"


class Key(NamedTuple):
    name: str
    kind: str                 # number | integer | string | bool | enum | vector2 | vector3 | mapping | list | auto_number
    unit: str = ""
    default: object = None    # REQUIRED, a value, or a phrase (a default computed from the scene)
    allowed: str = ""         # the values the validator accepts, in words (enum: the choices, "|"-separated)
    doc: str = ""


class Section(NamedTuple):
    name: str
    shape: str                # scalar | mapping | list | named (name -> mapping) | stages | vector2
    keys: Tuple[Key, ...]
    required: bool
    doc: str


def _num(name, unit, default, allowed="", doc=""):
    return Key(name, "number", unit, default, allowed, doc)


MATERIAL = (
    _num("density", "kg/m^3", "none (a wall material)", "> 0", "element materials need it; walls have none"),
    _num("kn", "N/m", REQUIRED, "> 0", "normal spring k_n (eq. 3)"),
    _num("ks", "N/m", REQUIRED, ">= 0", "tangential spring k_s (eq. 5)"),
    _num("eta_n", "N s/m", REQUIRED, ">= 0", "normal dashpot eta_n (eq. 4)"),
    _num("eta_s", "N s/m", REQUIRED, ">= 0", "tangential dashpot eta_s"),
    _num("mu", "-", REQUIRED, ">= 0", "Coulomb friction coefficient of the slider"),
    _num("kt", "N/m", 0.0, ">= 0", "tensile link spring k_t (sec. 2.3); 0: no tension; needs cd"),
    _num("eta_t", "N s/m", ".inf", "> 0, .inf", "tensile link dashpot (Maxwell element, eq. 11); .inf: a plain spring"),
    _num("cd", "-", 0.0, "0 to 100", "coefficient of distance: a link holds while D <= (1 + cd)(r_i + r_j)"),
    _num("ft_max", "N", ".inf", "> 0, .inf", "tensile strength of a link; .inf: cut by distance only"),
    _num("kr", "N m/rad", 0.0, ">= 0", "rolling spring (sec. 4.2's proposal); with mu_r"),
    _num("mu_r", "-", 0.0, ">= 0", "rolling friction: the rolling moment is capped at mu_r r_eff f_n; with kr"),
    _num("fs_max", "N", 0.0, "> 0, .inf", "shear strength of a link (a bond, YADE CohFrict); needs kt"),
)

PARTICLE = (
    _num("x", "m", REQUIRED), _num("y", "m", REQUIRED), _num("r", "m", REQUIRED, "> 0", "radius"),
    Key("material", "string", "", REQUIRED, "a material's name"),
    _num("vx", "m/s", 0.0), _num("vy", "m/s", 0.0), _num("omega", "rad/s", 0.0, "", "angular velocity"),
    Key("fixed", "bool", "", False, "true | false", "a fixed element does not move (a kinematic obstacle)"),
)

WALL = (
    Key("from", "vector2", "m", REQUIRED, "[x, y]", "one end of the segment"),
    Key("to", "vector2", "m", REQUIRED, "[x, y]", "the other end (at least 1 nm away)"),
    Key("material", "string", "", REQUIRED, "a material without kt"),
    Key("body", "string", "", "the segment alone", "a name", "segments of one body touch an element once"),
)

# a 3D scene (dimensions: 3): x along the cut, y across, z up
PARTICLE_3D = (
    _num("x", "m", REQUIRED), _num("y", "m", REQUIRED, "", "across the cut"), _num("z", "m", REQUIRED, "", "up"),
    _num("r", "m", REQUIRED, "> 0", "radius"),
    Key("material", "string", "", REQUIRED, "a material's name"),
    _num("vx", "m/s", 0.0), _num("vy", "m/s", 0.0), _num("vz", "m/s", 0.0),
    Key("omega", "vector3", "rad/s", [0.0, 0.0, 0.0], "[wx, wy, wz]",
        "angular velocity (a 2D spin w in the x-z plane is [0, -w, 0])"),
    Key("fixed", "bool", "", False, "true | false", "a fixed element does not move (a kinematic obstacle)"),
)

PLANE = (
    Key("kind", "enum", "", REQUIRED, "plane"),
    Key("point", "vector3", "m", REQUIRED, "[x, y, z]", "a point of the plane"),
    Key("normal", "vector3", "-", REQUIRED, "[nx, ny, nz], not zero", "into the soil: the half-space behind is solid"),
    Key("material", "string", "", REQUIRED, "a material without kt"),
    Key("velocity", "vector3", "m/s", [0.0, 0.0, 0.0], "[vx, vy, vz]", "the plane moves at this velocity"),
)

MESH = (
    Key("kind", "enum", "", REQUIRED, "mesh"),
    Key("file", "string", "", REQUIRED, "a path (relative to the scene file)",
        "a triangle mesh meshio reads (STL, as LIGGGHTS and YADE users draw their tools); one contact per element"),
    Key("material", "string", "", REQUIRED, "a material without kt"),
    Key("velocity", "vector3", "m/s", [0.0, 0.0, 0.0], "[vx, vy, vz]", "the mesh moves at this velocity"),
)

BLOCK_3D = (
    Key("packing", "enum", "", REQUIRED, "fcc | poured",
        "fcc: the face-centred cubic lattice (12 contacts a sphere); poured: rained under gravity"),
    Key("origin", "vector3", "m", [0.0, 0.0, 0.0], "[x, y, z]", "the corner at the lowest x, y, z"),
    Key("size", "vector3", "m", REQUIRED, "[length, width, height] > 0", "the box the spheres fill"),
    _num("radius", "m", REQUIRED, "> 0", "sphere radius"),
    Key("seed", "integer", "", "none (poured: 0)", ">= 0", "the packing's random seed (fcc: with jitter)"),
    _num("jitter", "-", "none", "0 to < 0.5 (fcc only, with seed)",
         "each sphere shrunk by up to jitter x r and moved within its site"),
    _num("polydispersity", "-", 0.0, "0 to < 0.5 (poured only)", "radii uniform in r (1 +- polydispersity)"),
    Key("material", "string", "", REQUIRED, "an element material"),
    Key("container", "mapping", "", "none", "{material, across}", "the floor and four sides, one-sided planes"),
    Key("fixed_base", "bool", "", False, "true | false", "fix the bottom layer at form_links (the soil bin's floor)"),
)

CONTAINER_3D = (
    Key("material", "string", "", REQUIRED, "a wall material", "the floor and the two ends (x = const)"),
    Key("across", "string", "", "container.material", "a wall material",
        "the two walls across the cut (y = const), kept through form_links: a glass-sided bin (mu: 0)"),
)

# 3D straight roots: vertical, of an FCC block's own sites (builders.fcc_roots)
ROOTS_3D = (
    Key("material", "string", "", REQUIRED, "an element material"),
    _num("diameter", "m", REQUIRED, "> 0", "root diameter (a sheet's thickness)"),
    _num("spacing", "m", REQUIRED, ">= diameter", "distance between root axes, along the cut and (grid) across it"),
    Key("layout", "enum", "", "grid", "grid | sheet",
        "grid: cylinders on a square grid (a root mat); sheet: sheets across the whole width (a 2D root band's 3D "
        "counterpart)"),
    _num("first", "m", "spacing / 2", "d/2 to the block's length - d/2", "x of the first axis from the block's origin"),
)

# the sections a 3D scene may hold (the others are 2D generators: refused by name)
SECTIONS_3D = ("name", "dimensions", "mass", "gravity", "time", "output", "materials", "particles", "walls",
               "block", "roots", "blade", "pairs", "links", "integrator", "tangential", "neighbor", "checks",
               "stages")

CONTAINER = (
    Key("material", "string", "", REQUIRED, "a wall material"),
    _num("height", "m", "1.25 x the block's top", "> 0", "height of the side walls"),
)

BLOCK = (
    Key("packing", "enum", "", REQUIRED, "hex | poured", "hex: the paper's lattice; poured: rained under gravity"),
    Key("origin", "vector2", "m", [0.0, 0.0], "[x, y]", "lower left corner"),
    Key("size", "vector2", "m", REQUIRED, "[length, height] > 0", "the block's extent (120 x 80 mm in the paper)"),
    _num("radius", "m", REQUIRED, "> 0", "element radius (mean radius of a poured block)"),
    Key("rows", "integer", "", "as many as fit the height", ">= 1 (hex only)", "rows of the hex lattice (48: 2856 elements)"),
    _num("polydispersity", "-", 0.0, "0 to < 0.5 (poured only)", "radii uniform in r (1 +- polydispersity)"),
    Key("seed", "integer", "", "0 (poured)", ">= 0", "the packing's random seed (hex: with jitter)"),
    _num("jitter", "-", "none", "0 to < 0.5 (hex only, with seed)",
         "each element shrunk by up to jitter x r and moved within its lattice disk"),
    Key("material", "string", "", REQUIRED, "an element material"),
    Key("container", "mapping", "", "none", "{material, height}", "floor and two side walls"),
    Key("fixed_base", "bool", "", False, "true | false", "fix the bottom layer at form_links (the soil bin's floor)"),
)

ROOTS = (
    Key("material", "string", "", REQUIRED, "an element material"),
    _num("diameter", "m", REQUIRED, "> 0", "root diameter (4 mm in the paper)"),
    _num("spacing", "m", REQUIRED, ">= diameter", "distance between root axes (8, 12, 20 mm)"),
    Key("orientation", "enum", "", "vertical", "vertical | horizontal", "vertical roots cross the cutting path"),
    Key("form", "enum", "", "large", "large | chain | lattice",
        "lattice: the block's own elements nearest each axis (the paper scenes); large, chain: added elements"),
    _num("first", "m", "spacing / 2", "d/2 to the block's width - d/2", "position of the first root's axis"),
)

PLANTS = (
    Key("spacing", "vector2", "m", "required without positions", "[sx, sy] > 0",
        "a grid of plants: sx along the cut over the block's width, sy across"),
    _num("reach", "m", 0.15, ">= 0", "the grid's plants within this distance of the section plane"),
    Key("positions", "list", "m", "none", "[[x, y], ...]", "plants placed one by one"),
)

ARCHITECTURE = (
    Key("architecture", "enum", "", REQUIRED, "straight | cplantbox | rsml", "a grown or measured root system"),
    Key("material", "string", "", REQUIRED, "an element material"),
    Key("parameters", "string", "", "required (cplantbox)", "a CPlantBox parameter file or one it ships",
        "e.g. wheat.xml"),
    _num("age", "days", "required (cplantbox)", "> 0", "the plants' age"),
    Key("seed", "integer", "", 1, ">= 0", "plant j grows with seed + j"),
    Key("plants", "mapping", "", "required (cplantbox)", "{spacing: [sx, sy], reach} or {positions: [[x, y], ...]}",
        "where the plants stand (m; x from the block's left edge, y across the section plane)"),
    Key("file", "string", "", "required (rsml)", "a path, or a file CPlantBox ships", "an RSML file"),
    Key("unit", "string", "", "from the file's metadata", "a length unit", "the RSML file's unit"),
    _num("section_y", "m", 0.0, "", "the plane of the 2D slab across the plants' row"),
)

BLADE = (
    Key("material", "string", "", REQUIRED, "a material without kt"),
    _num("thickness", "m", 5.0e-3, "> 0"),
    _num("tip_angle", "deg", 11.3, "> 0, < 90", "the bevel's angle: its length is thickness / tan(tip_angle)"),
    _num("depth", "m", REQUIRED, "> 0, < the block's height", "the tip below the consolidated surface"),
    _num("speed", "m/s", REQUIRED, "> 0", "the blade moves in +x"),
    _num("start_gap", "m", 5.0e-3, ">= 0", "the front face this far before the leftmost element"),
    _num("ramp", "s", 0.0, ">= 0", "time to reach the speed"),
    _num("height", "m", 0.06, "> depth", "the blade's height above its tip"),
    Key("contacts", "enum", "", "body", "body | segments", "one contact per element (body) or per segment (YADE facets)"),
    Key("bevel", "enum", "", "back", "back | front | both", "which side carries the bevel"),
)

# the 3D blade: the 2D tine's side view extruded across y (a closed prism of triangles, one body)
BLADE_3D = tuple(k for k in BLADE if k.name != "contacts") + (
    _num("width", "m", "the block's width", "> 0, <= the block's width",
         "across the cut, centred on the block; the block's width: a plane-strain blade (no end faces)"),
)

_STAGE_OUT = (_num("output_every", "s", "output.every", "> 0", "rows of timeseries.csv"),
              _num("snapshot_every", "s", "none", "> 0", "snapshots (CSV and VTU)"))
STAGES = {
    "consolidation": (Key("kind", "enum", "", REQUIRED, "consolidation"),
                      _num("duration", "s", REQUIRED, "> 0", "gravity, container on, no links yet")) + _STAGE_OUT,
    "form_links": (Key("kind", "enum", "", REQUIRED, "form_links"),
                   _num("tolerance", "-", 0.02, ">= 0", "link pairs closer than (1 + tolerance)(r_i + r_j)"),
                   Key("remove_container_sides", "bool", "", True, "true | false", "take the container's sides away")),
    "settle": (Key("kind", "enum", "", REQUIRED, "settle"), _num("duration", "s", REQUIRED, "> 0")) + _STAGE_OUT,
    "cutting": (Key("kind", "enum", "", REQUIRED, "cutting"),
                Key("duration", "auto_number", "s", "auto", "> 0 or auto", "auto: until the blade is through")) + _STAGE_OUT,
}

SECTIONS = (
    Section("name", "scalar", (Key("name", "string", "", REQUIRED, "a non-empty string"),), True, "the scene's name"),
    Section("dimensions", "scalar", (Key("dimensions", "enum", "", 2, "2 | 3",
                                         "3: spheres, planes and meshes (the keys of the 3D tables below)"),),
            False, "2D disks in the x-y plane (default) or 3D spheres, x along the cut, y across, z up"),
    Section("mass", "mapping", (Key("model", "enum", "", REQUIRED, "sphere | disk", "how a radius becomes a mass"),
                                _num("thickness", "m", "required (disk)", "> 0 (disk only)",
                                     "the disk's out-of-plane depth (0.042: Table 3's element mass)")),
            True, "the mass model"),
    Section("gravity", "vector2", (Key("gravity", "vector2", "m/s^2", [0.0, 0.0], "[gx, gy]"),), False, "gravity"),
    Section("time", "mapping", (Key("dt", "auto_number", "s", REQUIRED, "> 0 or auto",
                                    "the time step; auto: a fraction of the stable bound"),
                                _num("duration", "s", "the stages' sum", "> 0", "a scene without stages")),
            True, "time stepping"),
    Section("output", "mapping", (_num("every", "s", "required without stages", "> 0", "rows of timeseries.csv"),
                                  _num("snapshot_every", "s", "none", "> 0", "snapshots")),
            False, "what a run writes"),
    Section("materials", "named", MATERIAL, True, "name -> contact parameters (Table 3)"),
    Section("particles", "list", PARTICLE, False, "elements listed one by one"),
    Section("walls", "list", WALL, False, "straight wall segments"),
    Section("block", "mapping", BLOCK, False, "a generated block of elements"),
    Section("roots", "mapping", ROOTS, False,
            "straight roots (material, diameter, spacing, ...) or a root architecture (architecture: cplantbox | rsml)"),
    Section("blade", "mapping", BLADE, False, "a vertical tine moved in +x"),
    Section("pairs", "list", (Key("materials", "list", "", REQUIRED, "[A, B]", "the two materials"),) + MATERIAL[1:],
            False, "per-pair overrides of the mixing rule (materials.py)"),
    Section("links", "mapping", (Key("relink", "bool", "", True, "true | false", "a cut pair links again on a new contact"),
                                 Key("form_on_contact", "bool", "", True, "true | false",
                                     "false: links form only at t = 0 and at form_links (YADE's bonds)")),
            False, "the tensile links"),
    Section("integrator", "mapping", (_num("local_damping", "-", 0.0, "0 to < 1", "Cundall's local damping (YADE's)"),),
            False, "the integrator"),
    Section("tangential", "mapping", (Key("slider_limits", "enum", "", "spring_and_dashpot", "spring_and_dashpot | spring",
                                          "what the Coulomb slider caps"),
                                      Key("arm", "enum", "", "radius", "radius | contact_point",
                                          "moment arm of the tangential force")),
            False, "the tangential force's conventions"),
    Section("neighbor", "mapping", (_num("skin", "m", "r_min / 2", "> 0", "Verlet skin"),), False, "the neighbour list"),
    Section("checks", "mapping", (_num("initial_overlap_tolerance", "-", 1.0e-3, ">= 0",
                                       "initial overlaps allowed, of the smaller radius"),), False, "input checks"),
    Section("stages", "stages", (), False, "the run's stages, in order (each a mapping with its kind)"),
)

BY_NAME = {s.name: s for s in SECTIONS}


def dotted_key(dotted):
    """The Key of a dotted scene key (blade.depth, materials.soil.kt, block.container.height), or None."""
    parts = dotted.split(".")
    if parts[0] not in BY_NAME or len(parts) < 2:
        return None
    keys = BY_NAME[parts[0]].keys
    rest = parts[2:] if BY_NAME[parts[0]].shape == "named" else parts[1:]
    for k, name in enumerate(rest):
        key = next((x for x in keys if x.name == name), None)
        if key is None:
            return None
        if k == len(rest) - 1:
            return key
        keys = {"container": CONTAINER, "plants": PLANTS}.get(name, ())
    return None


def names(keys):
    """The key names of a tuple of Keys, in order."""
    return tuple(k.name for k in keys)


def required(keys):
    """The names of the keys every such mapping must give."""
    return tuple(k.name for k in keys if k.default == REQUIRED)


# --------------------------------------------------------------- the reference page
def _cell(v):
    if v == REQUIRED:
        return "**required**"
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return f"{v:g}"
    return str(v).replace("|", "\\|")


def _table(keys, prefix):
    rows = ["| key | unit | default | allowed | meaning |", "|---|---|---|---|---|"]
    for k in keys:
        rows.append(f"| `{prefix}{k.name}` | {k.unit or '-'} | {_cell(k.default)} | {_cell(k.allowed)} | {k.doc} |")
    return "\n".join(rows)


def reference_markdown():
    """docs/scene_reference.md: every section and key (written by ``python -m native_model reference``)."""
    out = ["# Scene reference", "",
           "Every section of a scene file and every key, with its unit, default and the values the validator "
           "accepts. Written by `python -m native_model reference` from `native_model/scene_keys.py`, the table "
           "the validator reads its keys from (a test keeps this page equal to it); `python -m native_model "
           "schema` prints the same as a JSON Schema for editors. SI units throughout.", ""]
    for s in SECTIONS:
        need = "required" if s.required else "optional"
        out += [f"## `{s.name}` ({need})", "", s.doc[0].upper() + s.doc[1:] + ".", ""]
        if s.shape in ("scalar", "vector2"):
            out += [_table(s.keys, ""), ""]
        elif s.shape == "named":
            out += ["A mapping of material names to their parameters:", "", _table(s.keys, f"{s.name}.NAME."), ""]
        elif s.shape == "list":
            out += ["A list of mappings:", "", _table(s.keys, f"{s.name}[k]."), ""]
        elif s.shape == "stages":
            for kind, keys in STAGES.items():
                out += [f"### stage `{kind}`", "", _table(keys, "stages[k]."), ""]
            out += ["A stage may also be written as its kind alone (`- form_links`).", ""]
        else:
            if s.name == "roots":
                out += ["Straight roots:", "", _table(ROOTS, "roots."), "",
                        "Or a grown or measured root system (`architecture: cplantbox` or `rsml`):", "",
                        _table(ARCHITECTURE, "roots."), "", "`roots.plants`:", "",
                        _table(PLANTS, "roots.plants."), ""]
                continue
            out += [_table(s.keys, f"{s.name}."), ""]
            if s.name == "block":
                out += ["`block.container`:", "", _table(CONTAINER, "block.container."), ""]
    out += ["## 3D scenes (`dimensions: 3`)", "",
            "A 3D scene holds the sections " + ", ".join(f"`{n}`" for n in SECTIONS_3D) + "; the mass model is "
            "the solid sphere (`mass` may be left out), `gravity` is `[gx, gy, gz]`, and the other sections read "
            "as above. Axes: x along the cut, y across, z up (a 2D scene is the x-z plane of a 3D one).", "",
            "### `particles` (3D)", "", _table(PARTICLE_3D, "particles[k]."), "",
            "### `walls` (3D): a plane", "", _table(PLANE, "walls[k]."), "",
            "### `walls` (3D): a triangle mesh", "", _table(MESH, "walls[k]."), "",
            "### `block` (3D)", "", _table(BLOCK_3D, "block."), "",
            "`block.container` (3D): the floor z = origin and the four sides x = origin, origin + length and "
            "y = origin, origin + width, one-sided planes; `form_links` takes the two ends (x) away and keeps the "
            "two walls across the cut (y):", "", _table(CONTAINER_3D, "block.container."), "",
            "### `roots` (3D)", "", "Vertical straight roots of the block's own elements (FCC sites, or a poured "
            "block's in the root's cross-section), linked along the root from t = 0 (the sites a root takes: "
            "docs/three_d.md).", "", _table(ROOTS_3D, "roots."), "",
            "### `blade` (3D)", "", "The 2D tine's side view (x-z) extruded across y, one body of triangles "
            "(an element touches it once); `stages` read as in 2D.", "", _table(BLADE_3D, "blade."), ""]
    return "\n".join(out).rstrip("\n") + "\n"


# --------------------------------------------------------------- the JSON Schema
def _type(k):
    if k.kind == "number":                 # YAML's .inf is a float: a number to the schema too
        return {"type": "number"}
    if k.kind == "integer":
        return {"type": "integer", "minimum": 0}
    if k.kind == "string":
        return {"type": "string"}
    if k.kind == "bool":
        return {"type": "boolean"}
    if k.kind == "enum":
        return {"enum": [v.strip() for v in k.allowed.split("|")]}
    if k.kind == "vector2":
        return {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}
    if k.kind == "vector3":
        return {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3}
    if k.kind == "auto_number":
        return {"anyOf": [{"type": "number", "exclusiveMinimum": 0}, {"const": "auto"}]}
    if k.kind == "mapping":
        return {"type": "object"}
    if k.kind == "list":
        return {"type": "array"}
    raise ValueError(f"unknown kind {k.kind!r} of key {k.name!r}")


def _describe(k):
    bits = [k.doc] if k.doc else []
    if k.unit and k.unit != "-":
        bits.append(f"unit {k.unit}")
    if k.default not in (None, REQUIRED):
        bits.append(f"default {_cell(k.default)}")
    return "; ".join(bits)


def _object(keys, extra=None):
    props = {k.name: dict(_type(k), description=_describe(k)) for k in keys}
    props.update(extra or {})
    return {"type": "object", "additionalProperties": False, "properties": props, "required": list(required(keys))}


def json_schema():
    """A JSON Schema (draft 2020-12) of the scene format, from the table: each section's keys, their
    types and choices, the required ones.  The validator checks more (ranges, cross-references,
    geometry); the schema is what an editor can check as one types."""
    props = {}
    for s in SECTIONS:
        if s.name == "dimensions":
            props[s.name] = {"enum": [2, 3], "description": s.doc}
        elif s.shape == "scalar":
            props[s.name] = dict(_type(s.keys[0]), description=s.doc)
        elif s.name == "gravity":
            props[s.name] = {"anyOf": [_type(s.keys[0]), _type(Key("gravity", "vector3"))],
                             "description": s.doc + " ([gx, gy, gz] in 3D)"}
        elif s.name == "particles":
            props[s.name] = {"type": "array", "items": {"anyOf": [_object(s.keys), _object(PARTICLE_3D)]},
                             "description": s.doc}
        elif s.name == "walls":
            props[s.name] = {"type": "array", "description": s.doc + "; in 3D planes and meshes",
                             "items": {"anyOf": [_object(s.keys), _object(PLANE), _object(MESH)]}}
        elif s.shape == "vector2":
            props[s.name] = dict(_type(s.keys[0]), description=s.doc)
        elif s.shape == "named":
            props[s.name] = {"type": "object", "minProperties": 1, "additionalProperties": _object(s.keys),
                             "description": s.doc}
        elif s.shape == "list":
            props[s.name] = {"type": "array", "items": _object(s.keys), "description": s.doc}
        elif s.shape == "stages":
            variants = [_object(keys) for keys in STAGES.values()]
            props[s.name] = {"type": "array", "minItems": 1, "description": s.doc,
                             "items": {"anyOf": variants + [{"enum": list(STAGES)}]}}
        elif s.name == "roots":
            arch = _object(ARCHITECTURE, {"plants": dict(_object(PLANTS), description="where the plants stand")})
            straight = _object(ROOTS, {"architecture": {"const": "straight"}})
            props[s.name] = {"description": s.doc + " (3D: vertical roots of the FCC block's sites)",
                             "anyOf": [straight, arch, _object(ROOTS_3D)]}
        elif s.name == "block":
            props[s.name] = {"description": s.doc, "anyOf": [
                _object(BLOCK, {"container": dict(_object(CONTAINER), description="floor and sides")}),
                _object(BLOCK_3D, {"container": dict(_object(CONTAINER_3D), description="floor and four sides")})]}
        elif s.name == "blade":
            props[s.name] = {"description": s.doc + " (3D: extruded across y)",
                             "anyOf": [_object(s.keys), _object(BLADE_3D)]}
        else:
            props[s.name] = dict(_object(s.keys), description=s.doc)
    return {"$schema": "https://json-schema.org/draft/2020-12/schema",
            "title": "native_model scene", "description": "A scene of the modified DEM, 2D or 3D (SI units).",
            "type": "object", "additionalProperties": False, "properties": props,
            "if": {"properties": {"dimensions": {"const": 3}}, "required": ["dimensions"]},
            "then": {"required": ["name", "time", "materials"],
                     "anyOf": [{"required": ["particles"]}, {"required": ["block"]}],
                     "propertyNames": {"enum": list(SECTIONS_3D)}},
            "else": {"required": [s.name for s in SECTIONS if s.required]}}
