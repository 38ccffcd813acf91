"""Figures of a cut (matplotlib, Agg): force curves, snapshots, animation."""
import shutil
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle, Polygon, Rectangle  # noqa: E402

from . import analysis, measures  # noqa: E402

SOIL_COLOUR, ROOT_COLOUR = "#d9b38c", "#4a2f1b"


def per_depth(run):
    """" per 42 mm of depth" for a 2D run's forces (the out-of-plane depth its mass model stands for), or ""."""
    return measures.per_depth(measures.run_depth(run.meta) or run.meta.get("mass_thickness"))


def draft_window(ax, run, colour="0.85", label=True):
    """Shade the draft window (the rows analysis.draft averages: the front face from a quarter of the
    block's length to its far edge) on a force-displacement axis, and draw the mean draft across it."""
    cut = run.timeseries[run.timeseries["stage"] == "cutting"]
    w = analysis.cutting_window(run)
    if cut.empty or w.empty:
        return
    x0 = cut["blade_x"].iloc[0]
    lo, hi = (w["blade_x"].min() - x0) * 1e3, (w["blade_x"].max() - x0) * 1e3
    ax.axvspan(lo, hi, color=colour, alpha=0.35, zorder=0,
               label="draft window (mean_draft, peak_draft)" if label else None)
    ax.hlines(-w["blade_fx"].mean(), lo, hi, colors="k", linestyles="--", lw=0.9,
              label="mean draft over the window" if label else None)


def force_curve(runs, out, labels=None, window=15):
    """Blade draft against blade displacement (the paper's Fig. 11b): raw and smoothed, the draft
    window shaded.  ``runs``: one or several loaded runs overlaid."""
    fig, ax = plt.subplots(figsize=(7, 4))
    for k, run in enumerate(runs):
        cut = run.timeseries[run.timeseries["stage"] == "cutting"]
        if cut.empty:
            continue
        disp = (cut["blade_x"] - cut["blade_x"].iloc[0]) * 1e3
        lab = labels[k] if labels else f"{run.meta.get('engine')}: {run.meta.get('scene')}"
        draft = -cut["blade_fx"].to_numpy()
        line, = ax.plot(disp, draft, lw=0.6, alpha=0.35)
        ax.plot(disp, analysis.smooth(draft, window), lw=1.8, color=line.get_color(),
                label=f"{lab} (smoothed, {window} rows)")
        if k == 0:
            draft_window(ax, run)
    ax.set_xlabel("blade displacement (mm)")
    ax.set_ylabel(f"draft: soil resistance to the blade (N{per_depth(runs[0]) if runs else ''})")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Cutting resistance (raw: thin, smoothed: thick; shaded: the draft window)")
    fig.tight_layout()
    fig.savefig(out, dpi=150)
    plt.close(fig)


def _blade_patch(run, blade_x):
    if run.stage("cutting") is None or blade_x is None or not np.isfinite(blade_x):
        return None
    return Polygon(analysis.blade_polygon_at(run, blade_x), closed=True, fc="#7a8896", ec="k", lw=0.8)


def draw_elements(ax, df, colour_by="material", vmax=None, cmap="viridis"):
    circles = [Circle((x, y), r) for x, y, r in zip(df["x"], df["y"], df["r"])]
    if colour_by == "material":
        cols = [ROOT_COLOUR if m == "root" else SOIL_COLOUR for m in df["material"]]
        pc = PatchCollection(circles, facecolors=cols, edgecolors="k", linewidths=0.1)
    else:
        pc = PatchCollection(circles, cmap=cmap, edgecolors="none")
        pc.set_array(df[colour_by].to_numpy())
        pc.set_clim(0, vmax if vmax else max(df[colour_by].max(), 1e-30))
    ax.add_collection(pc)
    return pc


def _frame(ax, run):
    blk = run.meta.get("block")
    if blk:
        x0, y0 = blk["origin"]
        L, H = blk["size"]
        ax.set_xlim(x0 - 0.35 * L, x0 + 1.35 * L)
        ax.set_ylim(y0 - 0.05 * H, y0 + 1.6 * H)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def snapshot_panel(ax, run, index, colour_by="material", vmax=None, frame=None):
    """One snapshot on ax: the elements (soil and roots in two colours, or coloured by a column), the
    blade where it was, the block's frame; returns the elements' PatchCollection."""
    row = run.snapshots[run.snapshots["index"] == index].iloc[0]
    pc = draw_elements(ax, run.snapshot(index) if frame is None else frame, colour_by, vmax)
    patch = _blade_patch(run, row["blade_x"]) if row["stage"] == "cutting" else None
    if patch is not None:
        ax.add_patch(patch)
    _frame(ax, run)
    ax.set_title(f"t = {row['t']:.3f} s ({row['stage']})", fontsize=9)
    return pc


