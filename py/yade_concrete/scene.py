"""The two lab tests as YADE scenes: engines per law, only what the law needs.

    import yade_concrete
    t = yade_concrete.compression(grade='C25', n=2000)   # builds O's scene (and bonds it), returns the LabTest
    O.run()                                              # runs until the stop rule; the run folder is written then
    from yade import plot; plot.plot()                   # the live stress-strain curve

Engines: ForceResetter, InsertionSortCollider(Bo1_Sphere_Aabb, Bo1_Wall_Aabb), InteractionLoop with
  concrete:  Ig2_Sphere_Sphere_ScGeom, Ip2_ConcreteMat_ConcreteMat_ConcretePhys, Law2_ScGeom_ConcretePhys_Concrete
  cohfrict:  Ig2_Sphere_Sphere_ScGeom6D, Ip2_CohFrictMat_CohFrictMat_CohFrictPhys, Law2_ScGeom6D_CohFrictPhys_CohesionMoment
  cpm:       Ig2_Sphere_Sphere_ScGeom, Ip2_CpmMat_CpmMat_CpmPhys, Law2_ScGeom_CpmPhys_Cpm
  plus, for every law, the platens: Ig2_Wall_Sphere_ScGeom, Ip2_FrictMat_FrictMat_FrictPhys, Law2_ScGeom_FrictPhys_CundallStrack;
a fixed time step dt = dt_safety * stable_fraction(bond_range) * PWaveTimeStep (long bonds need a smaller step:
the stable step measured from the real bond stiffnesses is 0.64 PWaveTimeStep up to range 1.5, 0.32 at 2.0, 0.20
at 2.5, MEASURED.md; GlobalStiffnessTimeStepper was tried and proposed 1.8 PWaveTimeStep on these bonded
packings, which blew up within 20 steps), NewtonIntegrator(damping=alpha) (with damping_frame "affine": damping 0, and
ConcreteAffineDamping(damping=alpha) right before it; "running": ConcreteRunningDamping; newton_engines), one PyRunner every
sample_every steps (sampling, stop rule, progress), a VTKRecorder only when asked.

Bonding: the scene builder makes one step with Bo1_Sphere_Aabb.aabbEnlargeFactor = Ig2.interactionDetectionFactor
= bond_range and a vanishing time step (so that no law moves anything while bonds are made), then resets both
factors to 1 and zeroes velocities. CohFrictMat bonds are then made stress-free (CohFrictPhys.unp = the
penetration at bonding) and given their strengths (their materials hold a huge cohesion during that step so
that the gap-prestress of the step does not break them).
"""
import math
import os
import sys
import time

import numpy as np

from . import loading, measure, params as P, specimen

_current = None  # the LabTest the PyRunner samples


def tick():
    if _current is not None:
        _current.sample()


def newton_engines(p, transit):
    """The integrator and the engines that go right before it: Cundall's damping (eq. 9) of the absolute velocity
    (NewtonIntegrator.damping, YADE's own) or, with damping_frame "affine", of its fluctuation about the specimen's
    best-fit affine velocity field (ConcreteAffineDamping), with "running" about each body's running-mean velocity over
    p.damping_transits x transit seconds (ConcreteRunningDamping; NewtonIntegrator.damping 0 with either). The
    integrator is p.integrator's: ConcreteNewtonIntegrator (which then applies the affine damping in its own pass) or
    YADE's NewtonIntegrator (auto: ours with the affine damping, else YADE's). transit: the specimen's wave transit
    time (loading.transit_time). Returns (newton, [engines])."""
    from yade import wrapper as w

    kind = p.integrator if p.integrator != "auto" else "concrete" if p.damping_frame == "affine" else "yade"

    def integrator(damping, affine=None):
        if kind == "yade":
            return w.NewtonIntegrator(damping=damping, label="newton")
        return w.ConcreteNewtonIntegrator(damping=damping, label="newton", **({} if affine is None else {"affineDamping": affine}))

    if p.damping_frame == "affine":
        d = w.ConcreteAffineDamping(damping=p.damping, label="affineDamping")
        return integrator(0.0, d), [d]
    if p.damping_frame == "running":
        return integrator(0.0), [w.ConcreteRunningDamping(damping=p.damping, timeScale=p.damping_transits * transit, label="runningDamping")]
    return integrator(p.damping), []


def concrete_functors(p):
    """(Ig2, Ip2, Law2, ConcreteConfinement or None) of law "concrete" with p's optional sub-models
    (params.LAW_OPTIONS, all off by default), bonding within p.bond_range at the first step."""
    import yade.wrapper as w

    ig2 = w.Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=p.bond_range, label="ig2ss")
    ip2 = w.Ip2_ConcreteMat_ConcreteMat_ConcretePhys(cohesiveThresholdIter=10, label="ip2")
    law = w.Law2_ScGeom_ConcretePhys_Concrete(recordEvents=True, label="law")
    conf = None
    if p.weibull_modulus > 0:
        ip2.weibullModulus, ip2.weibullSeed = float(p.weibull_modulus), int(p.seed)
    if p.rolling_friction > 0:
        law.rollingFriction, law.rollingStiffness = float(p.rolling_friction), float(p.rolling_stiffness)
    if p.joint_elements > 0:
        law.jointElements, law.jointRadius = int(p.joint_elements), float(p.joint_radius)
    if p.confinement_factor > 0:
        conf = w.ConcreteConfinement(signedStress=bool(p.confinement_signed), allContacts=bool(p.confinement_all_contacts),
                                     perContact=bool(p.confinement_per_contact), label="confinement")
        law.confinement, law.confinementFactor = conf, float(p.confinement_factor)
        if p.confinement_cap is not None:
            law.confinementCap = float(p.confinement_cap)
    return ig2, ip2, law, conf


