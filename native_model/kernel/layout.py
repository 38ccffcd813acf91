"""The kernel's array layout: the indices of its small arrays (acc, meas, settings, ctrl) and
its status codes.  The particle, wall and contact-list arrays are ``state.py``'s; the material
parameter table's columns are ``params.py``'s.  Plain constants: Numba freezes them into the
compiled code (the JIT cache is keyed on this file, ``jit.py``).
"""
# acc: accumulated over the run (PENDING_WORK: the work of a kick whose drift is pending)
DISS, WORK, NBROKEN, PENDING_WORK = 0, 1, 2, 3
# meas: measured at the first step of an advance call (ADVANCE), snapshots of acc included
KE, EL, PE, NCONTACT, NLINK, MAXOVERLAP, M_DISS, M_WORK, M_NBROKEN = 0, 1, 2, 3, 4, 5, 6, 7, 8
NMEAS = 9
# settings
# S_TENSION: links act; S_FORM: a new contact of tension-capable elements forms a link
# S_DAMP: Cundall's local damping factor (YADE's NewtonIntegrator damping), 0 = off
# S_CAP_DASHPOT: 1 = the slider limits spring + dashpot (the paper's series slider), 0 = the
#   spring only, the dashpot adds on top (YADE ViscEl, LIGGGHTS tangential history)
# S_CONTACT_ARM: 1 = moment arms to the contact point, r - overlap/2; 0 = the radii (the paper)
(S_DT, S_GX, S_GY, S_SKIN, S_REACH, S_TENSION, S_RELINK, S_ROLLING, S_FORM, S_DAMP,
 S_CAP_DASHPOT, S_CONTACT_ARM) = range(12)
NSETTINGS = 12
# ctrl
C_REBUILD, C_NREBUILDS, C_NEEDED, C_PENDING_DRIFT = 0, 1, 2, 3
# status codes returned by the step loop (loop.ADVANCE)
OK, PAIR_OVERFLOW, WALL_OVERFLOW, BROKEN_OVERFLOW, NONFINITE = 0, 1, 2, 3, 4

__all__ = [
    "DISS", "WORK", "NBROKEN", "PENDING_WORK", "KE", "EL", "PE", "NCONTACT", "NLINK",
    "MAXOVERLAP", "M_DISS", "M_WORK", "M_NBROKEN", "NMEAS", "S_DT", "S_GX", "S_GY", "S_SKIN",
    "S_REACH", "S_TENSION", "S_RELINK", "S_ROLLING", "S_FORM", "S_DAMP", "S_CAP_DASHPOT",
    "S_CONTACT_ARM", "NSETTINGS", "C_REBUILD", "C_NREBUILDS", "C_NEEDED", "C_PENDING_DRIFT",
    "OK", "PAIR_OVERFLOW", "WALL_OVERFLOW", "BROKEN_OVERFLOW", "NONFINITE"
]
