"""Specimen packings: a cylinder D x aspect*D, axis z, centred on the axis, z from 0 to H.

Compression uses H = 2D; splitting uses a slice of length L = aspect*D (default 0.5D), also axis z, loaded
along y by two platens on opposite generatrices (the cylinder "on its side").

Method (measured faster and denser than randomDensePack + inCylinder, see the report): N spheres are placed
at random (SpherePack.makeCloud, seeded) at a third of their size inside a container of the exact shape
(two flat end walls, a 64-facet lateral cylinder, and for splitting two flat walls that flatten the loaded
generatrices over a strip of width D/10), then grown frictionless until jammed (a small wall pressure),
then the whole packing is scaled so that the mean radius is exactly R and no two spheres overlap. The end
faces (compression) and loading strips (splitting) are therefore flat: a rigid platen meets a full layer,
not the 1-2 highest spheres of a cut surface (MEASURED.md: rough cut ends crush).

Packings are cached as .npz under ${XDG_CACHE_HOME:-~/.cache}/yade-concrete/packings, keyed by a hash of every
parameter that shapes them (and the method version); the same key gives the same file, bit for bit.
"""
import hashlib
import json
import math
import os
import tempfile
import time

import numpy as np

METHOD_VERSION = 4
N_SEGMENTS = 64
STRIP = 0.1  # width of the flattened loading strip of a splitting specimen, / D
DT_FACTOR = 0.8
# Params.dense_packing: a slower growth (0.2 % per 20 steps, 0.02 % near jamming) with less damping lets the
# frictionless spheres rearrange towards random close packing (Lubachevsky-Stillinger-like) instead of jamming early
DENSE = dict(grow=1.002, near_jam=0.1, damping=0.3, stall=1.0005)
JAM_PRESSURE = 2e-4  # wall pressure / sphere modulus at which growth stops (~5e-4 R mean overlap)


def cache_dir():
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "yade-concrete", "packings")


def packing_key(p):
    from . import params as P

    d = dict(test=p.test, n=P.estimate_n(p) if p.n is None else p.n, D=P.nominal_diameter(p), radius=p.radius, aspect=p.aspect,
             size_spread=p.size_spread, seed=p.seed, method=METHOD_VERSION)
    if getattr(p, "clump", None):
        d.update(clump=p.clump, clump_overlap=p.clump_overlap)
    if getattr(p, "dense_packing", False):
        d.update(dense_packing=True)
    s = json.dumps(d, sort_keys=True)
    return hashlib.sha1(s.encode()).hexdigest()[:16], d


def get_packing(p, verbose=True):
    """dict: x, y, z, r (numpy arrays), D, H, test, strip_half_width, porosity, n, key, cached (bool), seconds."""
    key, meta = packing_key(p)
    path = os.path.join(cache_dir(), f"{p.test}-{key}.npz")
    if os.path.isfile(path):
        with np.load(path) as f:
            pk = {k: f[k] for k in f.files}
        out = {k: (v.item() if v.ndim == 0 else v) for k, v in pk.items()}
        out.update(key=key, cached=True, path=path)
        return out
    # grown in a single-threaded child process: with OpenMP (-j2) the force summation order varies from run to
    # run and the growth (a chaotic dynamics) ends in a different packing; one thread makes it reproducible
    import subprocess

    from . import boot

    os.makedirs(cache_dir(), exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=cache_dir(), suffix=".npz.tmp")
    os.close(fd)
    env = dict(os.environ, OMP_NUM_THREADS="1")
    env.pop("YADE_BATCH", None)
    code = boot.child_code("import json; from yade_concrete import specimen; specimen._worker(json.loads(sys.argv[1]), sys.argv[2], %r)"
                           % bool(verbose))
    try:
        r = subprocess.run(["/usr/bin/python3", "-c", code, json.dumps(p.as_dict()), tmp], env=env, stdout=None if verbose else subprocess.DEVNULL,
                           stderr=subprocess.PIPE, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"packing failed (exit {r.returncode}): {r.stderr[-2000:]}")
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    with np.load(path) as f:
        out = {k: (f[k].item() if f[k].ndim == 0 else f[k]) for k in f.files}
    out.update(key=key, cached=False, path=path)
    return out


def _worker(pdict, tmp, verbose):
    from . import params as P

    p = P.Params(**pdict)
    _, meta = packing_key(p)
    t0 = time.time()
    pk = _grow_packing(p, meta, verbose)
    pk["seconds"] = time.time() - t0
    with open(tmp, "wb") as f:
        np.savez(f, **pk)