CAP_STRENGTH = 1e6  # Params.end_cap: a capped bond's limits x this (finite: no inf in the law's arithmetic)


class LabTest:
    def __init__(self, p, out=None, verbose=True):
        from yade import O, utils
        import yade.wrapper as w
        from . import abi

        abi.check()
        self.p, self.verbose = p, verbose
        pk = specimen.get_packing(p, verbose=verbose)
        self.body_order, self.sort_axis = specimen.body_order(p, len(pk["r"]), self.order_threads()), 0  # the collider's initial sweep: YADE's default axis
        if self.body_order == "sweep":  # ids along the longest axis, swept by the collider (Params.body_order)
            self.sort_axis, order = specimen.sweep_order(np.stack([pk["x"], pk["y"], pk["z"]], axis=1))
            pk = specimen.reordered(pk, order)
        self.pk = pk
        O.resetThisScene()
        O.periodic = False
        self.axis = 2 if p.test == "compression" else 1
        D, H = float(pk["D"]), float(pk["H"])
        self.D, self.H = D, H
        if p.law == "concrete":
            mat = w.ConcreteMat(**P.concrete_mat_kw(p), label="concrete")
        elif p.law == "cohfrict":
            kw = P.cohfrict_mat_kw(p)
            kw.update(normalCohesion=1e30, shearCohesion=1e30)  # during the bonding step only (see module doc)
            mat = w.CohFrictMat(**kw, label="concrete")
        else:
            mat = w.CpmMat(**P.cpm_mat_kw(p), label="concrete")
        O.materials.append(mat)
        pmat = O.materials.append(w.FrictMat(**P.platen_mat_kw(p), label="platen"))
        x, y, z, r = (np.asarray(pk[k], float) for k in ("x", "y", "z", "r"))
        grey = (0.7, 0.7, 0.7)
        self.clump_ids = None
        if "clump" in pk:  # particle shape (Params.clump): the packing's rows are clump members; members of one clump never interact
            self.ids, self.clump_ids = specimen.append_clumps(np.stack([x, y, z], axis=1), r, np.asarray(pk["clump"]), mat, grey,
                                                              4.0 / 3.0 * math.pi * np.asarray(pk["r_particle"], float) ** 3)
        else:
            self.ids = np.array([O.bodies.append(utils.sphere((x[i], y[i], z[i]), r[i], material=mat, color=grey)) for i in range(len(r))])
        c = z if self.axis == 2 else y
        lo, hi = float(np.min(c - r)), float(np.max(c + r))
        self.L0 = hi - lo  # initial loaded length between the platens
        self.platens = [O.bodies.append(utils.wall(lo, axis=self.axis, sense=1, material=pmat, color=(0.2, 0.2, 0.8))),
                        O.bodies.append(utils.wall(hi, axis=self.axis, sense=-1, material=pmat, color=(0.2, 0.2, 0.8)))]
        # gauge bands (second strain estimate): spheres with centre in 0.2-0.3 and 0.7-0.8 of the loaded length
        rel = (c - lo) / self.L0
        self.band1 = self.ids[(rel > 0.2) & (rel < 0.3)]
        self.band2 = self.ids[(rel > 0.7) & (rel < 0.8)]
        self.area = math.pi * D * D / 4
        self.volume = specimen.specimen_volume(pk)
        # engines
        rb = p.bond_range
        if p.law == "cohfrict":
            ig2 = w.Ig2_Sphere_Sphere_ScGeom6D(interactionDetectionFactor=rb, label="ig2ss")
            ip2 = w.Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=True, setCohesionOnNewContacts=False, label="ip2")
            law = w.Law2_ScGeom6D_CohFrictPhys_CohesionMoment(label="law")
        elif p.law == "cpm":
            ig2 = w.Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=rb, label="ig2ss")
            ip2 = w.Ip2_CpmMat_CpmMat_CpmPhys(cohesiveThresholdIter=10, label="ip2")
            law = w.Law2_ScGeom_CpmPhys_Cpm(label="law")
        else:
            ig2, ip2, law, conf = concrete_functors(p)
            if conf is not None:
                self.confinement = conf
        self.bo1 = w.Bo1_Sphere_Aabb(aabbEnlargeFactor=rb, label="bo1s")
        self.ig2, self.ip2, self.law = ig2, ip2, law
        self.transit = loading.transit_time(self.L0, p.young, p.density, float(pk["porosity"]))
        self.newton, damper = newton_engines(p, self.transit)
        flush = [w.ConcreteForceFlush(law=law, label="forceFlush")] if p.law == "concrete" else []  # per-thread force sums
        O.engines = [
            w.ForceResetter(),
            w.InsertionSortCollider([self.bo1, w.Bo1_Wall_Aabb()], verletDist=0.1 * p.radius, sortAxis=self.sort_axis),
        ] + ([self.confinement] if getattr(self, "confinement", None) is not None else []) + [
            w.InteractionLoop([ig2, w.Ig2_Wall_Sphere_ScGeom()], [ip2, w.Ip2_FrictMat_FrictMat_FrictPhys()],
                              [law, w.Law2_ScGeom_FrictPhys_CundallStrack()]),
        ] + flush + damper + [
            self.newton,
            w.PyRunner(iterPeriod=p.sample_every, command="import yade_concrete.scene as _s; _s.tick()", label="sampler"),
        ]
        # bonding step: no motion (dt ~ 0), every pair within bond_range becomes an interaction (a bond)
        O.dt = 1e-30
        O.step()
        self.bo1.aabbEnlargeFactor = 1.0
        ig2.interactionDetectionFactor = 1.0
        for i in self.ids if self.clump_ids is None else np.concatenate([self.ids, self.clump_ids]):
            b = O.bodies[int(i)]
            b.state.vel = (0, 0, 0)
            b.state.angVel = (0, 0, 0)
        self.potential_pairs = self.resolve_potential_pairs(p, len(self.ids))
        if self.potential_pairs == "drop":
            drop_potential_pairs()
        if p.law == "cohfrict":
            mat.normalCohesion, mat.shearCohesion = p.tensile_strength, p.cohesion
            for I in O.interactions:
                ph = I.phys
                if isinstance(ph, w.CohFrictPhys) and not ph.cohesionBroken:
                    rmin = min(O.bodies[I.id1].shape.radius, O.bodies[I.id2].shape.radius)
                    ph.unp = I.geom.penetrationDepth
                    ph.normalAdhesion = p.tensile_strength * rmin * rmin
                    ph.shearAdhesion = p.cohesion * rmin * rmin
        self.capped = self._cap_ends(p.end_cap * p.radius) if p.end_cap > 0 else 0
        self.pairs = self.bonded_pairs()
        n = len(self.ids)
        self.index = {int(b): k for k, b in enumerate(self.ids)}
        self.bonds0 = self._counts(self.pairs)
        self.pair_set = set(map(tuple, self.pairs.tolist()))
        l2, kn = self._bond_l2_kn()
        self.bond_l2, self.bond_kn = l2, kn
        self.coordination = 2.0 * len(self.pairs) / n
        O.dt = p.dt_safety * stable_fraction(p.bond_range) * utils.PWaveTimeStep()
        # platens move at the set speed (displacement control), towards each other; a fast start (loading.py) runs
        # them p.fast_start times faster until damage begins, then ramps them down to p.strain_rate
        self.onset_bonds = loading.onset_count(len(self.pairs), p.fast_start_until)
        # where bond strengths scatter, a stress ends it instead (None: damage does)
        self.onset_stress = loading.onset_stress(p.weibull_modulus, p.fast_start_load, loading.anticipated_strength(P.LAB[p.grade], p.test))
        cap_note = loading.limit_fast_start(p, self.transit)  # ParamError for an asked-for one, before anything runs
        if cap_note and verbose:
            print(f"[yade-concrete] {cap_note}", flush=True)
        self.ramp_steps = int(round(p.fast_start_ramp * self.transit / O.dt))
        self.onset_step = self.onset_strain = None  # where the fast start ended (damage began); None while it runs
        self.set_rate(loading.fast_start_rate(p.strain_rate, p.fast_start, None, self.ramp_steps))
        self.iter0 = O.iter
        self.t_wall0 = time.time()
        self.t_print = self.t_wall0
        self.series = {k: [] for k in SERIES_COLUMNS}
        self.i_peak, self.peak = None, 0.0
        self.finished, self.stop_reason = False, None
        self.gauge0 = self._gauge_length()
        self.out = None
        from . import output

        if out is not None:
            self.out = output.RunFolder(out, self)
        if p.vtk and self.out is None:
            raise P.ParamError("vtk (--vtk) needs an output folder (--out)")
        try:
            from yade import plot

            plot.reset()
            plot.plots = {"strain": ("stress_MPa",)}
        except Exception:  # no plot module (headless without matplotlib): the series still records
            pass
        global _current
        _current = self
        if p.vtk:
            os.makedirs(os.path.join(self.out.path, "vtk"), exist_ok=True)
            rec = ["spheres", "velocity", "intr"] + (["cpm"] if p.law == "cpm" else [])
            # multiblock: one snap-<iter>.vtm per snapshot (its blocks in snap-<iter>/). YADE 2023.02a's separate-file
            # mode writes the interactions and then tests an uninitialised MPI rank (VTKRecorder.cpp, "if (rank == 0)"
            # without parallelMode): when the heap held a 0 there it also wrote a parallel .pvtp with a garbage number
            # of pieces, which crashed yade (SIGSEGV in vtkXMLWriter) or took all memory (two runs OOM-killed at 14
            # and 24 GB, session 9). The multiblock path tests the rank only in parallelMode.
            O.engines = O.engines + [w.VTKRecorder(iterPeriod=p.vtk, fileName=os.path.join(self.out.path, "vtk", "snap-"), recorders=rec,
                                                   multiblock=True, label="vtk")]

    def order_threads(self):
        """The thread count Params.body_order's auto goes by (specimen.body_order): the scene's OpenMP threads."""
        from yade import O

        return O.numThreads

    def resolve_potential_pairs(self, p, n):
        """Params.potential_pairs for this scene: 'keep' or 'drop' (auto: drop where specimen.order_free)."""
        if p.potential_pairs == "auto":
            return "drop" if specimen.order_free(n, self.order_threads()) else "keep"
        return p.potential_pairs

    def set_rate(self, rate):
        """Move the platens towards each other at `rate` (1/s) of the initial loaded length. The sampler's period
        follows (sample_period): samples stay sample_every steps of the test's own rate apart in strain."""
        from yade import O

        self.rate = rate
        for e in O.engines:
            if getattr(e, "label", "") == "sampler":
                e.iterPeriod = loading.sample_period(self.p.sample_every, self.p.strain_rate, rate)
        v = 0.5 * rate * self.L0
        vel = [0, 0, 0]
        vel[self.axis] = v
        O.bodies[self.platens[0]].state.vel = tuple(vel)
        vel[self.axis] = -v
        O.bodies[self.platens[1]].state.vel = tuple(vel)

    def damaged_bonds(self, broken):
        """Initial bonds damaged so far, for the end of a fast start: the broken ones; for CpmMat, whose damage
        grows gradually, every bond with omega > 0."""
        if self.p.law != "cpm":
            return broken
        from yade import O

        ps = self.pair_set
        return sum(1 for I in O.interactions if I.isReal and (I.id1, I.id2) in ps and I.phys.omega > 0)

    def fast_start_end(self):
        """What ends this run's fast start, in words: 'damage begins' or 'the stress reaches X MPa'."""
        return "damage begins" if self.onset_stress is None else f"the stress reaches {self.onset_stress / 1e6:.3g} MPa"

    def _fast_start(self, row):
        """The platens' rate after this sample (loading.fast_start_rate); records where the fast start ended: where
        damage began, or where the stress reached onset_stress."""
        from yade import O

        p = self.p
        if self.onset_step is None and (row["stress"] >= self.onset_stress if self.onset_stress is not None
                                        else self.damaged_bonds(row["broken_total"]) >= self.onset_bonds):
            self.onset_step, self.onset_strain = O.iter, row["strain"]
        # the rate of the coming sample period: the ramp's value at its end
        since = None if self.onset_step is None else O.iter - self.onset_step + loading.sample_period(p.sample_every, p.strain_rate, self.rate)
        r = loading.fast_start_rate(p.strain_rate, p.fast_start, since, self.ramp_steps)
        if r != self.rate:
            self.set_rate(r)

    # ---- bonds ------------------------------------------------------------------------------------------------
    def _cap_ends(self, h):
        """Capped ends (Params.end_cap): the bonds between two spheres whose centres lie within h of a platen face
        get limits CAP_STRENGTH times their own, i.e. they never break. The cap is the specimen's own material, so
        elastically it restrains nothing (unlike a rough rigid platen); it keeps the loose layer of spheres grown
        against the flat end from failing first (docs/strength_ratio.md, session 6). Returns the number of capped
        bonds."""
        from yade import O
        import yade.wrapper as w

        lo, hi = (O.bodies[b].state.pos[self.axis] for b in self.platens)
        cap = set()
        for b in self.ids:
            c = O.bodies[int(b)].state.pos[self.axis]
            if c - lo < h or hi - c < h:
                cap.add(int(b))
        k = 0
        for I in O.interactions:
            ph = I.phys
            if I.isReal and I.id1 in cap and I.id2 in cap and isinstance(ph, w.ConcretePhys) and ph.bonded:
                ph.tensileLimit *= CAP_STRENGTH
                ph.cohesionLimit *= CAP_STRENGTH
                k += 1
        return k

    def bonded_pairs(self):
        """(k, 2) int array of the sphere pairs holding an intact bond now."""
        from yade import O
        import yade.wrapper as w

        law = self.p.law
        out = []
        for I in O.interactions:
            if not I.isReal:
                continue
            ph = I.phys
            if law == "concrete":
                ok = isinstance(ph, w.ConcretePhys) and ph.bonded
            elif law == "cohfrict":
                ok = isinstance(ph, w.CohFrictPhys) and not ph.cohesionBroken
            else:
                ok = isinstance(ph, w.CpmPhys) and ph.isCohesive and ph.omega < 0.999
            if ok:
                out.append((I.id1, I.id2))
        return np.array(out, dtype=np.int64).reshape(-1, 2)

    def _counts(self, pairs):
        c = np.zeros(len(self.ids), dtype=np.int64)
        if len(pairs):
            k1 = np.array([self.index[int(a)] for a in pairs[:, 0]])
            k2 = np.array([self.index[int(b)] for b in pairs[:, 1]])
            np.add.at(c, k1, 1)
            np.add.at(c, k2, 1)
        return c

    def _bond_l2_kn(self):
        """Bond lengths^2 from the packing's positions, and kn = E_c 2 R1 R2/(R1+R2) (the paper's eq. 5)."""
        pk = self.pk
        X = np.stack([pk["x"], pk["y"], pk["z"]], axis=1)
        r = np.asarray(pk["r"])
        k1 = np.array([self.index[int(a)] for a in self.pairs[:, 0]], dtype=np.int64)
        k2 = np.array([self.index[int(b)] for b in self.pairs[:, 1]], dtype=np.int64)
        l2 = np.sum((X[k1] - X[k2]) ** 2, axis=1)
        kn = self.p.young * 2 * r[k1] * r[k2] / (r[k1] + r[k2])
        return l2, kn

    def voigt_gauge(self):
        """The Voigt estimate (measure.voigt_modulus) over the bonds whose midpoint lies between the two gauge
        bands' centres, in the volume of that slab: the region the gauge strain measures. The packing is less
        dense next to the flat end faces (wall layering), so the whole-specimen value is lower than the core's."""
        pk = self.pk
        c = np.asarray(pk["z"] if self.axis == 2 else pk["y"])
        lo = float(np.min(c - np.asarray(pk["r"])))
        k1 = np.array([self.index[int(a)] for a in self.pairs[:, 0]], dtype=np.int64)
        k2 = np.array([self.index[int(b)] for b in self.pairs[:, 1]], dtype=np.int64)
        mid = (0.5 * (c[k1] + c[k2]) - lo) / self.L0
        sel = (mid > 0.25) & (mid < 0.75)
        if self.axis == 2:
            vol = self.area * 0.5 * self.L0
        else:
            vol = self.volume * 0.5  # rough for the disc (not used for E)
        return measure.voigt_modulus(self.bond_kn[sel], self.bond_l2[sel], vol, self.p.poisson)

    def broken_by_mode(self):
        """(tension, shear) bonds broken so far."""
        if self.p.law == "concrete":
            return int(self.law.bondsBrokenTension), int(self.law.bondsBrokenShear)
        from yade import O
        import yade.wrapper as w

        # stock laws have no counters: a bond that lost its interaction broke in tension (CohFrict erases the
        # interaction on tension); one whose interaction remains, unbonded, broke in shear. Cpm keeps damaged
        # interactions: omega >= 0.999 counts as broken, in tension if epsN > 0, else in shear.
        law, ps = self.p.law, self.pair_set
        intact = shear = 0
        for I in O.interactions:
            if not I.isReal or (I.id1, I.id2) not in ps:
                continue
            ph = I.phys
            if law == "cohfrict":
                if ph.cohesionBroken:
                    shear += 1
                else:
                    intact += 1
            elif ph.omega < 0.999:
                intact += 1
            elif ph.epsN <= 0:
                shear += 1
        return len(self.pairs) - intact - shear, shear

    # ---- sampling ---------------------------------------------------------------------------------------------
    def _gauge_length(self):
        from yade import O

        ax = self.axis
        z1 = np.mean([O.bodies[int(i)].state.pos[ax] for i in self.band1])
        z2 = np.mean([O.bodies[int(i)].state.pos[ax] for i in self.band2])
        return z2 - z1

    def sample(self):
        from yade import O, utils

        if self.finished:
            return
        p, ax = self.p, self.axis
        b0, b1 = O.bodies[self.platens[0]], O.bodies[self.platens[1]]
        L = b1.state.pos[ax] - b0.state.pos[ax]
        strain = (self.L0 - L) / self.L0
        f1 = -O.forces.f(self.platens[0])[ax]  # compressive force on the lower platen (spheres push it down)
        f2 = O.forces.f(self.platens[1])[ax]
        F = 0.5 * (f1 + f2)
        stress = F / self.area if p.test == "compression" else measure.splitting_stress(F, self.H, self.D)
        gauge = (self.gauge0 - self._gauge_length()) / self.gauge0
        bt, bs = self.broken_by_mode()
        ke = utils.kineticEnergy()
        vmean = float(np.mean([O.bodies[int(i)].state.vel.norm() for i in self.ids]))
        row = dict(step=O.iter, time=O.time, strain=strain, strain_gauge=gauge, stress=stress, force_1=f1, force_2=f2,
                   broken_tension=bt, broken_shear=bs, broken_total=bt + bs, kinetic_energy=ke, mean_speed=vmean, dt=O.dt,
                   strain_rate=self.rate)
        for k in SERIES_COLUMNS:
            self.series[k].append(row[k])
        if self.out is not None:
            self.out.series_row(row)
        try:
            from yade import plot

            plot.addData(strain=strain, stress_MPa=stress / 1e6, broken=bt + bs, ke=ke)
        except Exception:
            pass
        agree = abs(f1 - f2) <= p.agree_tol * max(abs(f1), abs(f2), 1e-300)
        if agree and stress > self.peak and stress > 0:
            self.peak, self.i_peak = stress, len(self.series["step"]) - 1
        if p.law == "concrete" and self.law.numericError:
            self.finish(f"numeric error: {self.law.numericError}")
        elif self.i_peak is not None and stress < p.stop_fraction * self.peak and strain > self.series["strain"][self.i_peak]:
            self.finish(f"{measure.STOP_DROP} {p.stop_fraction} of the peak")
        elif strain >= p.strain_limit:
            self.finish(f"strain limit {p.strain_limit} reached")
        elif p.progress and time.time() - self.t_print > 10:
            self.t_print = time.time()
            el = self.t_print - self.t_wall0
            target = 1.6 * self.series["strain"][self.i_peak] if self.i_peak is not None and self.peak > 0 else p.strain_limit
            target = min(max(target, strain * 1.01), p.strain_limit)
            eta = el * (target / max(strain, 1e-12) - 1)
            print(f"[yade-concrete] step {O.iter} strain {strain:.3e} stress {stress/1e6:.2f} MPa peak {self.peak/1e6:.2f} MPa "
                  f"broken {bt+bs} ({(O.iter-self.iter0)/el:.0f} steps/s) ETA ~{eta:.0f} s (<= strain {target:.2e})", flush=True)
        if not self.finished and self.rate != p.strain_rate:
            self._fast_start(row)

    def finish(self, reason):
        from yade import O

        # called from the PyRunner (simulation thread): everything is written before the loop is told to stop, so
        # that a script's O.wait() returns only once the run folder is complete
        self.finished, self.stop_reason = True, reason
        self.wall_s = time.time() - self.t_wall0
        self.result = self.summary()
        if self.verbose:
            k = "fc_MPa" if self.p.test == "compression" else "ft_MPa"
            e_txt = "" if self.result.get("E_GPa") is None else f"E = {self.result['E_GPa']:.2f} GPa, "  # the splitting test has no E
            print(f"[yade-concrete] {self.p.test} {self.p.grade} {self.p.law}: stopped at step {O.iter} ({reason}); "
                  f"{k} = {self.result[k]:.3f}, {e_txt}{self.wall_s:.1f} s", flush=True)
        if self.result.get("fast_start_warning"):
            print(f"[yade-concrete] warning: {self.result['fast_start_warning']}", flush=True)
        if self.out is not None:
            self.out.finish(self)
        stop_after_step()

    def damage(self):
        return measure.damage(self.bonds0, self._counts(self.bonded_pairs()))

    def lost_bonds(self):
        """(k, 3) midpoints of the initial bonds that are no longer intact."""
        from yade import O

        now = set(map(tuple, self.bonded_pairs().tolist()))
        lost = [tuple(pq) for pq in self.pairs.tolist() if tuple(pq) not in now]
        pts = np.array([(O.bodies[a].state.pos + O.bodies[b].state.pos) / 2 for a, b in lost]).reshape(-1, 3)
        return pts

    def summary(self):
        from yade import O
        import yade.config

        p = self.p
        s = dict(test=p.test, law=p.law, grade=p.grade, calibrated=p.calibrated, n_particles=int(len(self.ids)),
                 D_mm=self.D * 1e3, H_mm=self.H * 1e3, L0_mm=self.L0 * 1e3, radius_mm=p.radius * 1e3,
                 steps=int(O.iter - self.iter0), wall_s=getattr(self, "wall_s", time.time() - self.t_wall0),
                 dt=O.dt, strain_rate=p.strain_rate, stop_reason=self.stop_reason,
                 bonds_initial=int(len(self.pairs)), porosity=float(self.pk["porosity"]), coordination=self.coordination,
                 yade_version=yade.config.version, seed=p.seed)
        if getattr(self, "clump_ids", None) is not None:  # particles = clumps (a checkpoint of an older run has no clump_ids)
            s.update(clump=p.clump, clump_overlap=p.clump_overlap, n_clumps=int(len(self.clump_ids)),
                     spheres_per_particle=len(self.ids) / len(self.clump_ids), bonds_per_particle=2.0 * len(self.pairs) / len(self.clump_ids))
        if p.end_cap > 0:
            s.update(end_cap=p.end_cap, bonds_capped=int(getattr(self, "capped", 0)))
        if p.fast_start > 1:  # where the fast start ended (None: it never did, the whole run was fast)
            s.update(fast_start=p.fast_start, fast_start_ramp=p.fast_start_ramp,
                     **(dict(fast_start_until=p.fast_start_until) if self.onset_stress is None else
                        dict(fast_start_load=p.fast_start_load, fast_start_stress_MPa=self.onset_stress / 1e6)),
                     fast_start_strain_per_transit=p.strain_rate * p.fast_start * self.transit,
                     fast_start_end_step=None if self.onset_step is None else int(self.onset_step),  # the series' step
                     fast_start_end_strain=self.onset_strain)
        bt, bs = self.broken_by_mode()
        s.update(bonds_broken=bt + bs, bonds_broken_tension=bt, bonds_broken_shear=bs)
        s["E_voigt_GPa"] = measure.voigt_modulus(self.bond_kn, self.bond_l2, self.volume, p.poisson) / 1e9
        s["E_voigt_gauge_GPa"] = self.voigt_gauge() / 1e9
        s = measure.summarize(self.series, p, s)
        transit = getattr(self, "transit", None)  # a checkpoint of an older run may not have it
        if transit is not None:
            # the platen strain per bar-wave transit of the loaded length, as a share of the peak strain: the rate effect's
            # measure (scripts/crack_timing.py: in splitting at 4,000-50,000 spheres ft rose by 1.1-1.3 x its change, session 35)
            s["transit_s"] = transit
            s["loading_per_transit"] = p.strain_rate * transit / s["eps_peak"] if s["eps_peak"] > 0 else None
        if p.fast_start > 1 and s.get("i_peak") is not None and loading.peak_while_fast(self.onset_step, int(self.series["step"][s["i_peak"]])):
            what = (f"damage began too late ({P.cli_flag('fast_start_until')})" if self.onset_stress is None else
                    f"the stress never reached {self.onset_stress / 1e6:.3g} MPa ({P.cli_flag('fast_start_load')})")
            s["fast_start_warning"] = (f"the peak came before the fast start ended ({what}): it was loaded {p.fast_start:g}x faster "
                                       f"than the strain rate; run again with {P.cli_flag('fast_start')} 1, or end the fast start earlier")
        s["lab"] = P.LAB[p.grade]
        return s


