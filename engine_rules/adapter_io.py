"""What the YADE and LIGGGHTS adapters share (standard library only: the YADE script imports it inside
yade, the LIGGGHTS adapter and the pipeline in the project's Python): reading and writing numbers of a
resolved scene, and the one-line refusal."""
import sys


def num(v):
    """A number of the resolved scene (JSON writes infinity as "inf")."""
    return float("inf") if v == "inf" else float(v)


def fmt(v):
    """A CSV field: strings and integers as they are, floats with every digit."""
    if isinstance(v, str):
        return v
    if isinstance(v, int) and not isinstance(v, bool):
        return str(v)
    return "%.17g" % v


def refuse(path, what, fix):
    """One line naming the file, what is wrong and the fix; exit code 2."""
    sys.stderr.write(f"error: {path}: {what}; {fix}\n")
    sys.exit(2)