def snapshots(run, out, indices=None, colour_by="material", ncols=3):
    """Several snapshots of the block side by side (Fig. 9: soil and roots in two colours;
    colour_by='fcontact': the contact force each element carries, Figs. 10, 12-14)."""
    snaps = run.snapshots
    if indices is None:
        cut = snaps[snaps["stage"] == "cutting"]
        pick = cut if len(cut) else snaps
        indices = pick["index"].to_numpy()[np.linspace(0, len(pick) - 1, min(6, len(pick))).astype(int)]
    frames = [run.snapshot(i) for i in indices]
    vmax = np.percentile(np.concatenate([f["fcontact"].to_numpy() for f in frames]), 99) if colour_by != "material" else None
    nrows = int(np.ceil(len(frames) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.2 * ncols, 3.2 * nrows), squeeze=False)
    pc = None
    for ax, df, i in zip(axes.flat, frames, indices):
        pc = snapshot_panel(ax, run, i, colour_by, vmax, frame=df)
    for ax in list(axes.flat)[len(frames):]:
        ax.axis("off")
    if colour_by != "material" and pc is not None:
        fig.colorbar(pc, ax=axes, shrink=0.8, label="contact force carried, sum of |f| (N)")
    fig.savefig(out, dpi=130)
    plt.close(fig)


def animation(run, out_stem, colour_by="material", fps=12):
    """The cut as mp4 when ffmpeg is there, GIF otherwise. Returns the file written."""
    from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter
    snaps = run.snapshots
    fig, ax = plt.subplots(figsize=(6, 4))

    def draw(k):
        ax.clear()
        row = snaps.iloc[k]
        draw_elements(ax, run.snapshot(row["index"]), colour_by)
        patch = _blade_patch(run, row["blade_x"]) if row["stage"] == "cutting" else None
        if patch is not None:
            ax.add_patch(patch)
        _frame(ax, run)
        ax.set_title(f"{run.meta.get('scene')}: t = {row['t']:.3f} s ({row['stage']})", fontsize=9)

    anim = FuncAnimation(fig, draw, frames=len(snaps))
    if shutil.which("ffmpeg"):
        path = Path(str(out_stem) + ".mp4")
        anim.save(path, writer=FFMpegWriter(fps=fps))
    else:
        path = Path(str(out_stem) + ".gif")
        anim.save(path, writer=PillowWriter(fps=fps))
    plt.close(fig)
    return path


def crack_map(run, out):
    """The block at the end of the run with its intact links drawn between the element centres: where
    the soil has cracked (its links broken in tension ahead of and beside the blade) the lines stop;
    elements left with no link are marked.  Returns the counts drawn."""
    from matplotlib.collections import LineCollection
    df, links = run.final, run.links
    xy = df[["x", "y"]].to_numpy(float)
    i, j = links["i"].to_numpy(int), links["j"].to_numpy(int)
    fig, ax = plt.subplots(figsize=(9, 4.6))
    ax.add_collection(PatchCollection([Circle((x, y), r) for x, y, r in zip(df["x"], df["y"], df["r"])],
                                      facecolors=["#b5d99c" if m == "root" else "#e8d3b0" for m in df["material"]],
                                      edgecolors="none"))
    ax.add_collection(LineCollection(np.stack([xy[i], xy[j]], axis=1), colors="k", linewidths=0.35))
    held = np.zeros(len(df), bool)
    held[i] = held[j] = True
    ax.plot(xy[~held, 0], xy[~held, 1], ".", color="tab:red", ms=2.5,
            label=f"no link left ({int((~held).sum())} elements)")
    _frame(ax, run)
    pad = 2.0 * float(df["r"].max())
    ax.set_xlim(min(ax.get_xlim()[0], xy[:, 0].min() - pad), max(ax.get_xlim()[1], xy[:, 0].max() + pad))
    cut = run.stage("cutting") or {}
    broken = cut.get("links_broken")
    ax.set_title(f"{run.meta.get('scene', '')}: intact links at the end ({len(links)})"
                 + (f"; {broken} broken in the cut" if broken is not None else ""), fontsize=9)
    ax.legend(loc="upper right", fontsize=8)
    fig.savefig(out, dpi=170)
    plt.close(fig)
    return {"links_drawn": int(len(i)), "elements_without_link": int((~held).sum())}