def stop_after_step():
    """Stop the simulation loop at the end of the current step; for a PyRunner's command, in place of O.pause().

    O.pause() from inside the loop only clears the loop's flag: O.wait() in the main thread then returns while the
    simulation thread still runs the engines after the PyRunner (the VTKRecorder), so that a script could read,
    reset or leave O in the middle of a step (tests/py/test_vtk.py). With stopAtIter the loop ends only once the
    step is complete, so O.wait() returns after every engine of that step has run. With the loop not running
    (scene.run's step limit, from the main thread) there is nothing to stop, and no stop is left for a later O.run()."""
    from yade import O

    if O.running:
        O.stopAtIter = O.iter + 1


def drop_potential_pairs(restore_order=True):
    """One run of the scene's collider that drops the potential pairs the bonding step's enlarged bounds found
    (Params.potential_pairs): the bounds back at the spheres' radii plus the full verletDist. With its targetInterv
    (adaptive sweep lengths) the run would give them no margin, as no body has moved since the bonding step, and the
    collider would run again every few steps (bench/README.md, session 30: 54 runs in 600 steps at 20,000 spheres).
    The run erases more than half of the container, and each erase moves its last entry into the freed slot; the
    plugin's ConcreteInteractionOrder then puts the rest back in the order of their objects' memory, the collider's
    order, which InteractionLoop walks faster (bench/README.md, session 32); restore_order=False leaves the container
    as the erases left it (session 31's drop). Returns how many entries the order moved (0 without it)."""
    from yade import O
    import yade.wrapper as w

    c = next(e for e in O.engines if isinstance(e, w.InsertionSortCollider))
    ti = c.targetInterv
    c.targetInterv = 0
    try:
        c()
    finally:
        c.targetInterv = ti
    if not restore_order:
        return 0
    order = w.ConcreteInteractionOrder()
    order()
    return order.moved


