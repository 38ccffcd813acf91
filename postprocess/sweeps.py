"""A sweep's variants against a reference variant: paired differences over the packings (a variant
and the reference on packing k share the packing's seed), with Holm's correction across the study's
comparisons (every variant x measure), as the findings table does."""
import numpy as np
import pandas as pd

from .stats import holm, mean_ci, p_value

COLUMNS = ("measure", "n", "diff_mean", "diff_ci95", "p", "p_holm", "verdict")


def differs(diff_mean, p_adjusted, alpha=0.05):
    """higher / lower when the adjusted p-value is below alpha, else inconclusive."""
    if not (np.isfinite(p_adjusted) and np.isfinite(diff_mean)) or p_adjusted >= alpha:
        return "inconclusive"
    return "higher" if diff_mean > 0 else "lower"


def compare_to_reference(table, keys, measures, reference):
    """One row per (variant other than the reference, measure): the variant's values of the keys, the
    number of packings both ran on, the mean and 95 % half-width of variant - reference, its p-value,
    Holm's adjusted p over all rows, and the verdict at 0.05.  Empty (the columns only) without a
    reference.  ``table``: the sweep's table (a row per variant and packing, status ok or not)."""
    cols = list(keys) + list(COLUMNS)
    if not reference:
        return pd.DataFrame(columns=cols)
    ok = table[table["status"] == "ok"]
    is_ref = np.logical_and.reduce([np.isclose(ok[k].astype(float), float(reference[k])) for k in keys])
    ref = ok[is_ref].set_index("packing")
    rows = []
    for values, grp in ok[~is_ref].groupby(keys, sort=False):
        values = values if isinstance(values, tuple) else (values,)
        g = grp.set_index("packing")
        both = g.index.intersection(ref.index)
        for m in measures:
            d = (pd.to_numeric(g.loc[both, m]) - pd.to_numeric(ref.loc[both, m])).tolist()
            mean, ci, n = mean_ci(d)
            rows.append({**dict(zip(keys, values)), "measure": m, "n": n, "diff_mean": mean, "diff_ci95": ci,
                         "p": p_value(d)})
    out = pd.DataFrame(rows, columns=cols[:-2])
    out["p_holm"] = holm(out["p"].to_numpy()) if len(out) else []
    out["verdict"] = [differs(a, p) for a, p in zip(out["diff_mean"], out["p_holm"])]
    return out[cols]
