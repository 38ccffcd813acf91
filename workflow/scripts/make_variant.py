"""A scene with its time step scaled (snakemake script)."""
import sys
sys.stderr = open(snakemake.log[0], "w")
import yaml

src, dst = snakemake.input[0], snakemake.output[0]
factor = float(snakemake.wildcards.factor)
d = yaml.safe_load(open(src))
dt = d["time"]["dt"]
if dt == "auto":
    raise SystemExit(f"error: {src}: time.dt: a dt sweep needs a numeric dt; give time.dt in s")
d["time"]["dt"] = float(dt) * factor
d["name"] = f"{d['name']}__dt{snakemake.wildcards.factor}"
with open(dst, "w") as fh:
    fh.write(f"# {src} with dt x {factor:g} (workflow/scripts/make_variant.py)\n")
    yaml.safe_dump(d, fh, sort_keys=False, default_flow_style=None)