def stable_fraction(bond_range):
    """Stable step / PWaveTimeStep for bonds made up to bond_range (MEASURED.md, interpolated linearly)."""
    return float(np.interp(bond_range, [1.0, 1.5, 2.0, 2.5], [0.64, 0.64, 0.32, 0.20]))


SERIES_COLUMNS = ["step", "time", "strain", "strain_gauge", "stress", "force_1", "force_2", "broken_tension", "broken_shear",
                  "broken_total", "kinetic_energy", "mean_speed", "dt", "strain_rate"]


def build(test="compression", out=None, verbose=True, **kw):
    """Build O's scene for one test; kw are Params fields (see params.Params). Returns the LabTest."""
    p = P.resolve(test=test, **kw)
    if out is not None:
        from . import output

        output.check_out(out)
    return LabTest(p, out=out, verbose=verbose)


def compression(**kw):
    return build(test="compression", **kw)


def brazilian(**kw):
    return build(test="brazilian", **kw)


def run(t, max_steps=None):
    """Run a built (or resumed) LabTest to its stop rule (blocking); returns its summary dict.
    With p.checkpoint_every and a run folder, the run goes in chunks, each ended by a checkpoint."""
    from yade import O

    every = t.p.checkpoint_every if t.out is not None else 0
    end = t.iter0 + max_steps if max_steps else None
    while not t.finished:
        left = None if end is None else end - O.iter
        if left is not None and left <= 0:
            break
        chunk = min(x for x in (every or None, left) if x) if (every or left) else None
        if chunk:
            O.run(chunk, True)
        else:
            O.run()
            O.wait()
            break
        if every and not t.finished and (end is None or O.iter < end):
            t.checkpoint()
    if not t.finished:
        t.finish(f"max_steps {max_steps} reached" if max_steps else "stopped from outside")
    return t.result


