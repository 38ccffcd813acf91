"""A seeded packing of a scene (snakemake script): a hex block jittered with seed k (no added
overlap, the count kept: native_model.builders.jitter_block), a poured block poured with seed k."""
import sys
sys.stderr = open(snakemake.log[0], "w")
import yaml

src, dst = snakemake.input[0], snakemake.output[0]
k = int(snakemake.wildcards.k)
d = yaml.safe_load(open(src))
block = d.get("block")
if not isinstance(block, dict):
    raise SystemExit(f"error: {src}: block: a packing study needs a block section; add one or drop the scene "
                     "from studies.findings")
if block.get("packing") == "hex":
    block.update(jitter=float(snakemake.params.jitter), seed=k)
else:
    block["seed"] = k
d["name"] = f"{d['name']}__p{k}"
with open(dst, "w") as fh:
    fh.write(f"# {src}, packing {k} (workflow/scripts/make_packing.py)\n")
    yaml.safe_dump(d, fh, sort_keys=False, default_flow_style=None)
