"""Platen-free material tests (issue 10): uniaxial compression or tension of a PERIODIC cell of bonded spheres.

No platens, no ends, no lateral surface: the strength of the material itself. The cylinder's fc' against
frictional platens includes platen confinement, against frictionless ones the crushing of the end layers;
the periodic cell has neither, so it tells which of the two is the end artifact.

    from yade_concrete import params as P, periodic
    p = P.resolve(test="compression", n=2000, grade="C25", plots=False, progress=False)
    t = periodic.PeriodicTest(p, mode="compression")   # builds O's periodic scene and bonds it
    res = periodic.run(t)                              # to the stop rule; res["fc_MPa"], res["E_GPa"], ...

Packing (``packing``): n spheres placed at random (SpherePack.makeCloud, periodic, seeded) at 0.45 of their size
in a cubic periodic cell, grown until jammed with the cylinders' protocol (specimen._grow_packing: 1 % per 20 steps,
0.2 % near jamming, damping 0.7, stop at a mean pressure of JAM_PRESSURE x the sphere modulus with unbalanced force
< 0.05, or when the growth stalls), then the cell and the positions are scaled so that no two spheres overlap and
the mean radius is exactly R. One difference: the spheres have GROWTH_FRICTION = 2 deg of friction during the
growth, because frictionless the wall-free cell packs denser (0.624) than the cylinders' core (0.606); 2 deg gives
the core's density and its bonds per sphere (measured, see GROWTH_FRICTION). Cached as .npz under
specimen.cache_dir() (periodic-<key>.npz). ``pack.randomPeriPack`` was not used: it fills the cell with as many
spheres as fit (n is not chosen) and compresses them with friction 0.1 rad to a 100 GPa stress on 30 GPa spheres;
the growth here is the cylinders', so the two packings differ by their boundaries only.

Material and bonds: exactly the cylinder's for law "concrete" (scene.LabTest): ConcreteMat(params.concrete_mat_kw),
Ip2_ConcreteMat_ConcreteMat_ConcretePhys(cohesiveThresholdIter=10) with the Weibull scatter, Law2 with the
law options (rolling, joint elements, confinement with a ConcreteConfinement engine), one bonding step at
dt = 1e-30 with Bo1.aabbEnlargeFactor = Ig2.interactionDetectionFactor = bond_range, then both reset to 1 and
velocities zeroed (``law_engines``, ``bond``). Bonds across the periodic boundary are interactions with
cellDist != 0; they are counted (``bond_counts``).

Loading: PeriTriaxController, axis z strain-controlled at the strain rate (velGrad_zz = -rate in compression,
+rate in tension, up to the strain limit), x and y stress-controlled to zero (dynCell: the cell's lateral
size is accelerated by the stress error over the cell mass, the sum of the particle masses, with its growDamping;
lateral strain rates up to 20 x the axial one),
NewtonIntegrator(damping), dt = dt_safety x scene.stable_fraction(bond_range) x PWaveTimeStep as the cylinders.
Stress: the controller's (Shop::getStress over the cell volume, every step); strain: 1 - F_zz (compression) or
F_zz - 1 (tension) of O.cell.trsf. fc' (ft_direct) = the peak; E = measure.chord_modulus (10-40 % of the peak);
stop when the stress falls below stop_fraction x peak after it, or at the strain limit (then no strength).
"""
import hashlib
import json
import math
import os
import tempfile
import time

import numpy as np

from . import measure, params as P
from .specimen import JAM_PRESSURE  # mean pressure / sphere modulus at which the growth stops, as for the cylinders

