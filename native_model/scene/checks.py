"""The checks every section parser uses: one :class:`Checks` a file, whose failures are one
:class:`SceneError` line naming the file, the key and the fix; and the limits of one run."""
import math

from ..errors import SceneError

# what one run may ask for: larger is refused with the count (a typo such as rows: 1000000000
# or r: 1e-300 would otherwise hang the machine or exhaust its memory)
MAX_ELEMENTS = 2_000_000
MAX_CD = 100.0                 # past that a link spans the block: O(N^2) pairs (the stability probes use 100)
MIN_WALL_LENGTH = 1.0e-9       # m


class Checks:
    def __init__(self, source):
        self.source = source

    def fail(self, key, problem, fix=""):
        raise SceneError(self.source, key, problem, fix)

    def mapping(self, value, key, allowed, required=()):
        if not isinstance(value, dict):
            self.fail(key, f"must be a mapping, got {type(value).__name__}",
                      f"write it as {{{', '.join(allowed)}}}")
        for k in value:
            if k not in allowed:
                self.fail(f"{key}.{k}" if key else str(k), "unknown key",
                          f"use one of: {', '.join(allowed)}")
        for k in required:
            if k not in value:
                self.fail(f"{key}.{k}" if key else k, "missing", f"add {k}")
        return value

    def number(self, value, key, minimum=None, strict=False, allow_inf=False):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            shown = repr(value) if len(repr(value)) <= 40 else repr(value)[:37] + "..."
            self.fail(key, f"must be a number, got {shown}", "write a number in SI units")
        try:
            value = float(value)
        except OverflowError:
            self.fail(key, f"an integer of {len(str(value))} digits is out of range", "write a number in SI units")
        if math.isnan(value):
            self.fail(key, "is NaN", "write a finite number")
        if math.isinf(value) and not allow_inf:
            self.fail(key, "is infinite", "write a finite number")
        if minimum is not None:
            if strict and not value > minimum:
                self.fail(key, f"must be > {minimum:g}, got {value:g}", "give a positive value")
            if not strict and value < minimum:
                self.fail(key, f"must be >= {minimum:g}, got {value:g}", "give a non-negative value")
        return value

    def vector2(self, value, key):
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            self.fail(key, f"must be a pair [x, y], got {value!r}", "write [x, y] in metres or m/s")
        return [self.number(v, f"{key}[{c}]") for c, v in enumerate(value)]


def material_ref(val, key, ctx, out):
    if not isinstance(val, str) or val not in out["materials"]:
        ctx.fail(key, f"unknown material {val!r}", f"use one of: {', '.join(out['materials'])}")
    return out["material_names"].index(val)


def check_count(ctx, key, count):
    if not count <= MAX_ELEMENTS:
        ctx.fail(key, f"would make {count:.3g} elements, more than one run takes ({MAX_ELEMENTS})",
                 "give a smaller block or a larger radius")


def check_seed(seed, ctx):
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0 or seed >= 2 ** 63:
        ctx.fail("block.seed", f"must be a non-negative integer, got {seed!r}", "write seed: 1")
    return seed


def parse_sections(sections, data, ctx, out, see, empty=("particles", "walls")):
    """Run each section's parser, in the table's order, on what the scene gives: a section in
    ``empty`` that is left out is parsed as an empty list, a required one left out is one line, and a
    shape no parser foresaw is one line naming the section (``see``: where the format is told)."""
    for key, (parser, required) in sections.items():
        if key in data:
            try:
                parser(data[key], ctx, out)
            except SceneError:
                raise
            except (TypeError, ValueError, OverflowError, ZeroDivisionError, KeyError, AttributeError,
                    IndexError) as exc:   # a shape no validator foresaw: still one line, naming the section
                ctx.fail(key, f"cannot be read ({type(exc).__name__}: {exc})", f"see {see}")
        elif key in empty:
            parser([], ctx, out)
        elif required:
            ctx.fail(key, "missing", f"add the {key} section (see {see})")
    if len(out["r"]) == 0:
        ctx.fail("particles", "the scene has no elements", "list particles or add a block")


def check_stages_or_time(out, ctx):
    """A scene runs its stages (no time.duration beside them) or one stage of time.duration."""
    if not out.get("stages"):
        check_run_time(out, ctx, or_stages=True)
    elif "duration" in out:
        ctx.fail("time.duration", "given beside stages (each stage has its duration)", "remove time.duration")
    out.setdefault("duration", None)
    out.setdefault("output_every", None)


def check_run_time(out, ctx, or_stages):
    """A run without stages needs its duration and output interval, the interval within the run."""
    tail = ", or stages" if or_stages else ""
    if "duration" not in out:
        ctx.fail("time.duration", "missing", f"add duration (s){tail}")
    if "output_every" not in out:
        ctx.fail("output.every", "missing", f"add every (s) to output{tail}")
    if out["output_every"] > out["duration"]:
        ctx.fail("output.every", f"{out['output_every']:g} s is longer than time.duration",
                 "make output.every <= time.duration")