def damping_probe(t, every=600):
    """Run a built LabTest to its end, and every `every` steps measure how its damping relates to the velocity field
    (measure.damping_bias over the specimen's spheres): a list of rows {"step", "strain", "stress_MPa", ...}."""
    import numpy as np
    from yade import O

    from . import measure

    rows = []
    while not t.finished:
        O.run(every, True)
        bs = [O.bodies[int(i)] for i in t.ids]
        pos = np.array([b.state.pos for b in bs])
        vel = np.array([b.state.vel for b in bs])
        force = np.array([O.forces.f(b.id) for b in bs])
        mass = np.array([b.state.mass for b in bs])
        sampled = bool(t.series["step"])  # the last sample's strain and stress
        rows.append(dict(step=O.iter, strain=t.series["strain"][-1] if sampled else 0.0, stress_MPa=t.series["stress"][-1] / 1e6 if sampled else 0.0,
                         **measure.damping_bias(pos, vel, force, mass, axis=t.axis)))
    return rows


# ---- checkpoints ------------------------------------------------------------------------------------------------
# A checkpoint is the scene (O.save) plus the run's Python state (pickle), both written atomically in the run
# folder. The running simulation then continues from the loaded checkpoint itself: O.load keeps only real
# interactions and the collider rebuilds the others in its own order, so a run that went on from its
# in-memory state would differ from a resumed one in the order of force sums (round-off). Going through the
# saved state at every checkpoint makes a resumed run equal to the uninterrupted one, bit for bit at -j1.