TESTS = ("compression_periodic", "tension_periodic")  # the study's test names (ratio.py), mode = the part before "_"
METHOD_VERSION = 2  # 2: the overlap removed is measured from the final positions (1 missed the last growth)
# degrees, friction of the spheres during the growth. Frictionless, the periodic cell (no walls) packs denser than the
# cylinder's core (0.606 at N 800, results/strength_ratio/core_density.json): 0.624 at N 400 seed 1 (0, 1, 2, 3, 5 deg:
# 0.624, 0.613, 0.606, 0.599, 0.586, measured with METHOD_VERSION 1), 0.622 at N 2000 seed 1 against 0.605 at 2 deg
# (the -grow0 runs of ratio.PERIODIC_PLAN); 2 deg matches the cylinders' core, and its bonds per sphere (14.5 against
# 14.6 in the N 2000 cylinders' core, results/strength_ratio/core_bonds.json).
GROWTH_FRICTION = 2.0
STRAIN_LIMIT = {"compression": 0.01, "tension": 0.002}
SERIES = ["step", "strain", "stress", "stress_x", "stress_y", "strain_x", "strain_y", "broken_tension", "broken_shear", "broken_total", "kinetic_energy"]

_current = None  # the PeriodicTest the PyRunner samples


def tick():
    if _current is not None:
        _current.sample()


# ---- packing ----------------------------------------------------------------------------------------------------

def cell_size(n, radius, phi=P.PHI_GUESS):
    """Edge of the cubic cell holding n spheres of radius `radius` at solid fraction phi (the start; the packing
    scales it to the jammed state)."""
    return (n * 4.0 / 3.0 * math.pi * radius**3 / phi) ** (1.0 / 3.0)


def packing_key(n, radius, seed, size_spread=0.0, friction=0.0):
    d = dict(kind="periodic", n=int(n), radius=float(radius), seed=int(seed), size_spread=float(size_spread), method=METHOD_VERSION,
             jam_pressure=JAM_PRESSURE)
    if friction:
        d["growth_friction"] = float(friction)
    return hashlib.sha1(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16], d


def packing(n, radius=2e-3, seed=1, size_spread=0.0, friction=GROWTH_FRICTION, verbose=False):
    """dict: x, y, z, r (arrays), cell (3,), solid_fraction, n, seconds, key, cached. Cached in specimen.cache_dir()."""
    from .specimen import cache_dir

    key, meta = packing_key(n, radius, seed, size_spread, friction)
    path = os.path.join(cache_dir(), f"periodic-{key}.npz")
    if os.path.isfile(path):
        with np.load(path) as f:
            out = {k: (f[k].item() if f[k].ndim == 0 else f[k]) for k in f.files}
        out.update(key=key, cached=True, path=path)
        return out
    t0 = time.time()
    pk = grow_packing(n, radius, seed, size_spread, friction, verbose)
    pk["seconds"] = time.time() - t0
    os.makedirs(cache_dir(), exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=cache_dir(), suffix=".npz.tmp")
    os.close(fd)
    with open(tmp, "wb") as f:
        np.savez(f, **pk)
    os.replace(tmp, path)
    pk.update(key=key, cached=False, path=path)
    return pk


