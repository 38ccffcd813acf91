"""Every measure a run's summary gives (``analysis.summary``), one name each, with its unit and what
it is: the one definition the docs (docs/measures.md, ``python -m postprocess measures``), the
sweeps' config check and the studies' units sidecars (``summary.units.csv``) read.

A 2D force is per the out-of-plane depth the mass model stands for (meta.json's
``units.out_of_plane_depth``, 42 mm for Table 3's element); ``per_depth`` marks those.
"""
from typing import NamedTuple


class Measure(NamedTuple):
    unit: str
    definition: str
    per_depth: bool = False


M = Measure
MEASURES = {
    "mean_draft": M("N", "mean horizontal soil force against the blade's motion while its front face is in the "
                         "block, from a quarter of the block's length on (the draft window)", True),
    "peak_draft": M("N", "the highest draft of a row within the draft window", True),
    "mean_vertical": M("N", "mean vertical force of the soil on the blade (positive up) within the draft window", True),
    "links_broken": M("1", "links broken during the cut (every break: a pair that breaks, re-links and breaks "
                           "again counts twice; the cutting stage's count in meta.json, else the rise of "
                           "timeseries.csv's n_links_broken over the cut's rows)"),
    "n_links_broken": M("1", "links broken since t = 0, the last row of timeseries.csv's counter"),
    "cracks_open": M("1", "links of the cut's start that are gone at its end"),
    "links_reformed": M("1", "breaks in the cut that did not leave a crack (the pair re-linked)"),
    "links_new": M("1", "links at the cut's end that were not there at its start"),
    "zone_elements": M("1", "elements in the cut band (block length x tip to surface) before the cut"),
    "porosity_before": M("1", "porosity of the ground the cut band's elements cover, before the cut"),
    "porosity_after": M("1", "the same after the cut"),
    "bulk_density_before": M("kg/m^3", "solid fraction x particle density of the cut band, before the cut"),
    "bulk_density_after": M("kg/m^3", "the same after the cut"),
    "n_touching_blade": M("1", "elements that touched the blade in a cutting snapshot"),
    "mean_rotation_touching": M("rad", "mean |rotation| over the cut of the elements that touched the blade"),
    "mean_rotation_others": M("rad", "the same of the others"),
    "n_groups": M("1", "connected groups of linked elements at the end (a clod count including singles)"),
    "largest_group": M("1", "elements in the largest linked group (the intact block)"),
    "detached_elements": M("1", "elements without a link at the end"),
    "clods": M("1", "linked groups of more than one element, other than the largest"),
    "mean_clod_size": M("1", "mean elements per clod"),
    "height_before": M("m", "surface height at the settle stage's start (middle half of the block)"),
    "height_after": M("m", "the same at its end"),
    "slump": M("1", "drop of the surface over the settle stage, a fraction of height_before"),
    "spread": M("m", "how far the block spread past its original edges over the settle stage"),
    "packing_consolidated_height": M("m", "the block's surface height before the cut (median over columns)"),
    "packing_max_overlap_ratio": M("1", "the largest element-pair overlap before the cut, over the smaller radius"),
    "packing_mean_overlap_ratio": M("1", "the mean element-pair overlap before the cut, over the smaller radius"),
    "packing_coordination_number": M("1", "contacts per free element before the cut"),
    "max_pair_overlap_ratio": M("1", "the largest element-pair overlap over the run's rows, over the smaller radius"),
    "mean_force_<material>": M("N", "mean contact-force magnitude on the elements of a material, in the "
                                    "cut's middle snapshot", True),
    "cut_mean_overlap_<pair>": M("1", "mean overlap of the touching element pairs of two materials (soil_soil, "
                                      "root_root, root_soil), over the smaller radius, in the cut's middle snapshot"),
    "cut_max_overlap_<pair>": M("1", "the largest such overlap in that snapshot"),
    "wall_seconds": M("s", "the run's wall time"),
    "n_particles": M("1", "elements in the scene"),
    "engine": M("", "native, yade or liggghts"),
    "scene": M("", "the scene's name"),
    "status": M("", "ok or unstable"),
}


def lookup(name):
    """The Measure of a summary key (mean_force_soil is mean_force_<material>, cut_max_overlap_root_soil
    is cut_max_overlap_<pair>), or None."""
    if name in MEASURES:
        return MEASURES[name]
    for family in ("mean_force_", "cut_mean_overlap_", "cut_max_overlap_"):
        if name.startswith(family):
            return MEASURES[next(k for k in MEASURES if k.startswith(family) and "<" in k)]
    return None


def numeric():
    """The names a sweep may ask for (numbers)."""
    return [n for n, m in MEASURES.items() if m.unit and "<" not in n]


def run_depth(meta):
    """The out-of-plane depth (m) a run's 2D forces are per (meta.json's units), or None."""
    return (meta.get("units") or {}).get("out_of_plane_depth")


def per_depth(depth):
    """" per 42 mm of depth" for a depth in m, or "" without one."""
    return f" per {1e3 * depth:.3g} mm of depth" if depth else ""


def unit_of(m, depth=None):
    """A Measure's unit, per the run's depth where it is a 2D force."""
    return m.unit + (per_depth(depth) if m.per_depth else "")


def units_table(columns, depth=None):
    """Rows (column, unit, definition) of a study's table: its columns that are measures (a column
    measure_mean or measure_ci95 is the measure's unit)."""
    rows = []
    for c in columns:
        base = c[:-5] if c.endswith("_mean") else c[:-5] if c.endswith("_ci95") else c
        m = lookup(base)
        if m is None:
            continue
        unit = unit_of(m, depth)
        what = m.definition if base == c else (("mean over the packings of: " if c.endswith("_mean") else
                                                "95 % half-width (Student t over the packings) of: ") + m.definition)
        rows.append((c, unit, what))
    return rows


def write_units(summary_csv, columns, depth=None, extra=()):
    """``<summary>.units.csv`` beside a study's summary (pandas: column, unit, definition); ``extra``:
    rows of other columns (a sweep's varied scene keys)."""
    import csv
    from pathlib import Path
    path = Path(summary_csv).with_suffix(".units.csv")
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["column", "unit", "definition"])
        w.writerows(list(extra) + units_table(columns, depth))
    return path


def markdown():
    """docs/measures.md: every measure, its unit and definition."""
    lines = ["# Measures: one name per quantity", "",
             "What a run's summary gives (`python -m postprocess summary RUN`, the studies' `summary.csv`), written",
             "from `postprocess/measures.py` by `python -m postprocess measures --out docs/measures.md` (a test keeps",
             "them equal). A 2D force is per the out-of-plane depth the mass model stands for (meta.json's",
             "`units.out_of_plane_depth`: 42 mm for Table 3's element); divide by it for N per metre of blade width.",
             "The result layout's columns have their units in every run's meta.json (`units.columns`).", "",
             "| measure | unit | per depth | definition |", "|---|---|---|---|"]
    for name, m in MEASURES.items():
        lines.append(f"| `{name}` | {m.unit or '-'} | {'yes' if m.per_depth else ''} | {m.definition} |")
    return "\n".join(lines) + "\n"
