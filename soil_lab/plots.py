"""The lab's figures: stress-strain curves, Mohr circles with the Mohr-Coulomb line, the tension
pull and the interface test (matplotlib, written as PNG)."""
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from . import fit  # noqa: E402


def _finish(fig, axes, path, legend=None):
    """Grid, legend (on the ``legend`` axes), layout, PNG."""
    for ax in axes:
        ax.grid(alpha=0.3)
    if legend is not None:
        legend.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _colours(values):
    vals = sorted(set(values))
    cmap = plt.get_cmap("viridis")
    return {v: cmap(k / max(1, len(vals) - 1) * 0.85) for k, v in enumerate(vals)}


def biaxial_curves(curves, lab, path):
    df = pd.DataFrame(curves)
    col = _colours(df["pressure"])
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for (test, p, rate), g in df.groupby(["test", "pressure", "rate"]):
        style = "-" if rate == lab["plan"]["rate"] else ":"
        a.plot(100 * g["axial_strain"], g["q"] / 1e3, style, color=col[p], lw=1)
        b.plot(100 * g["axial_strain"], 100 * g["volumetric_strain"], style, color=col[p], lw=1)
    for p, c in col.items():
        a.plot([], [], color=c, label=f"sigma3 = {p:.4g} Pa")
    a.plot([], [], ":", color="grey", label="second rate")
    a.set(xlabel="axial strain (%)", ylabel="deviator q = sigma1 - sigma3 (kPa)",
          title="triaxial compression" if lab.get("dimensions") == 3 else "biaxial compression")
    b.set(xlabel="axial strain (%)", ylabel="volumetric strain (%, compression +)", title="volume change")
    units = "whole stresses in Pa (3D)" if lab.get("dimensions") == 3 else f"stresses in Pa of {lab['depth_m']:g} m depth"
    fig.suptitle(f"{lab['material']} of {lab['scene']}: {units}", fontsize=9)
    _finish(fig, (a, b), path, a)


def mohr_circles(lab, path):
    tests = [t for t in lab["tests"]["biaxial"] if t["rate"] == lab["plan"]["rate"]]
    col = _colours([t["pressure"] for t in tests])
    fig, ax = plt.subplots(figsize=(7, 4))
    th = np.linspace(0, math.pi, 100)
    top = 0.0
    for t in tests:
        c, r = 0.5 * (t["sigma1_peak"] + t["sigma3_peak"]), 0.5 * (t["sigma1_peak"] - t["sigma3_peak"])
        ax.plot((c + r * np.cos(th)) / 1e3, r * np.sin(th) / 1e3, color=col[t["pressure"]], lw=1)
        top = max(top, t["sigma1_peak"])
    phi, coh = lab["friction_angle_deg"], lab["cohesion_pa"]
    title = "peak Mohr circles"
    if math.isfinite(phi["value"]):
        ts = lab.get("tensile_strength_pa", {}).get("value", 0.0)
        apex = coh["value"] / max(1e-9, math.tan(math.radians(phi["value"])))
        s = np.linspace(-max(0.0, min(ts, apex)), top, 50)
        ax.plot(s / 1e3, (coh["value"] + s * math.tan(math.radians(phi["value"]))) / 1e3, "k--",
                label=f"Mohr-Coulomb: phi = {fit.shown(phi, '.1f', 'deg')}, c = {fit.shown(coh, '.0f', 'Pa')}")
    else:                                           # no line through the peaks: the circles alone
        title += " (no Mohr-Coulomb line: the peaks fall with the confining stress)"
    ax.set(xlabel="normal stress (kPa)", ylabel="shear stress (kPa)", title=title)
    ax.set_aspect("equal", adjustable="datalim")
    _finish(fig, (ax,), path, ax)


def tension_curves(curves, lab, path):
    df = pd.DataFrame(curves)
    fig, ax = plt.subplots(figsize=(6, 4))
    for test, g in df.groupby("test"):
        ax.plot(100 * g["strain"], g["stress"] / 1e3, lw=1, label=f"seed {g['seed'].iloc[0]}")
    ts = lab["tensile_strength_pa"]
    ax.axhline(ts["value"] / 1e3, color="k", ls="--", lw=0.8, label=f"mean peak {ts['value']:.0f} Pa")
    ax.set(xlabel="nominal strain (%)", ylabel="tensile stress (kPa)", title="direct tension")
    _finish(fig, (ax,), path, ax)