def grow_packing(n, radius, seed, size_spread=0.0, friction=0.0, verbose=False):
    """Frictionless growth to jamming in a cubic periodic cell (see the module doc), in a scene of its own."""
    from yade import O, Vector3, utils
    from yade import pack as ypack
    import yade.wrapper as w

    s0 = 0.45  # start radius factor, as specimen._grow_packing
    L = cell_size(n, radius)
    rng = np.random.default_rng(seed)
    sp = ypack.SpherePack()
    sp.makeCloud(Vector3(0, 0, 0), Vector3(L, L, L), rMean=radius * s0, rRelFuzz=0.0, num=int(n), periodic=True, seed=int(seed) + 1)
    c = np.array([[s[0][0], s[0][1], s[0][2], s[1]] for s in sp])
    if len(c) != n:
        raise RuntimeError(f"periodic packing: makeCloud placed {len(c)} of {n} spheres")
    c[:, 3] = radius * s0 * ((1 + size_spread * rng.uniform(-1, 1, n)) if size_spread > 0 else 1.0)
    O.switchScene()
    try:
        O.resetThisScene()
        O.periodic = True
        O.cell.setBox(L, L, L)
        E = 1e8
        mat = O.materials.append(w.FrictMat(young=E, poisson=0.5, frictionAngle=math.radians(friction), density=2340))
        ids = [O.bodies.append(utils.sphere((x, y, z), r, material=mat)) for x, y, z, r in c]
        O.engines = [
            w.ForceResetter(),
            w.InsertionSortCollider([w.Bo1_Sphere_Aabb()], verletDist=0.05 * radius),
            w.InteractionLoop([w.Ig2_Sphere_Sphere_ScGeom()], [w.Ip2_FrictMat_FrictMat_FrictPhys()], [w.Law2_ScGeom_FrictPhys_CundallStrack()]),
            w.NewtonIntegrator(damping=0.7),
        ]
        O.dt = 0.8 * utils.PWaveTimeStep()
        hist, scale, stage = [], s0, 0
        while True:
            stage += 1
            O.run(20, True)
            pz = -float(np.trace(np.array(utils.getStress()))) / 3.0 / E
            hist.append(scale)
            if pz < JAM_PRESSURE:
                g = 1.01 if pz < 0.1 * JAM_PRESSURE else 1.002
                utils.growParticles(g)
                scale *= g
                O.dt = 0.8 * utils.PWaveTimeStep()
            elif utils.unbalancedForce() < 0.05:
                break
            if len(hist) > 100 and hist[-1] / hist[-101] < 1.003 and pz > 0.1 * JAM_PRESSURE:
                break
            if verbose and stage % 50 == 0:
                print(f"[periodic packing] stage {stage} scale {scale:.4f} p/E {pz:.2e}", flush=True)
            if stage > 20000:
                raise RuntimeError("periodic packing: growth did not jam in 400,000 steps")
        Lc = np.array([O.cell.size[k] for k in range(3)])
        X = np.mod(np.array([[O.bodies[i].state.pos[k] for k in range(3)] for i in ids]), Lc)  # wrapped into the cell [0, L)
        X = np.where(X >= Lc, X - Lc, X)
        r = np.array([O.bodies[i].shape.radius for i in ids])
    finally:
        O.switchScene()
    pen = max_overlap(X, r, Lc)  # from the final positions and radii (the last growth may follow the last step)
    X, Lc = X * (1.0 + pen), Lc * (1.0 + pen)  # spread the centres by (1 + pen): no overlap left; then scale to mean radius R
    k = radius / float(np.mean(r))
    X, Lc, r = X * k, Lc * k, r * k
    phi = float(np.sum(4.0 / 3.0 * math.pi * r**3) / np.prod(Lc))
    return dict(x=X[:, 0], y=X[:, 1], z=X[:, 2], r=r, cell=Lc, solid_fraction=phi, n=int(n), growth_stages=stage, overlap_removed=pen,
                growth_friction=float(friction))


def max_overlap(X, r, cell):
    """The largest (r1 + r2) / distance - 1 over all pairs, by minimum image in the periodic cell (0: none overlap)."""
    from scipy.spatial import cKDTree

    pairs = np.array(sorted(cKDTree(X, boxsize=np.asarray(cell, float)).query_pairs(2 * float(np.max(r))))).reshape(-1, 2)
    if not len(pairs):
        return 0.0
    d = X[pairs[:, 1]] - X[pairs[:, 0]]
    d -= np.asarray(cell) * np.round(d / np.asarray(cell))
    return max(0.0, float(np.max((r[pairs[:, 0]] + r[pairs[:, 1]]) / np.linalg.norm(d, axis=1))) - 1.0)


