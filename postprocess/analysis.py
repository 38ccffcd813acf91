"""What a soil-tillage engineer reads off a cut: draft, clods, loosening, rotation."""

import numpy as np


def smooth(y, window):
    """Centred moving average over ``window`` samples (odd), edges by shrinking windows."""
    y = np.asarray(y, float)
    w = max(1, int(window) | 1)
    if w == 1 or len(y) < 3:
        return y.copy()
    c = np.cumsum(np.insert(y, 0, 0.0))
    h = w // 2
    out = np.empty_like(y)
    for k in range(len(y)):
        a, b = max(0, k - h), min(len(y), k + h + 1)
        out[k] = (c[b] - c[a]) / (b - a)
    return out


def cutting_window(run, skip_fraction=0.25, ahead=0.0):
    """Rows of the cut with the blade inside the block: from when the front face has
    entered by ``skip_fraction`` of the block length to when it is ``ahead`` (m) short of
    the block's far edge (0: until it reaches it)."""
    ts = run.timeseries
    cut = ts[ts["stage"] == "cutting"]
    blk = run.meta.get("block") or {}
    st = run.stage("cutting")
    if cut.empty or st is None:
        return cut
    x0 = blk.get("origin", [0, 0])[0] if blk else st["blade_x0"] + 0.0
    L = blk.get("size", [0.0, 0.0])[0] if blk else 0.0
    lo = x0 + skip_fraction * L
    hi = x0 + L - ahead
    return cut[(cut["blade_x"] >= lo) & (cut["blade_x"] <= hi)]


def draft(run, skip_fraction=0.25):
    """Mean and peak draft (N, the soil's resistance against the blade's motion:
    minus the x force of the elements on the blade) while the blade is in the block,
    and the mean vertical force (N, positive up); a 3D run's also the mean side force (N, along y,
    across the cut: blade_fy there, its vertical blade_fz)."""
    w = cutting_window(run, skip_fraction)
    three = "blade_fz" in w.columns
    if w.empty:
        return {"mean_draft": float("nan"), "peak_draft": float("nan"), "mean_vertical": float("nan"),
                **({"mean_side": float("nan")} if three else {})}
    out = {"mean_draft": float(-w["blade_fx"].mean()), "peak_draft": float((-w["blade_fx"]).max()),
           "mean_vertical": float(w["blade_fz" if three else "blade_fy"].mean())}
    if three:
        out["mean_side"] = float(w["blade_fy"].mean())
    return out


def clods(final, links):
    """Connected groups of linked elements: (sizes sorted descending, label per element)."""
    n = len(final)
    parent = np.arange(n)

    def find(a):
        root = a
        while parent[root] != root:
            root = parent[root]
        while parent[a] != root:
            parent[a], a = root, parent[a]
        return root

    if links is not None:
        for a, b in zip(links["i"].to_numpy(), links["j"].to_numpy()):
            ra, rb = find(int(a)), find(int(b))
            if ra != rb:
                parent[max(ra, rb)] = min(ra, rb)
    labels = np.array([find(k) for k in range(n)])
    free = final["fixed"].to_numpy() == 0 if "fixed" in final else np.ones(n, bool)
    _, counts = np.unique(labels[free], return_counts=True)
    return np.sort(counts)[::-1], labels


def clod_summary(final, links):
    sizes, _ = clods(final, links)
    return {"n_groups": int(len(sizes)), "largest_group": int(sizes[0]) if len(sizes) else 0,
            "detached_elements": int(np.sum(sizes == 1)),
            "clods": int(np.sum((sizes > 1) & (sizes < sizes[0]))) if len(sizes) else 0,
            "mean_clod_size": float(np.mean(sizes[(sizes > 1) & (sizes < sizes[0])]))
            if np.any((sizes > 1) & (sizes < sizes[0])) else 0.0}