CHECKPOINT_SCENE, CHECKPOINT_STATE = "checkpoint.yade.gz", "checkpoint.pkl"
_NOT_PICKLED = ("ig2", "ip2", "law", "bo1", "newton", "out", "confinement")


def _checkpoint(self):
    import pickle

    from yade import O

    from . import output

    scene_path = os.path.join(self.out.path, CHECKPOINT_SCENE)
    tmp = os.path.join(self.out.path, ".checkpoint-tmp.yade.gz")
    O.save(tmp)
    state = {k: v for k, v in self.__dict__.items() if k not in _NOT_PICKLED}
    state["_elapsed"] = time.time() - self.t_wall0
    state["_iter"] = O.iter
    os.replace(tmp, scene_path)
    output.write_atomic(os.path.join(self.out.path, CHECKPOINT_STATE), pickle.dumps(state), mode="wb")
    O.load(scene_path)
    self._rebind()


def _rebind(self):
    """Point the LabTest at the engines of O's (re)loaded scene."""
    from yade import O
    import yade.wrapper as w

    global _current
    for e in O.engines:
        if isinstance(e, w.InteractionLoop):
            self.ig2 = e.geomDispatcher.functors[0]
            self.ip2 = e.physDispatcher.functors[0]
            self.law = e.lawDispatcher.functors[0]
        elif isinstance(e, w.InsertionSortCollider):
            self.bo1 = e.boundDispatcher.functors[0]
        elif isinstance(e, w.NewtonIntegrator):
            self.newton = e
        elif isinstance(e, w.ConcreteConfinement):
            self.confinement = e
    _current = self