def bonds_per_sphere(X, r, bond_range=1.5, cell=None):
    """(n,) number of pairs within bond_range x (r1 + r2) of each sphere (the bonding rule of Ig2 with
    interactionDetectionFactor = bond_range), by minimum image in a periodic cell of edges `cell`."""
    from scipy.spatial import cKDTree

    X, r = np.asarray(X, float), np.asarray(r, float)
    tree = cKDTree(np.mod(X, cell) if cell is not None else X, boxsize=None if cell is None else np.asarray(cell, float))
    pairs = np.array(sorted(tree.query_pairs(2 * bond_range * float(np.max(r))))).reshape(-1, 2)
    if len(pairs):
        d = X[pairs[:, 1]] - X[pairs[:, 0]]
        if cell is not None:
            d -= np.asarray(cell) * np.round(d / np.asarray(cell))
        pairs = pairs[np.linalg.norm(d, axis=1) <= bond_range * (r[pairs[:, 0]] + r[pairs[:, 1]])]
    c = np.zeros(len(r), np.int64)
    np.add.at(c, pairs[:, 0], 1)
    np.add.at(c, pairs[:, 1], 1)
    return c


def cylinder_core_bonds(pk, bond_range=1.5, margin=3.0):
    """Bonds per sphere of a cylinder packing (specimen.get_packing dict, spheres): whole specimen, and core =
    the spheres whose centre is more than margin x R from every face (the part a periodic cell stands for)."""
    X = np.stack([pk["x"], pk["y"], pk["z"]], axis=1)
    r = np.asarray(pk["r"], float)
    c = bonds_per_sphere(X, r, bond_range)
    m = margin * float(np.mean(r))
    core = (np.hypot(X[:, 0], X[:, 1]) < float(pk["D"]) / 2 - m) & (X[:, 2] > m) & (X[:, 2] < float(pk["H"]) - m)
    return dict(whole=float(c.mean()), core=float(c[core].mean()), n_core=int(core.sum()), n=int(len(r)))


# ---- the scene --------------------------------------------------------------------------------------------------

def law_engines(p):
    """(material, ig2, ip2, law, confinement or None) for law "concrete", exactly as scene.LabTest makes them."""
    import yade.wrapper as w

    if p.law != "concrete":
        raise P.ParamError(f"the periodic test is for law 'concrete' only, got {p.law!r}")
    if p.clump:
        raise P.ParamError("the periodic test has no clumps (clump must be None)")
    from . import scene

    mat = w.ConcreteMat(**P.concrete_mat_kw(p), label="concrete")
    ig2, ip2, law, conf = scene.concrete_functors(p)
    return mat, ig2, ip2, law, conf


def bond(bo1, ig2, ids):
    """The one bonding step of scene.LabTest: dt ~ 0, every pair within bond_range becomes a bond; then the
    detection factors back to 1 and the velocities zeroed."""
    from yade import O

    O.dt = 1e-30
    O.step()
    bo1.aabbEnlargeFactor = 1.0
    ig2.interactionDetectionFactor = 1.0
    for i in ids:
        b = O.bodies[int(i)]
        b.state.vel = (0, 0, 0)
        b.state.angVel = (0, 0, 0)


def bond_counts(n_spheres):
    """dict: bonds (intact), cross_boundary (of them with cellDist != 0), bonds_per_sphere."""
    from yade import O
    import yade.wrapper as w

    nb = nx = 0
    for I in O.interactions:
        if I.isReal and isinstance(I.phys, w.ConcretePhys) and I.phys.bonded:
            nb += 1
            if tuple(I.cellDist) != (0, 0, 0):
                nx += 1
    return dict(bonds=nb, cross_boundary=nx, bonds_per_sphere=2.0 * nb / n_spheres)


