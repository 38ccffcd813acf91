"""One measure of a sweep against each varied key (snakemake script): the summary's mean with its
95 % interval as error bars, one line per value of the other keys, every packing as a faint dot."""
import sys
sys.stderr = open(snakemake.log[0], "w")
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

keys, m = snakemake.params.varied, snakemake.wildcards.measure
table = pd.read_csv(snakemake.input.table)
summ = pd.read_csv(snakemake.input.summary)
fig, axes = plt.subplots(1, len(keys), figsize=(4.6 * len(keys), 3.6), squeeze=False)
for ax, key in zip(axes[0], keys):
    others = [k for k in keys if k != key]
    groups = summ.groupby(others, sort=False) if others else [((), summ)]
    for label, grp in groups:
        label = label if isinstance(label, tuple) else (label,)
        name = ", ".join(f"{k} = {v:g}" for k, v in zip(others, label)) or m
        grp = grp.sort_values(key)
        ax.errorbar(grp[key], grp[f"{m}_mean"], yerr=grp[f"{m}_ci95"].fillna(0), marker="o", capsize=4, label=name)
    ax.plot(table[key], table[m], ".", color="0.6", ms=4, zorder=0, label="each packing")
    ax.set_xticks(sorted(summ[key].unique()))           # the swept values, not a crowded auto scale
    ax.set_xlabel(key)
    ax.set_ylabel(m)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
fig.suptitle(f"{m}: mean and 95 % interval over {int(summ['n_seeds'].max())} packings", fontsize=9)
fig.tight_layout()
fig.savefig(snakemake.output[0], dpi=130)
