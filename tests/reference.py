"""A slow, obvious reference of one time step, in plain Python.

O(N^2) pair search, the contact laws written out again from the paper, dicts
for contact history.  The Numba kernel must agree with it to round-off.
"""
import math


def seg_closest(p, a, b):
    ex, ey = b[0] - a[0], b[1] - a[1]
    ll = ex * ex + ey * ey
    s = 0.0 if ll == 0 else min(1.0, max(0.0, ((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / ll))
    return a[0] + s * ex, a[1] + s * ey


class Reference:
    """State as lists of floats; pair history keyed by (i, j) and (i, 'w', w)."""

    def __init__(self, sim):
        p = sim.particles
        self.pos = [list(map(float, r)) for r in p.pos]
        self.vel = [list(map(float, r)) for r in p.vel]
        self.om = [float(x) for x in p.omega]
        self.rad = [float(x) for x in p.radius]
        self.m = [float(x) for x in p.mass]
        self.I = [float(x) for x in p.inertia]
        self.mat = [int(x) for x in p.material]
        self.fixed = [bool(x) for x in p.fixed]
        self.P = sim.P.tolist()
        self.PW = sim.PW.tolist()
        self.wa = [list(map(float, r)) for r in sim.walls.a]
        self.wb = [list(map(float, r)) for r in sim.walls.b]
        self.wmat = [int(x) for x in sim.walls.material]
        self.wbody = [int(x) for x in sim.walls.body]
        self.dt = sim.dt
        self.g = [float(sim.scene.gravity[0]), float(sim.scene.gravity[1])]
        self.tension = sim.use_tension
        self.relink = sim.scene.relink
        self.es = {}        # tangential spring force
        self.ft = {}        # link force
        self.sep = {}       # separation of a link at the last step
        self.mr = {}        # rolling moment
        self.rolling = sim.use_rolling
        self.cap_dashpot = sim.scene.slider_limits == "spring_and_dashpot"
        self.contact_arm = sim.scene.arm == "contact_point"
        self.bonded = set()
        self.touching = set()
        self.broken = set()
        self.dissipated = 0.0
        self.n_broken = 0
        pr = sim.pairs                  # contact history the simulation already has (form_links)
        for k in range(pr.n[0]):
            key = (int(pr.i[k]), int(pr.j[k]))
            f = int(pr.flags[k])
            if f & 1:
                self.bonded.add(key)
            if f & 2:
                self.broken.add(key)
            if f & 4:
                self.touching.add(key)
            for store, arr in ((self.es, pr.es), (self.ft, pr.ft), (self.sep, pr.sep), (self.mr, pr.mr)):
                if arr[k] != 0.0:
                    store[key] = float(arr[k])
        self.n_sheared = 0  # bonds that broke in shear (a subset of n_broken)
        self.n_apart_shear = 0  # steps at which a bond carried shear while apart

    # the laws, written out again
    @staticmethod
    def normal(overlap, du, dt, kn, eta):
        spring = kn * overlap
        f = max(0.0, spring + eta * du / dt)
        return f, (f - spring) * du

    def tangential(self, e_old, du, dt, ks, eta, mu, fn):
        e = e_old + ks * du
        cap = mu * fn
        if abs(e) > cap:
            e_new = math.copysign(cap, e)
            return e_new, e_new, 0.5 * (e_old + e_new) * (du - (e_new - e_old) / ks)
        f = e + eta * du / dt
        if self.cap_dashpot:
            f = min(cap, max(-cap, f))
        return f, e, (f - e) * du

    @staticmethod
    def bond(e_old, du, dt, ks, eta, fs_max, mu, fn):
        """(f, e, dissipated) of an intact bond, None when it shears off."""
        e = e_old + ks * du
        if abs(e) > max(0.0, fs_max + mu * fn):
            return None
        f = e + eta * du / dt
        return f, e, (f - e) * du

    @staticmethod
    def maxwell(f_old, dsep, dt, kt, eta):
        if math.isinf(eta):
            return f_old + kt * dsep, 0.0
        tau = eta / kt
        a = math.exp(-dt / tau)
        v = dsep / dt
        f = f_old * a + eta * v * (1 - a)
        work = v * (f_old * tau * (1 - a) + eta * v * (dt - tau * (1 - a)))
        return f, work - (f * f - f_old * f_old) / (2 * kt)

    @staticmethod
    def slack_loss(f_old, dsep, dt, kt, eta):
        """The dashpot's loss in a step where the closing link's force reaches zero (then slack)."""
        if math.isinf(eta) or f_old <= 0:
            return 0.0
        tau, v = eta / kt, dsep / dt
        t0 = tau * math.log((f_old - eta * v) / (-eta * v))          # f(t0) = 0
        one_minus_a = 1 - math.exp(-t0 / tau)
        return v * (f_old * tau * one_minus_a + eta * v * (t0 - tau * one_minus_a)) + f_old ** 2 / (2 * kt)

    @staticmethod
    def rolling_law(m_old, dth, kr, mu_r, r_eff, fn):
        m = m_old + kr * dth
        cap = mu_r * r_eff * fn
        if abs(m) > cap:
            m_new = math.copysign(cap, m)
            return m_new, 0.5 * (m_old + m_new) * (dth - (m_new - m_old) / kr)
        return m, 0.0

    def step(self):
        n = len(self.rad)
        dt = self.dt
        F = [[0.0, 0.0] for _ in range(n)]
        T = [0.0] * n
        KN, KS, ETA_N, ETA_S, MU, KT, ETA_T, CD, FT_MAX, KR, MU_R, FS_MAX = range(12)
        for i in range(n):
            for j in range(i + 1, n):
                P = self.P[self.mat[i]][self.mat[j]]
                dx = self.pos[j][0] - self.pos[i][0]
                dy = self.pos[j][1] - self.pos[i][1]
                D = math.hypot(dx, dy)
                sr = self.rad[i] + self.rad[j]
                key = (i, j)
                if D >= sr and key not in self.bonded:
                    self._open(key, P[KS], P[KR])
                    continue
                nx, ny = (dx / D, dy / D) if D > 0.0 else (1.0, 0.0)
                h = 0.5 * (sr - D) if self.contact_arm else 0.0     # arm: r or r - overlap / 2
                ai, aj = max(self.rad[i] - h, 0.0), max(self.rad[j] - h, 0.0)
                dvx = self.vel[i][0] - self.vel[j][0]
                dvy = self.vel[i][1] - self.vel[j][1]
                du_n = (dvx * nx + dvy * ny) * dt
                if D < sr:
                    du_s = (-dvx * ny + dvy * nx + ai * self.om[i] + aj * self.om[j]) * dt
                    du_s = self._touch(key, du_s, du_n, sr - D)
                    fn, d1 = self.normal(sr - D, du_n, dt, P[KN], P[ETA_N])
                    bond = None
                    if key in self.bonded and P[FS_MAX] > 0:
                        bond = self.bond(self.es.get(key, 0.0), du_s, dt, P[KS], P[ETA_S], P[FS_MAX], P[MU], fn)
                        if bond is None:
                            self.n_sheared += 1
                            self._cut(key, 0.0, P[KT])
                    fs, e, d2 = bond or self.tangential(self.es.get(key, 0.0), du_s, dt, P[KS], P[ETA_S],
                                                        P[MU], fn)
                    self.es[key] = e
                    self.dissipated += d1 + d2
                    if self.tension and P[KT] > 0 and key not in self.broken:
                        self.bonded.add(key)
                    self.ft[key] = 0.0
                    self.sep[key] = 0.0
                    fx, fy = -fn * nx + fs * ny, -fn * ny - fs * nx
                    F[i][0] += fx; F[i][1] += fy
                    F[j][0] -= fx; F[j][1] -= fy
                    T[i] -= ai * fs
                    T[j] -= aj * fs
                    if self.rolling and P[KR] > 0:
                        mr, d4 = self.rolling_law(self.mr.get(key, 0.0), (self.om[i] - self.om[j]) * dt,
                                                  P[KR], P[MU_R], self.rad[i] * self.rad[j] / sr, fn)
                        self.mr[key] = mr
                        self.dissipated += d4
                        T[i] -= mr
                        T[j] += mr
                else:
                    shear = P[FS_MAX] > 0          # a bond keeps its tangential spring while apart
                    if not shear:
                        self._open(key, P[KS], P[KR])
                    sep = D - sr
                    f_old = self.ft.get(key, 0.0)
                    if sep > P[CD] * sr:
                        self._cut(key, f_old, P[KT])
                        self._open(key, P[KS], P[KR])
                        continue
                    dsep = sep - self.sep.get(key, 0.0)
                    f, d3 = self.maxwell(f_old, dsep, dt, P[KT], P[ETA_T])
                    if f < 0.0 and not shear:          # a link only pulls: slack, not pushing apart
                        d3 = self.slack_loss(f_old, dsep, dt, P[KT], P[ETA_T])
                        f = 0.0
                    if f > P[FT_MAX]:
                        self._cut(key, f_old, P[KT])
                        self._open(key, P[KS], P[KR])
                        continue
                    fs = 0.0
                    if shear:
                        du_s = (-dvx * ny + dvy * nx + ai * self.om[i] + aj * self.om[j]) * dt
                        bond = self.bond(self.es.get(key, 0.0), du_s, dt, P[KS], P[ETA_S], P[FS_MAX], P[MU], -f)
                        if bond is None:
                            self.n_sheared += 1
                            self._cut(key, f_old, P[KT])
                            self._open(key, P[KS], P[KR])
                            continue
                        fs, self.es[key], d4 = bond
                        self.touching.add(key)          # the bond's spring is engaged
                        self.n_apart_shear += fs != 0.0
                        self.dissipated += d4
                        T[i] -= ai * fs
                        T[j] -= aj * fs
                    self.sep[key] = sep
                    self.ft[key] = f
                    self.dissipated += d3
                    F[i][0] += f * nx + fs * ny; F[i][1] += f * ny - fs * nx
                    F[j][0] -= f * nx + fs * ny; F[j][1] -= f * ny - fs * nx
        for i in range(n):
            # one contact per body: the closest of its segments (ties: the first), which takes over
            # the spring of the sibling that held the contact (the kernel does this among the
            # segments within reach, which is where it matters)
            dist = []
            for w in range(len(self.wa)):
                qx, qy = seg_closest(self.pos[i], self.wa[w], self.wb[w])
                dist.append(math.hypot(qx - self.pos[i][0], qy - self.pos[i][1]))
            chosen = {}
            for w in range(len(self.wa)):
                b = self.wbody[w]
                if b not in chosen or dist[w] < dist[chosen[b]]:
                    chosen[b] = w
            for w in range(len(self.wa)):
                c = chosen[self.wbody[w]]
                if c != w and (i, "w", w) in self.touching and (i, "w", c) not in self.touching:
                    for store in (self.es, self.mr):
                        if (i, "w", w) in store:
                            store[(i, "w", c)] = store.pop((i, "w", w))
                    self.touching.discard((i, "w", w))
                    self.touching.add((i, "w", c))
            for w in range(len(self.wa)):
                key = (i, "w", w)
                if chosen[self.wbody[w]] != w:
                    continue
                qx, qy = seg_closest(self.pos[i], self.wa[w], self.wb[w])
                dx, dy = qx - self.pos[i][0], qy - self.pos[i][1]
                D = math.hypot(dx, dy)
                P = self.PW[self.mat[i]][self.wmat[w]]
                if D >= self.rad[i] or D == 0.0:
                    self._open(key, P[1], P[9])
                    continue
                nx, ny = (dx / D, dy / D) if D > 0.0 else (1.0, 0.0)
                dvx, dvy = self.vel[i]
                du_n = (dvx * nx + dvy * ny) * dt
                arm = self.rad[i] - 0.5 * (self.rad[i] - D) if self.contact_arm else self.rad[i]
                du_s = (-dvx * ny + dvy * nx + arm * self.om[i]) * dt
                du_s = self._touch(key, du_s, du_n, self.rad[i] - D)
                fn, d1 = self.normal(self.rad[i] - D, du_n, dt, P[KN], P[ETA_N])
                fs, e, d2 = self.tangential(self.es.get(key, 0.0), du_s, dt, P[KS], P[ETA_S], P[MU], fn)
                self.es[key] = e
                self.dissipated += d1 + d2
                F[i][0] += -fn * nx + fs * ny
                F[i][1] += -fn * ny - fs * nx
                T[i] -= arm * fs
                if self.rolling and P[9] > 0:
                    mr, d4 = self.rolling_law(self.mr.get(key, 0.0), self.om[i] * dt, P[9], P[10],
                                              self.rad[i], fn)
                    self.mr[key] = mr
                    self.dissipated += d4
                    T[i] -= mr
        for i in range(n):
            if not self.fixed[i]:
                self.vel[i][0] += dt * (F[i][0] / self.m[i] + self.g[0])
                self.vel[i][1] += dt * (F[i][1] / self.m[i] + self.g[1])
                self.om[i] += dt * T[i] / self.I[i]
            self.pos[i][0] += dt * self.vel[i][0]
            self.pos[i][1] += dt * self.vel[i][1]

    def _touch(self, key, du_s, du_n, overlap):
        if key not in self.touching:        # a new contact loads only its share of the step
            self.touching.add(key)
            if du_n > overlap:
                return du_s * overlap / du_n
        return du_s

    def _open(self, key, ks, kr):
        self.touching.discard(key)
        e = self.es.pop(key, 0.0)
        if e != 0.0:
            self.dissipated += 0.5 * e * e / ks
        m = self.mr.pop(key, 0.0)
        if m != 0.0:
            self.dissipated += 0.5 * m * m / kr

    def _cut(self, key, f_old, kt):
        self.dissipated += 0.5 * f_old * f_old / kt
        self.ft[key] = 0.0
        self.bonded.discard(key)
        if not self.relink:
            self.broken.add(key)
        self.n_broken += 1


def brute_force_pairs(pos, radius, reach, skin):
    out = set()
    n = len(radius)
    for i in range(n):
        for j in range(i + 1, n):
            lim = reach * (radius[i] + radius[j]) + skin
            if (pos[j][0] - pos[i][0]) ** 2 + (pos[j][1] - pos[i][1]) ** 2 < lim * lim:
                out.add((i, j))
    return out