class PeriodicTest:
    """Builds O's periodic scene for `mode` "compression" or "tension" of Params p (law concrete); `pk` a packing
    dict (``packing``) or None for p's own (n, radius, seed, size_spread)."""

    def __init__(self, p, mode="compression", pk=None, strain_limit=None, lateral_rate_factor=20.0):
        from yade import O, utils
        import yade.wrapper as w

        from . import abi
        from .scene import stable_fraction

        abi.check()
        if mode not in STRAIN_LIMIT:
            raise P.ParamError(f"periodic mode must be one of {sorted(STRAIN_LIMIT)}, got {mode!r}")
        if p.damping_frame != "absolute":
            raise P.ParamError(f"periodic cell: damping_frame ({P.cli_flag('damping_frame')}) {p.damping_frame!r} is not needed: in a periodic "
                               "cell NewtonIntegrator already damps the fluctuation about the cell's velocity gradient")
        self.p, self.mode = p, mode
        self.sign = 1.0 if mode == "compression" else -1.0  # reported stress and strain positive in the loading sense
        self.strain_limit = float(strain_limit or STRAIN_LIMIT[mode])
        self.pk = pk if pk is not None else packing(P.estimate_n(p), p.radius, p.seed, p.size_spread)
        pk = self.pk
        O.resetThisScene()
        O.periodic = True
        Lc = np.asarray(pk["cell"], float)
        O.cell.setBox(*Lc)
        mat, ig2, ip2, law, conf = law_engines(p)
        O.materials.append(mat)
        x, y, z, r = (np.asarray(pk[k], float) for k in ("x", "y", "z", "r"))
        self.ids = np.array([O.bodies.append(utils.sphere((x[i], y[i], z[i]), r[i], material=mat)) for i in range(len(r))])
        self.index = {int(b): k for k, b in enumerate(self.ids)}
        self.bo1 = w.Bo1_Sphere_Aabb(aabbEnlargeFactor=p.bond_range, label="bo1s")
        self.ig2, self.ip2, self.law, self.confinement = ig2, ip2, law, conf
        self.newton = w.NewtonIntegrator(damping=p.damping, label="newton")
        head = [w.ForceResetter(), w.InsertionSortCollider([self.bo1], verletDist=0.1 * p.radius)] + ([conf] if conf is not None else [])
        loop = w.InteractionLoop([ig2], [ip2], [law])
        O.engines = head + [loop, self.newton]
        bond(self.bo1, ig2, self.ids)
        self.bonds = bond_counts(len(self.ids))
        self.bond_kn = [I.phys.kn for I in O.interactions if I.isReal and I.phys.bonded] or [math.nan]  # at the start
        self.pairs = np.array([(I.id1, I.id2) for I in O.interactions if I.isReal and I.phys.bonded], dtype=np.int64).reshape(-1, 2)
        self.volume0 = float(np.prod(Lc))
        self.solid_fraction = float(np.sum(4.0 / 3.0 * math.pi * r**3) / self.volume0)
        O.dt = p.dt_safety * stable_fraction(p.bond_range) * utils.PWaveTimeStep()
        goal_z = math.log(1.0 - 1.05 * self.strain_limit) if mode == "compression" else math.log(1.0 + 1.05 * self.strain_limit)
        lat = lateral_rate_factor * p.strain_rate
        self.ctrl = w.PeriTriaxController(dynCell=True, stressMask=0b011, goal=(0, 0, goal_z), maxStrainRate=(lat, lat, p.strain_rate),
                                          maxUnbalanced=1e-30, label="ctrl")  # never "done": the sampler stops the run
        self.sampler = w.PyRunner(iterPeriod=p.sample_every, command="import yade_concrete.periodic as _p; _p.tick()", label="sampler")
        O.engines = head + [loop, self.ctrl, self.newton, self.sampler]
        self.iter0 = O.iter
        self.t_wall0 = time.time()
        self.series = {k: [] for k in SERIES}
        self.peak, self.i_peak, self.finished, self.stop_reason = 0.0, None, False, None
        global _current
        _current = self

    def strain(self):
        from yade import O

        F = O.cell.trsf
        return self.sign * (1.0 - F[2][2]), F[0][0] - 1.0, F[1][1] - 1.0

    def broken(self):
        return int(self.law.bondsBrokenTension), int(self.law.bondsBrokenShear)

    def sample(self):
        from yade import O, utils

        if self.finished:
            return
        s = self.ctrl.stress  # YADE's sign: tension positive
        ez, ex, ey = self.strain()
        bt, bs = self.broken()
        row = dict(step=O.iter, strain=ez, stress=-self.sign * s[2], stress_x=-s[0], stress_y=-s[1], strain_x=ex, strain_y=ey,
                   broken_tension=bt, broken_shear=bs, broken_total=bt + bs, kinetic_energy=utils.kineticEnergy())
        for k in SERIES:
            self.series[k].append(row[k])
        st = row["stress"]
        if st > self.peak:
            self.peak, self.i_peak = st, len(self.series["step"]) - 1
        if self.law.numericError:
            self.finish(f"numeric error: {self.law.numericError}")
        elif self.i_peak is not None and st < self.p.stop_fraction * self.peak and ez > self.series["strain"][self.i_peak]:
            self.finish(f"{measure.STOP_DROP} {self.p.stop_fraction} of the peak")
        elif ez >= self.strain_limit:
            self.finish(f"strain limit {self.strain_limit} reached")

    def finish(self, reason):
        from .scene import stop_after_step

        self.finished, self.stop_reason = True, reason
        self.wall_s = time.time() - self.t_wall0
        self.result = summary(self)
        stop_after_step()


