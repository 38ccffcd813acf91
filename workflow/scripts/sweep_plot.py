"""One measure of a sweep against each varied key (snakemake script): the summary's mean with its
95 % interval as error bars, one line per value of the other keys, every packing as a faint dot;
with a reference variant, a second row: each variant's paired difference from it (mean and 95 %
interval over the packings, the verdict after Holm's correction in the legend).  Axes carry units
(summary.units.csv; a 2D force per the out-of-plane depth)."""
import sys
sys.stderr = open(snakemake.log[0], "w")
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

keys, m = snakemake.params.varied, snakemake.wildcards.measure
reference = snakemake.params.reference
table = pd.read_csv(snakemake.input.table)
summ = pd.read_csv(snakemake.input.summary)
units = pd.read_csv(snakemake.input.units).set_index("column")["unit"].to_dict()
comp = pd.read_csv(snakemake.input.comparison)
comp = comp[comp["measure"] == m] if len(comp) else comp
unit = units.get(f"{m}_mean", "")
label = f"{m} ({'-' if unit == '1' else unit})" if isinstance(unit, str) and unit else m
rows = 2 if reference and len(comp) else 1
fig, axes = plt.subplots(rows, len(keys), figsize=(4.6 * len(keys), 3.6 * rows), squeeze=False)
for ax, key in zip(axes[0], keys):
    others = [k for k in keys if k != key]
    groups = summ.groupby(others, sort=False) if others else [((), summ)]
    for lab, grp in groups:
        lab = lab if isinstance(lab, tuple) else (lab,)
        name = ", ".join(f"{k} = {v:g}" for k, v in zip(others, lab)) or m
        grp = grp.sort_values(key)
        ax.errorbar(grp[key], grp[f"{m}_mean"], yerr=grp[f"{m}_ci95"].fillna(0), marker="o", capsize=4, label=name)
    ax.plot(table[key], table[m], ".", color="0.6", ms=4, zorder=0, label="each packing")
    ax.set_xticks(sorted(summ[key].unique()))           # the swept values, not a crowded auto scale
    ax.set_xlabel(f"{key} ({units.get(key, '')})" if isinstance(units.get(key), str) else key)
    ax.set_ylabel(label)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
if rows == 2:
    ref_text = ", ".join(f"{k} = {v:g}" for k, v in reference.items())
    for ax, key in zip(axes[1], keys):
        others = [k for k in keys if k != key]
        groups = comp.groupby(others, sort=False) if others else [((), comp)]
        for lab, grp in groups:
            lab = lab if isinstance(lab, tuple) else (lab,)
            grp = grp.sort_values(key)
            verdicts = ", ".join(f"{v:g}: {w}" for v, w in zip(grp[key], grp["verdict"]))
            name = ", ".join(f"{k} = {v:g}" for k, v in zip(others, lab))
            ax.errorbar(grp[key], grp["diff_mean"], yerr=grp["diff_ci95"].fillna(0), marker="s", capsize=4,
                        label=(name + "; " if name else "") + verdicts)
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_xticks(sorted(summ[key].unique()))
        ax.set_xlabel(f"{key} ({units.get(key, '')})" if isinstance(units.get(key), str) else key)
        ax.set_ylabel(f"{m} - reference" + (f" ({'-' if unit == '1' else unit})" if isinstance(unit, str) and unit else ""))
        ax.set_title(f"paired difference from\n{ref_text} (Holm over the study)", fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
fig.suptitle(f"{m}: mean and 95 % interval over {int(summ['n_seeds'].max())} packings", fontsize=9)
fig.tight_layout()
fig.savefig(snakemake.output[0], dpi=130)