def interface_curves(curves, lab, path):
    df = pd.DataFrame(curves)
    col = _colours(df["pressure"])
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for (test, p), g in df.groupby(["test", "pressure"]):
        a.plot(1e3 * g["slip"], g["ratio"], color=col[p], lw=1)
    tests = lab["tests"]["interface"]
    b.plot([t["sigma_n"] for t in tests], [t["tau"] for t in tests], "o", color="C0")
    d, ca = lab["wall_friction_angle_deg"], lab["wall_adhesion_pa"]
    s = np.linspace(0, max(t["sigma_n"] for t in tests), 20)
    b.plot(s, ca["value"] + s * math.tan(math.radians(d["value"])), "k--",
           label=f"delta = {fit.shown(d, '.1f', 'deg')}, c_a = {ca['value']:.0f} Pa")
    a.set(xlabel="slip (mm)", ylabel="tau / sigma_n", title="soil on the tool's material")
    b.set(xlabel="sigma_n (Pa)", ylabel="tau (Pa)", title="steady sliding")
    _finish(fig, (a, b), path, b)


def all_figures(lab, curves, out):
    made = []
    if curves["biaxial"]:
        biaxial_curves(curves["biaxial"], lab, out / "biaxial.png")
        mohr_circles(lab, out / "mohr.png")
        made += ["biaxial.png", "mohr.png"]
    if curves["tension"]:
        tension_curves(curves["tension"], lab, out / "tension.png")
        made.append("tension.png")
    if curves["interface"]:
        interface_curves(curves["interface"], lab, out / "interface.png")
        made.append("interface.png")
    return made


def calibration_path(rec, path):
    """The calibration's runs in the (c, phi) plane (a material without links: phi against mu), with
    their 95 % intervals, and the target."""
    fig, ax = plt.subplots(figsize=(6, 4.5))
    h = rec["history"]
    if rec["knobs"] == ["mu"]:
        for k, r in enumerate(h):
            p = r["phi_c0"]
            ax.errorbar(r["mu"], p["value"], yerr=[[p["value"] - p["ci95"][0]], [p["ci95"][1] - p["value"]]],
                        fmt="o", color=f"C{k % 10}", capsize=3, label=f"{k + 1}: mu {r['mu']:.3g}")
        ax.axhline(rec["target"]["friction_angle_deg"], color="k", ls="--", lw=0.8, label="target")
        ax.set(xscale="log", xlabel="element friction mu", ylabel="friction angle phi, line through 0 (deg)",
               title=f"calibration: {rec['status']} after {rec['lab_runs']} lab runs")
        _finish(fig, (ax,), path, ax)
        return
    for k, r in enumerate(h):
        fk = r.get("friction_knob", "mu")
        c, p = r["c"], r["phi"]
        ax.errorbar(c["value"], p["value"], xerr=[[c["value"] - c["ci95"][0]], [c["ci95"][1] - c["value"]]],
                    yerr=[[p["value"] - p["ci95"][0]], [p["ci95"][1] - p["value"]]], fmt="o", color=f"C{k % 10}",
                    capsize=3, label=f"{k + 1}: kt {r['kt']:.3g}, {fk} {r[fk]:.3g}"
                    + (f", springs x {r['stiffness_scale']:.3g}" if r.get("stiffness_scale", 1.0) != 1.0 else ""))
    ax.plot([r["c"]["value"] for r in h], [r["phi"]["value"] for r in h], "-", color="0.7", zorder=0)
    t = rec["target"]
    ax.plot(t["cohesion_pa"], t["friction_angle_deg"], "k*", ms=14, label="target")
    tol = rec.get("tolerance")
    if tol:                                   # the box the point estimates have to land in
        dc, dp = tol["cohesion_fraction"] * t["cohesion_pa"], tol["friction_angle_deg"]
        ax.add_patch(plt.Rectangle((t["cohesion_pa"] - dc, t["friction_angle_deg"] - dp), 2 * dc, 2 * dp,
                                   fill=False, ls=":", color="k", label="tolerance"))
    ax.set(xlabel="cohesion c (Pa)", ylabel="friction angle phi (deg)",
           title=f"calibration: {rec['status']} after {rec['lab_runs']} lab runs")
    _finish(fig, (ax,), path, ax)