def run(t, max_steps=400000):
    """Run a built PeriodicTest to its stop rule (blocking); returns its summary dict."""
    from yade import O

    while not t.finished and O.iter - t.iter0 < max_steps:
        O.run(min(20000, max_steps - (O.iter - t.iter0)), True)
    if not t.finished:
        t.finish(f"max_steps {max_steps} reached")
    return t.result


def summary(t):
    """The figures of a run (plain data), from its series: measure.peak and measure.chord_modulus as the cylinders."""
    from yade import O

    s = {k: np.asarray(v, float) for k, v in t.series.items()}
    i, val = measure.peak(s["stress"], s["stress"], s["stress"])  # one stress: always "agrees"
    key = "fc_MPa" if t.mode == "compression" else "ft_direct_MPa"
    out = {key: val / 1e6, "i_peak": i, "mode": t.mode}
    out["E_GPa"] = measure.chord_modulus(s["strain"], s["stress"], i) / 1e9
    out["eps_peak"] = float(s["strain"][i]) if i is not None else math.nan
    pre = slice(0, (i or 0) + 1)
    lat = np.maximum(np.abs(s["stress_x"][pre]), np.abs(s["stress_y"][pre]))
    out["lateral_stress_max_rel"] = float(np.max(lat) / val) if val > 0 else math.nan  # largest |lateral stress| / peak up to the peak
    if i is not None and i > 0 and s["strain"][i] > 0:  # Poisson ratio at 40 % of the peak (lateral / axial strain)
        k = int(np.argmin(np.abs(s["stress"][pre] - 0.4 * val)))
        lateral = 0.5 * (s["strain_x"][k] + s["strain_y"][k])  # lateral expansion in compression, contraction in tension
        out["poisson_40"] = float(t.sign * lateral / s["strain"][k]) if s["strain"][k] > 0 else math.nan
    bt, bs = t.broken()
    out.update(steps=int(O.iter - t.iter0), wall_s=getattr(t, "wall_s", time.time() - t.t_wall0), dt=O.dt, strain_rate=t.p.strain_rate,
               damping=t.p.damping, stop_reason=t.stop_reason, failed=measure.dropped(t.stop_reason),
               n_particles=int(len(t.ids)), cell_mm=[float(x) * 1e3 for x in t.pk["cell"]], solid_fraction=t.solid_fraction,
               porosity=1.0 - t.solid_fraction, bonds_initial=t.bonds["bonds"], bonds_cross_boundary=t.bonds["cross_boundary"],
               coordination=t.bonds["bonds_per_sphere"], bonds_broken=bt + bs, bonds_broken_tension=bt, bonds_broken_shear=bs,
               strain_limit=t.strain_limit, seed=t.p.seed, radius_mm=t.p.radius * 1e3, bond_range=t.p.bond_range,
               packing=dict(key=t.pk.get("key"), cached=bool(t.pk.get("cached")), seconds=float(t.pk.get("seconds", math.nan))))
    return out