# ---- particle shape: clumps (Params.clump) ---------------------------------------------------------------------
# A clump replaces a sphere of radius R by n_m rigidly joined, overlapping spheres of one member radius r_m, their
# centres on a regular simplex of edge d = 2 r_m (1 - overlap) (dimer: a segment, trimer: a triangle, tetra: a
# tetrahedron), centred on the sphere's centre; r_m is chosen so that the union of the members has the volume of
# the sphere (same mass at the same density). Orientations are random (uniform rotations, seeded).

def clump_template(name, overlap):
    """(offsets (n_m, 3) in units of the member radius, centred; union volume of the members for a unit member radius)."""
    d = 2.0 * (1.0 - overlap)
    if name == "dimer":
        c = np.array([[-0.5, 0, 0], [0.5, 0, 0]]) * d
    elif name == "trimer":
        c = np.array([[1, 0, 0], [-0.5, math.sqrt(3) / 2, 0], [-0.5, -math.sqrt(3) / 2, 0]]) * d / math.sqrt(3)
    elif name == "tetra":
        c = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], float) * d / (2 * math.sqrt(2))
    else:
        from . import params as P

        raise P.ParamError(f"clump (--clump) must be one of {', '.join(P.CLUMP_TEMPLATES)}, got {name!r}")
    return c, union_volume(c, 1.0)


_UNION = {}


def union_volume(centres, r, grid=160):
    """Volume of the union of equal spheres (radius r) at centres: exact for one or two spheres (lens formula),
    else a midpoint-grid integral (grid^3 cells over the bounding box; relative error ~1e-4)."""
    c = np.asarray(centres, float)
    key = (c.round(12).tobytes(), float(r), grid)
    if key in _UNION:
        return _UNION[key]
    v1 = 4.0 / 3.0 * math.pi * r ** 3
    if len(c) == 1:
        v = v1
    elif len(c) == 2:
        dd = float(np.linalg.norm(c[1] - c[0]))
        lens = math.pi * (2 * r - dd) ** 2 * (dd * dd + 4 * dd * r) / (12 * dd) if dd < 2 * r else 0.0
        v = 2 * v1 - lens if dd > 0 else v1
    else:
        lo, hi = c.min(axis=0) - r, c.max(axis=0) + r
        h = (hi - lo) / grid
        ax = [lo[k] + h[k] * (np.arange(grid) + 0.5) for k in range(3)]
        X, Y = np.meshgrid(ax[0], ax[1], indexing="ij")
        inside = 0
        for z in ax[2]:  # one slice at a time (memory)
            m = np.zeros(X.shape, bool)
            for cc in c:
                m |= (X - cc[0]) ** 2 + (Y - cc[1]) ** 2 + (z - cc[2]) ** 2 <= r * r
            inside += int(m.sum())
        v = inside * float(np.prod(h))
    _UNION[key] = v
    return v


def clump_member_radius(name, overlap, R):
    """Member radius of a clump with the volume of a sphere of radius R."""
    _, vu = clump_template(name, overlap)
    return R * (4.0 / 3.0 * math.pi / vu) ** (1.0 / 3.0)


def random_rotations(rng, n):
    """n uniform random rotation matrices (from uniform unit quaternions, Shoemake), seeded by rng."""
    u1, u2, u3 = rng.uniform(size=(3, n))
    q = np.stack([np.sqrt(1 - u1) * np.sin(2 * np.pi * u2), np.sqrt(1 - u1) * np.cos(2 * np.pi * u2),
                  np.sqrt(u1) * np.sin(2 * np.pi * u3), np.sqrt(u1) * np.cos(2 * np.pi * u3)], axis=1)
    x, y, z, w = q.T
    return np.stack([np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
                     np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
                     np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], axis=1)


def clump_members(centres, radii, name, overlap, rng):
    """Members of the clumps that replace spheres (centres (n, 3), radii (n,)): (positions (n n_m, 3), radii, clump index)."""
    off, vu = clump_template(name, overlap)
    k = (4.0 / 3.0 * math.pi / vu) ** (1.0 / 3.0)  # r_m / R
    rot = random_rotations(rng, len(radii))
    rm = np.asarray(radii, float) * k
    pos = centres[:, None, :] + np.einsum("nij,mj->nmi", rot, off) * rm[:, None, None]
    nm = len(off)
    return pos.reshape(-1, 3), np.repeat(rm, nm), np.repeat(np.arange(len(radii)), nm)


