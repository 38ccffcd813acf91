"""The units of the result layout's columns, written into every engine's meta.json ("units"), so that a
reader of timeseries.csv and final.csv (pandas, ParaView) need not guess.  The CSV headers stay as
they are (the layout is a contract).

In 2D a force, an energy or a mass is that of the slab of soil the mass model stands for,
``out_of_plane_depth`` m deep (meta.json; the disk thickness, 42 mm for Table 3's element, or the
element diameter for sphere mass).  Divide by it for a value per metre of blade width.  A 3D run's
are whole (out_of_plane_depth null).
"""

COLUMN_UNITS = {
    # timeseries.csv
    "t": "s", "kinetic_energy": "J", "elastic_energy": "J", "potential_energy": "J",
    "dissipated_energy": "J", "external_work": "J", "n_contacts": "1", "n_links": "1",
    "n_links_broken": "1", "max_overlap_ratio": "1", "stage": "", "blade_x": "m", "blade_y": "m",
    "blade_fx": "N", "blade_fy": "N",
    # final.csv
    "id": "", "material": "", "x": "m", "y": "m", "r": "m", "vx": "m/s", "vy": "m/s",
    "omega": "rad/s", "theta": "rad", "fixed": "1",
    # a 3D run's final.csv and wall forces
    "z": "m", "vz": "m/s", "wx": "rad/s", "wy": "rad/s", "wz": "rad/s", "blade_z": "m", "blade_fz": "N",
}
PER_DEPTH = ("kinetic_energy", "elastic_energy", "potential_energy", "dissipated_energy", "external_work",
             "blade_fx", "blade_fy")


def units_block(columns, depth):
    """meta.json's "units": each column's unit, and the out-of-plane depth (m) that the 2D forces
    and energies are per (None: a 3D run, or a scene without a mass thickness)."""
    return {"columns": {c: COLUMN_UNITS.get(c, "") for c in columns}, "out_of_plane_depth": depth,
            "per_depth": [c for c in columns if c in PER_DEPTH] if depth else []}

FINAL_COLUMNS = ("id", "material", "x", "y", "r", "vx", "vy", "omega", "theta", "fixed")
# a 3D run's final.csv (x along the cut, y across, z up; the spin vector, no orientation)
FINAL_COLUMNS_3D = ("id", "material", "x", "y", "z", "r", "vx", "vy", "vz", "wx", "wy", "wz", "fixed")


def out_of_plane_depth(mass_model, thickness, radii):
    """The depth (m) a 2D run's forces are per: the disk thickness, or the mean element diameter
    for sphere mass (the slab one layer of spheres makes); soil_lab/cell.py: depth is the same rule on a
    scene's arrays."""
    if mass_model == "disk" and thickness:
        return float(thickness)
    radii = list(radii)
    return 2.0 * sum(radii) / len(radii) if radii else None