def events_summary(t, res):
    """Which bonds broke, in which mode, in which orientation (the minimum-image bond vector of the packing),
    before the peak and up to the end; no position statistics (the periodic cell has no ends)."""
    ev = t.law.breakEvents()
    if not ev["iter"]:
        return {}
    it = np.array(ev["iter"])
    mode = np.array(ev["mode"])
    X = np.stack([t.pk["x"], t.pk["y"], t.pk["z"]], axis=1)
    Lc = np.asarray(t.pk["cell"], float)
    k1 = np.array([t.index[int(i)] for i in ev["id1"]])
    k2 = np.array([t.index[int(i)] for i in ev["id2"]])
    d = X[k2] - X[k1]
    d -= Lc * np.round(d / Lc)
    d /= np.linalg.norm(d, axis=1)[:, None]
    cosl = np.abs(d[:, 2])
    i_peak = res.get("i_peak")
    it_peak = t.series["step"][i_peak] if i_peak is not None else it.max()
    nb = max(len(t.pairs), 1)
    out = {}
    for name, sel in (("pre_peak", it <= it_peak), ("all", np.ones(len(it), bool))):
        m = int(sel.sum())
        out[name] = dict(n=m) if m == 0 else dict(n=m, frac_of_bonds=m / nb, frac_tension=float(np.mean(mode[sel] == 1)),
                                                    mean_cos_load=float(np.mean(cosl[sel])), frac_lateral=float(np.mean(cosl[sel] < 0.5)))
    return out


def curve(t, k=200):
    """The series thinned to ~k points (plain lists), as ratio._worker keeps them."""
    return {c: [float(x) for x in t.series[c][:: max(1, len(t.series[c]) // k)]] for c in ("strain", "stress", "stress_x", "broken_total")}


def study_worker(job, mat, loading):
    """One study run of ratio.run (called by ratio._worker in its fresh process): writes job["path"]."""
    from yade import O

    opts = dict(job["options"])
    growth_friction = float(opts.pop("growth_friction", GROWTH_FRICTION))  # a packing option of this test only (not a Params field)
    mode = job["test"].split("_")[0]
    p = P.resolve(test="compression", n=job["n"], seed=job["seed"], plots=False, progress=False, grade="C25", calibration=P.PROVISIONAL_NAME,
                  **dict(dict(opts, **loading), **mat))
    t0 = time.time()
    pk = packing(job["n"], p.radius, p.seed, p.size_spread, friction=growth_friction)
    pack_s = time.time() - t0
    t = PeriodicTest(p, mode=mode, pk=pk)
    build_s = time.time() - t0
    res = run(t)
    bond_kn = t.bond_kn
    res.update(test=job["test"], candidate=job["candidate"], options=job["options"], growth_friction=growth_friction, n_req=job["n"], material=mat, calibrated=False, build_s=build_s,
               packing_s=pack_s, platen_friction=None, platen_young=None, bond_kn_median=float(np.median(bond_kn)),
               threads=O.numThreads, yade_version=__import__("yade.config").config.version)
    res["events"] = events_summary(t, res)
    res["curve"] = curve(t)
    with open(job["path"] + ".tmp", "w") as f:
        json.dump(res, f, indent=1, default=float)
    os.replace(job["path"] + ".tmp", job["path"])
