"""Columns of the contact-parameter table ``P[material_i, material_j, column]``.

Kernels read contact parameters from one float64 array indexed by these
module-level integer constants (Numba folds them at compile time).
"""
KN = 0       # normal spring k_n (N/m)
KS = 1       # tangential spring k_s (N/m)
ETA_N = 2    # normal dashpot eta_n (N s/m)
ETA_S = 3    # tangential dashpot eta_s (N s/m)
MU = 4       # Coulomb friction coefficient (-)
KT = 5       # tensile link spring k_t (N/m); 0 = no tension
ETA_T = 6    # tensile link dashpot eta_t (N s/m); inf = plain spring
CD = 7       # coefficient of distance c_d (-): link acts while D <= (1 + c_d)(r_i + r_j)
FT_MAX = 8   # ultimate tensile force (N); inf = cut by distance only
KR = 9       # rolling stiffness k_r (N m/rad); 0 = no rolling resistance
MU_R = 10    # rolling friction coefficient mu_r (-): the rolling moment is capped at mu_r r_eff f_n
FS_MAX = 11  # shear strength of a link (N); 0 = the link pulls only (the paper), > 0 = a bond
             # that also carries shear (YADE CohFrict), laws/bond.py
NPARAM = 12

NAMES = ("kn", "ks", "eta_n", "eta_s", "mu", "kt", "eta_t", "cd", "ft_max", "kr", "mu_r", "fs_max")
