"""A slow, independent reference for the 3D lab cell: the linear static answer of a sphere packing
in a box of six frictionless platens, solved as a spring network (no time stepping, nothing of the
engine's).

Each touching pair is a normal spring k_n and a tangential spring k_s at the contact point, the
relative displacement of i's contact point against j's being u_i - u_j + (r_i theta_i + r_j
theta_j) x n (n from i to j; the engine's eqs. 6-8 in vector form, for small displacements); each
sphere touching a platen a normal spring k_p.  A pair or a platen contact that would pull (no
tension law) is dropped and the network solved again until the contacts it keeps all push.
"""
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl

PLATENS = {(2, 1): "bottom", (2, -1): "top", (0, 1): "left", (0, -1): "right", (1, 1): "front", (1, -1): "back"}


def _cross(n):
    return np.array([[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]])


def platen_forces(pos, r, kn, ks, kp, lo, hi, moves, tol=1e-9):
    """The force (N) each platen of the box [lo, hi] carries when the platens named in ``moves``
    ({name: m}) have moved inward by that much from touching the outer spheres, and the spheres'
    displacements and rotations (N, 6)."""
    n = len(r)
    i, j = np.triu_indices(n, 1)
    d = np.linalg.norm(pos[j] - pos[i], axis=1)
    touch = d <= (r[i] + r[j]) * (1.0 + tol)
    pi, pj = i[touch], j[touch]
    normals = (pos[pj] - pos[pi]) / d[touch][:, None]
    plat = [(s, ax, sign) for ax in range(3) for sign, bound in ((1, lo[ax]), (-1, hi[ax]))
            for s in np.flatnonzero(np.abs((pos[:, ax] - bound) * sign - r) <= tol * r)]
    keep, pkeep = np.ones(len(pi), bool), np.ones(len(plat), bool)
    for _ in range(50):
        rows, cols, vals, f = [], [], [], np.zeros(6 * n)
        for k in np.flatnonzero(keep):
            a, b, nv = pi[k], pj[k], normals[k]
            B = np.hstack([np.eye(3), -r[a] * _cross(nv), -np.eye(3), -r[b] * _cross(nv)])
            D = kn * np.outer(nv, nv) + ks * (np.eye(3) - np.outer(nv, nv))
            idx = np.concatenate([np.arange(6 * a, 6 * a + 6), np.arange(6 * b, 6 * b + 6)])
            rr, cc = np.meshgrid(idx, idx, indexing="ij")
            rows.append(rr.ravel())
            cols.append(cc.ravel())
            vals.append((B.T @ D @ B).ravel())
        for q in np.flatnonzero(pkeep):
            s, ax, sign = plat[q]
            rows.append(np.array([6 * s + ax]))
            cols.append(np.array([6 * s + ax]))
            vals.append(np.array([kp]))
            f[6 * s + ax] += kp * sign * moves.get(PLATENS[(ax, sign)], 0.0)
        K = sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(6 * n, 6 * n))
        U = spl.spsolve(K, f).reshape(n, 6)
        new = keep & (np.einsum("ij,ij->i", U[pi, :3] - U[pj, :3], normals) >= 0.0)
        pnew = pkeep & np.array([moves.get(PLATENS[(ax, sign)], 0.0) - sign * U[s, ax] >= 0.0 for s, ax, sign in plat])
        if np.array_equal(new, keep) and np.array_equal(pnew, pkeep):
            break
        keep, pkeep = new, pnew
    out = dict.fromkeys(PLATENS.values(), 0.0)
    for q in np.flatnonzero(pkeep):
        s, ax, sign = plat[q]
        out[PLATENS[(ax, sign)]] += kp * (moves.get(PLATENS[(ax, sign)], 0.0) - sign * U[s, ax])
    return out, U