def resume(folder, verbose=True):
    """The LabTest of a run folder, continued from its last checkpoint (the run folder's series.csv is cut back
    to the checkpoint). Run it with run(t)."""
    import pickle

    from yade import O

    from . import abi, output

    abi.check()
    st = os.path.join(folder, CHECKPOINT_STATE)
    sc = os.path.join(folder, CHECKPOINT_SCENE)
    if not (os.path.isfile(st) and os.path.isfile(sc)):
        raise P.ParamError(f"resume (--resume) {folder!r}: no checkpoint there ({CHECKPOINT_SCENE} and {CHECKPOINT_STATE}); "
                           "run with --checkpoint-every N to make them")
    with open(st, "rb") as f:
        state = pickle.load(f)
    t = LabTest.__new__(LabTest)
    t.__dict__.update(state)
    # a checkpoint written before the fast start (loading.py) existed: a constant rate, no strain_rate column
    t.__dict__.setdefault("rate", t.p.strain_rate)
    for k, v in dict(onset_bonds=1, onset_stress=None, ramp_steps=0, onset_step=None, onset_strain=None, body_order="packing",
                     sort_axis=0, potential_pairs="keep").items():  # body_order, potential_pairs: a checkpoint from before them
        t.__dict__.setdefault(k, v)
    for k in SERIES_COLUMNS:
        t.series.setdefault(k, [t.p.strain_rate if k == "strain_rate" else math.nan] * len(t.series["step"]))
    t.verbose = verbose
    O.load(sc)
    if O.iter != state["_iter"]:
        raise P.ParamError(f"resume (--resume) {folder!r}: the checkpoint's scene (iteration {O.iter}) and state (iteration "
                           f"{state['_iter']}) do not belong together")
    t._rebind()
    t.t_wall0 = time.time() - state["_elapsed"]
    t.t_print = time.time()
    t.out = output.RunFolder.reopen(folder, t)
    return t


LabTest.checkpoint = _checkpoint
LabTest._rebind = _rebind