def clod_histogram(run, out):
    sizes, _ = analysis.clods(run.final, run.links)
    fig, ax = plt.subplots(figsize=(5, 3.5))
    if len(sizes) > 1:
        ax.hist(sizes[1:], bins=np.arange(0.5, max(sizes[1:]) + 1.5), color="#8c6d4f")
    ax.set_xlabel("clod size (elements), the main block left out")
    ax.set_ylabel("count")
    ax.set_title(f"{len(sizes)} linked groups, largest {sizes[0] if len(sizes) else 0} elements", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


def rotation_plot(runs, labels, out):
    """Rotation of the elements touching the blade, e.g. with and without rolling resistance."""
    fig, ax = plt.subplots(figsize=(5.5, 3.5))
    for run, lab in zip(runs, labels):
        r = analysis.blade_rotation(run)
        if not r:
            continue
        first = run.snapshot(run.snapshots[run.snapshots["stage"] == "cutting"]["index"].iloc[0])
        rot = np.abs(run.final["theta"].to_numpy() - first["theta"].to_numpy())[r["touched"]]
        ax.hist(np.degrees(rot), bins=30, alpha=0.5, label=f"{lab}: mean {np.degrees(rot.mean()):.0f} deg")
    ax.set_xlabel("|rotation| during the cut of elements that touched the blade (deg)")
    ax.set_ylabel("elements")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


def blade_sides(runs, labels, out, window=15):
    """The blade's bevel sides (blade.bevel) sketched at the tip, beside their draft curves."""
    from native_model.builders import blade_points
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(10, 4), gridspec_kw={"width_ratios": [1, 2.2]})
    for k, (run, lab) in enumerate(zip(runs, labels)):
        b = run.meta["blade"]
        pts = np.array(blade_points(k * 12e-3, 0.0, b["thickness"], b["tip_angle"], 0.04, b.get("bevel", "back")))
        ax0.add_patch(Polygon(pts * 1e3, closed=True, fc="#7a8896", ec="k", lw=0.8))
        ax0.annotate(lab, (k * 12 - 2.5, -4), ha="center", fontsize=8)
        cut = run.timeseries[run.timeseries["stage"] == "cutting"]
        disp = (cut["blade_x"] - cut["blade_x"].iloc[0]) * 1e3
        d = analysis.draft(run)
        ax1.plot(disp, analysis.smooth(-cut["blade_fx"].to_numpy(), window), lw=1.5,
                 label=f"{lab}: mean {d['mean_draft']:.3g} N")
    ax0.annotate("", xy=(20, 45), xytext=(4, 45), arrowprops={"arrowstyle": "->"})
    ax0.text(12, 46.5, "motion", ha="center", fontsize=8)
    ax0.set_xlim(-10, 32)
    ax0.set_ylim(-7, 50)
    ax0.set_aspect("equal")
    ax0.set_xlabel("x (mm)")
    ax0.set_ylabel("height above the tip (mm)")
    ax0.set_title("blade, side view (tip at the bottom)", fontsize=9)
    ax1.set_xlabel("blade displacement (mm)")
    ax1.set_ylabel(f"draft (N{per_depth(runs[0]) if runs else ''}), smoothed over {window} rows")
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=140)
    plt.close(fig)


def top_view(ax, run, along=0.6):
    """A 3D cut from above (x, y): each element at its place when the cut started, coloured by how far
    it has moved by the snapshot whose blade front is nearest ``along`` of the block's length (the
    soil the blade fails, ahead of it and to its sides: the crescent of a narrow tine), the blade's
    footprint then.  Returns the elements' collection, or None without two cutting snapshots."""
    snaps = run.snapshots
    cut = snaps[snaps["stage"] == "cutting"] if snaps is not None else None
    blk, blade = run.meta.get("block") or {}, run.meta.get("blade") or {}
    if cut is None or len(cut) < 2 or not blk or not blade:
        return None
    x0, L = blk["origin"][0], blk["size"][0]
    k = int(np.argmin(np.abs(cut["blade_x"].to_numpy() - (x0 + along * L))))
    a, b = run.snapshot(cut["index"].iloc[0]), run.snapshot(cut["index"].iloc[k])
    moved = np.sqrt((b["x"] - a["x"]) ** 2 + (b["y"] - a["y"]) ** 2 + (b["z"] - a["z"]) ** 2) * 1e3
    order = np.argsort(a["z"].to_numpy())                     # the top layer drawn last
    sc = ax.scatter(a["x"].to_numpy()[order], a["y"].to_numpy()[order], c=moved.to_numpy()[order],
                    s=4, cmap="magma_r", vmin=0.0, vmax=max(float(np.percentile(moved, 98)), 1e-9))
    front, (y0, y1) = float(cut["blade_x"].iloc[k]), blade["y"]
    ax.add_patch(Rectangle((front - blade["thickness"], y0), blade["thickness"], y1 - y0, facecolor="0.3",
                           edgecolor="k", lw=0.6))
    ax.set_aspect("equal")
    ax.set_xlabel("x (m), along the cut")
    ax.set_ylabel("y (m), across")
    ax.set_title(f"from above: displacement since the cut began, t = {cut['t'].iloc[k]:.3f} s", fontsize=9)
    return sc