def occupied_porosity(df, reach=2.0, resolution=None):
    """Porosity of the ground a set of elements covers: sample a grid (r/4), the
    ground is every point within ``reach`` radii of an element centre, the solid
    every point inside an element; porosity = 1 - solid / ground."""
    if df.empty:
        return float("nan")
    r_mean = float(df["r"].mean())
    h = resolution or r_mean / 4.0
    x, y, r = df["x"].to_numpy(), df["y"].to_numpy(), df["r"].to_numpy()
    pad = reach * r.max()
    xs = np.arange(x.min() - pad, x.max() + pad, h)
    ys = np.arange(y.min() - pad, y.max() + pad, h)
    ground = np.zeros((len(ys), len(xs)), bool)
    solid = np.zeros_like(ground)
    for cx, cy, cr in zip(x, y, r):
        i0, i1 = np.searchsorted(xs, [cx - reach * cr, cx + reach * cr])
        j0, j1 = np.searchsorted(ys, [cy - reach * cr, cy + reach * cr])
        d2 = (xs[None, i0:i1] - cx) ** 2 + (ys[j0:j1, None] - cy) ** 2
        ground[j0:j1, i0:i1] |= d2 <= (reach * cr) ** 2
        solid[j0:j1, i0:i1] |= d2 <= cr * cr
    return float(1.0 - solid.sum() / ground.sum())


def loosening(run):
    """Loosening of the disturbed zone: the elements that sat in the cut band (block
    length x [tip, surface]) before the cut, and the porosity of the ground they
    cover before and after it (``occupied_porosity``)."""
    st = run.stage("cutting")
    if st is None or run.snapshots is None:
        return {}
    blk = run.meta["block"]
    x0, L = blk["origin"][0], blk["size"][0]
    snaps = run.snapshots
    cut = snaps[snaps["stage"] == "cutting"]
    if cut.empty:
        return {}
    before = run.snapshot(cut["index"].iloc[0])
    zone = ((before["x"] >= x0) & (before["x"] <= x0 + L) & (before["y"] >= st["tip_y"])
            & (before["y"] <= st["surface"])).to_numpy()
    phi0, phi1 = occupied_porosity(before[zone]), occupied_porosity(run.final[zone])
    out = {"zone_elements": int(zone.sum()), "porosity_before": phi0, "porosity_after": phi1}
    rho = (run.meta.get("soil_density") or 0.0)
    if rho:            # bulk density of the zone in the 2D sense: solid fraction x particle density
        out.update(bulk_density_before=(1.0 - phi0) * rho, bulk_density_after=(1.0 - phi1) * rho)
    return out


def links_broken_in_rows(run):
    """The rise of timeseries.csv's n_links_broken over the cutting stage's rows."""
    ts = run.timeseries
    c = ts[ts["stage"] == "cutting"]
    return int(c["n_links_broken"].iloc[-1] - c["n_links_broken"].iloc[0]) if len(c) else 0


def blade_polygon_at(run, blade_x):
    """The blade's four corners at front-face position blade_x (from the resolved geometry in meta)."""
    from native_model.builders import blade_points
    st = run.stage("cutting")
    b = run.meta["blade"]
    return np.array(blade_points(blade_x, st["tip_y"], b["thickness"], b["tip_angle"], b["height"],
                                 b.get("bevel", "back")))


def _dist_to_polygon(px, py, poly):
    d = np.full(len(px), np.inf)
    for k in range(len(poly)):
        a, b = poly[k], poly[(k + 1) % len(poly)]
        e = b - a
        t = np.clip(((px - a[0]) * e[0] + (py - a[1]) * e[1]) / (e @ e), 0, 1)
        d = np.minimum(d, np.hypot(px - a[0] - t * e[0], py - a[1] - t * e[1]))
    return d


def blade_rotation(run, margin=0.1):
    """Rotation of the elements that touched the blade during the cut (any cutting
    snapshot with the element within (1 + margin) r of the blade), against the others."""
    if run.snapshots is None or run.stage("cutting") is None:
        return {}
    cut = run.snapshots[run.snapshots["stage"] == "cutting"]
    if cut.empty:
        return {}
    first = run.snapshot(cut["index"].iloc[0])
    touched = np.zeros(len(first), bool)
    for _, s in cut.iterrows():
        snap = run.snapshot(s["index"])
        d = _dist_to_polygon(snap["x"].to_numpy(), snap["y"].to_numpy(), blade_polygon_at(run, s["blade_x"]))
        touched |= d < (1.0 + margin) * snap["r"].to_numpy()
    rot = np.abs(run.final["theta"].to_numpy() - first["theta"].to_numpy())
    return {"n_touching_blade": int(touched.sum()),
            "mean_rotation_touching": float(rot[touched].mean()) if touched.any() else float("nan"),
            "mean_rotation_others": float(rot[~touched].mean()) if (~touched).any() else float("nan"),
            "touched": touched}