def append_clumps(pos, rad, cl, material, color, density_volume=None):
    """Clumps into O.bodies from member arrays; clump mass = density x (sum of the replaced spheres' volumes per
    clump, density_volume[j]), inertia scaled by the same factor from YADE's member sum. Returns (member ids in
    row order, clump ids)."""
    from yade import O, utils

    mids = np.empty(len(rad), dtype=np.int64)
    cids = []
    for j in range(int(cl.max()) + 1):
        rows = np.nonzero(cl == j)[0]
        cid, ids = O.bodies.appendClumped([utils.sphere(tuple(pos[i]), float(rad[i]), material=material, color=color) for i in rows],
                                          discretization=0)
        mids[rows] = ids
        cids.append(cid)
        if density_volume is not None:
            st = O.bodies[cid].state
            m = material.density * float(density_volume[j])
            f = m / st.mass
            st.mass = m
            st.inertia = st.inertia * f
    return mids, np.array(cids, dtype=np.int64)


def core_solid_fraction(pk, margin=3.0, grid=60):
    """Solid fraction of the specimen's core: the cylinder more than margin x (mean radius) from every face, sampled on
    a regular grid (grid^3 points over its bounding box; a point is solid when inside any sphere, or clump member)."""
    from scipy.spatial import cKDTree

    X = np.stack([pk["x"], pk["y"], pk["z"]], axis=1)
    r = np.asarray(pk["r"], float)
    m = margin * float(np.mean(pk.get("r_particle", r)))
    a, H = 0.5 * float(pk["D"]) - m, float(pk["H"])
    if pk.get("strip_half_width"):
        a = min(a, math.sqrt((0.5 * pk["D"]) ** 2 - pk["strip_half_width"] ** 2) - m)  # inside the two flats too
    g = (np.arange(grid) + 0.5) / grid
    P = np.stack(np.meshgrid(-a + 2 * a * g, -a + 2 * a * g, m + (H - 2 * m) * g, indexing="ij"), -1).reshape(-1, 3)
    P = P[np.hypot(P[:, 0], P[:, 1]) < a]
    tree = cKDTree(X)
    rmax = float(r.max())
    inside = np.zeros(len(P), bool)
    for k, nb in enumerate(tree.query_ball_point(P, rmax)):
        if nb:
            inside[k] = bool(np.any(np.sum((X[nb] - P[k]) ** 2, axis=1) <= r[nb] ** 2))
    return float(inside.mean())


def sweep_order(xyz):
    """(axis, order) of Params.body_order's sweep: the axis along which the spheres' centres spread furthest (the first
    of equal ones) and the stable permutation of the rows that sorts them along it. The scene numbers its bodies in that
    order and has the collider sweep that axis: the slab of bodies that consecutive new contacts touch is then the
    specimen's smallest cross-section, and lies together in memory."""
    X = np.asarray(xyz, float)
    if X.ndim != 2 or X.shape[1] != 3 or len(X) == 0:
        raise ValueError(f"sweep_order: xyz must be (n, 3) with n >= 1, got shape {X.shape}")
    if not np.all(np.isfinite(X)):
        raise ValueError("sweep_order: a centre is not finite (NaN or inf)")
    axis = int(np.argmax(X.max(axis=0) - X.min(axis=0)))
    return axis, np.argsort(X[:, axis], kind="stable")


def order_free(n, threads):
    """Whether a run of n spheres on `threads` OpenMP threads may sum its forces in another order than the packing's
    layout gives: from params.SWEEP_ORDER_MIN_N spheres on (above every size with kept runs), or on two threads or more
    (whose force sums' order changes from run to run anyway). Below that, a run repeats bit for bit."""
    from . import params as P

    if threads < 1:
        raise ValueError(f"order_free: threads must be at least 1, got {threads}")
    return n >= P.SWEEP_ORDER_MIN_N or threads >= 2


def body_order(p, n, threads=1):
    """Params.body_order resolved for a specimen of n spheres run on `threads` OpenMP threads: 'sweep' or 'packing'
    (auto: sweep where order_free, never for clumps)."""
    if p.body_order == "auto":
        return "sweep" if order_free(n, threads) and getattr(p, "clump", None) is None else "packing"
    return p.body_order


def reordered(pk, order):
    """A copy of packing dict pk with its per-sphere arrays (those of the packing's length) in `order`."""
    n = len(pk["r"])
    return {k: (v[order] if isinstance(v, np.ndarray) and v.ndim >= 1 and len(v) == n else v) for k, v in pk.items()}


