"""The README's figures of the paper-size scenes (snakemake script): docs/figures/, made from the
runs on the hex lattice (packing 0) of the findings study; index.txt lists what was written."""
import sys
sys.stderr = open(snakemake.log[0], "w")
from pathlib import Path

from postprocess import plots
from postprocess.io import load_run

OUT = Path(snakemake.output[0]).parent
OUT.mkdir(parents=True, exist_ok=True)
have = set(snakemake.params.scene_ids.values())
_runs = {}


def run(name):
    sid = f"paper_{name}" if f"paper_{name}" in have else name
    if sid not in _runs:
        _runs[sid] = load_run(Path("results") / sid / "native")
    return _runs[sid]


def available(*names):
    return all(f"paper_{n}" in have or n in have for n in names)


FIGURES = [
    ("fig11b_force.png", ("fig09_root12_v04",), lambda f: plots.force_curve([run("fig09_root12_v04")], f)),
    ("fig09_snapshots.png", ("fig09_root12_v04",), lambda f: plots.snapshots(run("fig09_root12_v04"), f)),
    ("fig10_forces.png", ("fig09_root12_v04",),
     lambda f: plots.snapshots(run("fig09_root12_v04"), f, colour_by="fcontact")),
    ("fig12_snapshots.png", ("fig12_simple_soil",),
     lambda f: plots.snapshots(run("fig12_simple_soil"), f, colour_by="fcontact")),
    ("fig07_no_tension.png", ("fig07_no_tension",), lambda f: plots.snapshots(run("fig07_no_tension"), f)),
    ("fig07_tension.png", ("fig07_tension",), lambda f: plots.snapshots(run("fig07_tension"), f)),
    ("fig08_cd04.png", ("fig08_cd04",), lambda f: plots.snapshots(run("fig08_cd04"), f)),
    ("fig08_cd16.png", ("fig08_cd16",), lambda f: plots.snapshots(run("fig08_cd16"), f)),
    ("fig08_force.png", ("fig08_cd04", "fig08_cd16"),
     lambda f: plots.force_curve([run("fig08_cd04"), run("fig08_cd16")], f, ["c_d = 0.04", "c_d = 0.16"])),
    ("fig12_force.png", ("fig12_simple_soil", "fig09_root12_v04"),
     lambda f: plots.force_curve([run("fig12_simple_soil"), run("fig09_root12_v04")], f,
                                 ["simple soil", "root-matted, 12 mm"])),
    ("fig13_force.png", ("fig09_root12_v04", "fig13_root12_v08"),
     lambda f: plots.force_curve([run("fig09_root12_v04"), run("fig13_root12_v08")], f, ["0.4 m/s", "0.8 m/s"])),
    ("fig14_force.png", ("fig14_root08", "fig09_root12_v04", "fig14_root20"),
     lambda f: plots.force_curve([run("fig14_root08"), run("fig09_root12_v04"), run("fig14_root20")], f,
                                 ["roots 8 mm apart", "12 mm", "20 mm"])),
    ("rotation.png", ("fig09_root12_v04", "rolling_root12_v04"),
     lambda f: plots.rotation_plot([run("fig09_root12_v04"), run("rolling_root12_v04")],
                                   ["no rolling resistance", "rolling resistance"], f)),
    ("blade_bevels.png", ("fig12_simple_soil", "paper_blade_bevel_front_fig12_simple_soil",
                          "paper_blade_bevel_both_fig12_simple_soil"),
     lambda f: plots.blade_sides([run("fig12_simple_soil"), run("paper_blade_bevel_front_fig12_simple_soil"),
                                  run("paper_blade_bevel_both_fig12_simple_soil")],
                                 ["back (default)", "front", "both"], f)),
]

written = []
for name, needs, draw in FIGURES:
    if available(*needs):
        draw(OUT / name)
        written.append(name)
(OUT / "index.txt").write_text("".join(f"{n}\n" for n in written))