def shape_change(run):
    """Slump of the block once its container sides are gone: drop of the surface height and
    spread beyond the original edges, between the start and the end of the settle stage."""
    st = run.stage("settle")
    blk = run.meta.get("block")
    if st is None or run.snapshots is None or blk is None:
        return {}
    snaps = run.snapshots
    s = snaps[snaps["stage"] == "settle"]
    if s.empty:
        return {}
    a = run.snapshot(s["index"].iloc[0])
    later = snaps[snaps["t"] >= st["t_end"] - 1e-12]
    b = run.snapshot(later["index"].iloc[0]) if not later.empty else run.final
    x0, L = blk["origin"][0], blk["size"][0]

    def top(df):
        mid = df[(df["x"] > x0 + 0.25 * L) & (df["x"] < x0 + 0.75 * L)]
        return float((mid["y"] + mid["r"]).max())

    def spread(df):
        return float(max(x0 - (df["x"] - df["r"]).min(), (df["x"] + df["r"]).max() - (x0 + L), 0.0))

    h0 = top(a)
    return {"height_before": h0, "height_after": top(b), "slump": (h0 - top(b)) / h0,
            "spread": spread(b) - spread(a)}


def pair_overlaps(snapshot):
    """Mean and max overlap of the touching element pairs in a snapshot, over the smaller radius, by
    the pair's materials (soil-soil, root-root, root-soil): what the linear springs are asked to span."""
    from scipy.spatial import cKDTree
    xy = snapshot[["x", "y"]].to_numpy(float)
    r = snapshot["r"].to_numpy(float)
    mat = snapshot["material"].astype(str).to_numpy()
    pairs = cKDTree(xy).query_pairs(2.0 * float(r.max()), output_type="ndarray")
    if not len(pairs):
        return {}
    i, j = pairs[:, 0], pairs[:, 1]
    gap = np.hypot(*(xy[i] - xy[j]).T) - r[i] - r[j]
    touch = gap < 0.0
    i, j, ratio = i[touch], j[touch], -gap[touch] / np.minimum(r[i[touch]], r[j[touch]])
    kind = np.where(mat[i] <= mat[j], np.char.add(np.char.add(mat[i], "_"), mat[j]),
                    np.char.add(np.char.add(mat[j], "_"), mat[i]))
    out = {}
    for k in np.unique(kind):
        sel = ratio[kind == k]
        out[f"cut_mean_overlap_{k}"] = float(sel.mean())
        out[f"cut_max_overlap_{k}"] = float(sel.max())
    return out


def element_forces(snapshot):
    """Mean contact-force magnitude per material in a snapshot."""
    return snapshot.groupby("material")["fcontact"].mean().to_dict()


def summary(run):
    out = {"engine": run.meta.get("engine"), "scene": run.meta.get("scene"),
           "wall_seconds": run.meta.get("wall_seconds"), "status": run.meta.get("status"),
           "n_particles": run.meta.get("n_particles"),
           "n_links_broken": int(run.timeseries["n_links_broken"].iloc[-1])}
    pack = run.meta.get("packing") or {}       # the packing before the cut (meta.json, native engine)
    for k in ("consolidated_height", "max_overlap_ratio", "mean_overlap_ratio", "coordination_number"):
        if k in pack:
            out[f"packing_{k}"] = pack[k]
    if "max_pair_overlap_ratio" in run.meta:
        out["max_pair_overlap_ratio"] = run.meta["max_pair_overlap_ratio"]
    cut = run.stage("cutting") or {}
    for k in ("cracks_open", "links_reformed", "links_new"):   # native engine's meta
        if k in cut:
            out[k] = cut[k]
    if run.has_blade:
        out.update(draft(run))
        out.update(loosening(run))
        # links broken by the cut: every break (the native engine's count of the stage), else the counter's
        # rise over the cut's rows (postprocess/measures.py: one name, one definition)
        out["links_broken"] = cut["links_broken"] if "links_broken" in cut else links_broken_in_rows(run)
        rot = blade_rotation(run)
        rot.pop("touched", None)
        out.update(rot)
    if run.links is not None:
        out.update(clod_summary(run.final, run.links))
    if not run.has_blade:
        out.update(shape_change(run))
    if run.snapshots is not None and run.has_blade:
        cut = run.snapshots[run.snapshots["stage"] == "cutting"]
        if not cut.empty:
            mid = run.snapshot(cut["index"].iloc[len(cut) // 2])
            f = element_forces(mid)
            out.update({f"mean_force_{k}": float(v) for k, v in f.items()})
            if {"x", "y", "r"} <= set(mid.columns):
                out.update(pair_overlaps(mid))
    return out