def solid_volume(r):
    return float(np.sum(4.0 / 3.0 * np.pi * np.asarray(r) ** 3))


def specimen_volume(pk):
    """Volume of the specimen shape (cylinder minus the two flattened segments for splitting)."""
    D, H = pk["D"], pk["H"]
    a = D / 2
    area = math.pi * a * a
    h = pk.get("strip_half_width", 0.0)
    if h:
        d = math.sqrt(a * a - h * h)  # distance of the flat from the axis
        seg = a * a * math.acos(d / a) - d * math.sqrt(a * a - d * d)
        area -= 2 * seg
    return area * H


def _grow_packing(p, meta, verbose):
    from yade import O, Vector3, utils, geom
    from yade import pack as ypack
    import yade.wrapper as w

    n, D0, R = meta["n"], meta["D"], p.radius
    H0 = p.aspect * D0
    a0 = D0 / 2
    s0 = 0.45  # start radius factor: phi ~ 0.6 * 0.45^3 ~ 0.055, makeCloud places these easily
    # random cloud in the bounding box, keep those inside the cylinder, then exactly n of them (seeded)
    rng = np.random.default_rng(p.seed)
    want = int(n * 4 / math.pi * 1.15) + 20
    clump = getattr(p, "clump", None)
    ext = 1.0  # bounding radius of a particle / its equivalent-sphere radius (clumps reach beyond the sphere)
    if clump:
        off, vu = clump_template(clump, p.clump_overlap)
        k = (4.0 / 3.0 * math.pi / vu) ** (1.0 / 3.0)
        ext = k * (1.0 + float(np.max(np.linalg.norm(off, axis=1))))
    sp = ypack.SpherePack()
    sp.makeCloud(Vector3(-a0, -a0, 0), Vector3(a0, a0, H0), rMean=R * s0 * ext, rRelFuzz=p.size_spread, num=want, seed=p.seed + 1)
    c = np.array([[s[0][0], s[0][1], s[0][2], s[1]] for s in sp])
    inside = (np.hypot(c[:, 0], c[:, 1]) + c[:, 3] <= a0 * math.cos(math.pi / N_SEGMENTS))
    c = c[inside]
    if len(c) < n:
        raise RuntimeError(f"packing: the random cloud placed only {len(c)} < {n} spheres (raise want)")
    c = c[np.sort(rng.choice(len(c), n, replace=False))]
    if p.size_spread > 0:
        # radii uniform in R(1 +- spread), seeded (makeCloud's fuzz is uniform too; redraw for exactness)
        c[:, 3] = R * s0 * (1 + p.size_spread * rng.uniform(-1, 1, n))
    else:
        c[:, 3] = R * s0
    strip_h = STRIP * D0 / 2 if p.test == "brazilian" else 0.0
    dense = bool(getattr(p, "dense_packing", False))
    O.switchScene()
    try:
        O.resetThisScene()
        E = 1e8
        mat = O.materials.append(w.FrictMat(young=E, poisson=0.5, frictionAngle=0, density=2340))
        if clump:  # each sphere of the cloud becomes a clump of the same volume, random orientation (seeded)
            mpos, mrad, cl = clump_members(c[:, :3], c[:, 3], clump, p.clump_overlap, np.random.default_rng([p.seed, 1729]))
            ids = [int(i) for i in append_clumps(mpos, mrad, cl, mat, (0.5, 0.5, 0.5))[0]]
        else:
            ids = [O.bodies.append(utils.sphere((x, y, z), r, material=mat, color=(0.5, 0.5, 0.5))) for x, y, z, r in c]
        idset = set(ids)
        walls = [O.bodies.append(utils.wall(0, axis=2, material=mat)), O.bodies.append(utils.wall(H0, axis=2, material=mat))]
        area_z = math.pi * a0 * a0
        if strip_h:
            d = math.sqrt(a0 * a0 - strip_h * strip_h)
            walls += [O.bodies.append(utils.wall(-d, axis=1, material=mat)), O.bodies.append(utils.wall(d, axis=1, material=mat))]
        lat = O.bodies.append(geom.facetCylinder((0, 0, H0 / 2), a0 / math.cos(math.pi / N_SEGMENTS), H0, segmentsNumber=N_SEGMENTS,
                                                 wallMask=4, material=mat, color=(0.3, 0.3, 0.3)))
        O.engines = [
            w.ForceResetter(),
            w.InsertionSortCollider([w.Bo1_Sphere_Aabb(), w.Bo1_Wall_Aabb(), w.Bo1_Facet_Aabb()], verletDist=0.05 * R),
            w.InteractionLoop([w.Ig2_Sphere_Sphere_ScGeom(), w.Ig2_Wall_Sphere_ScGeom(), w.Ig2_Facet_Sphere_ScGeom()],
                              [w.Ip2_FrictMat_FrictMat_FrictPhys()], [w.Law2_ScGeom_FrictPhys_CundallStrack()]),
            w.NewtonIntegrator(damping=0.7 if not dense else DENSE["damping"]),
        ]
        O.dt = DT_FACTOR * utils.PWaveTimeStep()
        scale = s0
        t0 = time.time()
        grow = 1.01 if not dense else DENSE["grow"]
        hist = []
        stage = 0
        while True:
            stage += 1
            O.run(20, True)
            fz = 0.5 * (abs(O.forces.f(walls[0])[2]) + abs(O.forces.f(walls[1])[2]))
            pz = fz / area_z / E
            hist.append(scale)
            if pz < JAM_PRESSURE:
                # far from jamming: grow fast; close to it: slowly (the pressure responds within ~20 steps)
                g = grow if pz < 0.1 * JAM_PRESSURE else 1.0 + (grow - 1) * (0.2 if not dense else DENSE["near_jam"])
                utils.growParticles(g)
                scale *= g
                O.dt = DT_FACTOR * utils.PWaveTimeStep()
            elif utils.unbalancedForce() < 0.05:
                break
            # stalled: frictionless spheres creep towards jamming slowly; < 0.3 % growth in 100 stages is done
            if len(hist) > 100 and hist[-1] / hist[-101] < (1.003 if not dense else DENSE["stall"]) and pz > 0.1 * JAM_PRESSURE:
                break
            if os.environ.get('YC_DEBUG') and stage % 25 == 0:
                print(stage, O.iter, scale, pz, utils.unbalancedForce(), time.time() - t0)
            if stage > 20000:
                raise RuntimeError("packing: growth did not jam in 400,000 steps")
        x = np.array([[O.bodies[i].state.pos[k] for k in range(3)] + [O.bodies[i].shape.radius] for i in ids])
        # overlaps to remove: the largest sphere-sphere / sphere-wall penetration, relative to the radii
        # overlaps to remove: the largest (r1 + r2) / distance over the touching pairs, from the positions
        pen = 0.0
        for I in O.interactions:
            if I.isReal and I.id1 in idset and I.id2 in idset:
                b1, b2 = O.bodies[I.id1], O.bodies[I.id2]
                d = (b1.state.pos - b2.state.pos).norm()
                pen = max(pen, (b1.shape.radius + b2.shape.radius) / d - 1.0)
        steps = O.iter
    finally:
        O.resetThisScene()
        O.switchScene()
    # scale positions by f, radii to the nominal size: radius exactly R on average, no overlap left
    r_nom = x[:, 3] / scale
    f = (1.0 / scale) * (1 + max(pen, 0.0)) * (1 + 1e-9)
    xyz = x[:, :3] * f
    if clump:  # clump centres move with the specimen (x f), members keep their clump's shape (offsets x 1/scale)
        cen = np.zeros((n, 3))
        np.add.at(cen, cl, x[:, :3])
        cen /= np.bincount(cl, minlength=n)[:, None]
        xyz = cen[cl] * f + (x[:, :3] - cen[cl]) / scale
    D, H = D0 * f, H0 * f
    if verbose:
        print(f"[yade-concrete] packing {p.test} n={n}: grown in {steps} steps, {time.time() - t0:.1f} s, D={D*1e3:.2f} mm H={H*1e3:.2f} mm")
    pk = dict(x=xyz[:, 0], y=xyz[:, 1], z=xyz[:, 2], r=r_nom, D=D, H=H, test=p.test, strip_half_width=strip_h * f, n=n,
              steps=steps, max_overlap_removed=pen)
    if clump:  # member rows; r_particle: the equivalent-sphere radius of each clump (its volume)
        pk.update(clump=cl, r_particle=c[:, 3] / s0, clump_template=clump, clump_overlap=float(p.clump_overlap))
        pk["porosity"] = 1 - solid_volume(pk["r_particle"]) / specimen_volume(pk)
    else:
        pk["porosity"] = 1 - solid_volume(r_nom) / specimen_volume(pk)
    return pk
