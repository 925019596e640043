"""The lab tests through YADE's MPI domain decomposition (yade.mpy), with our bonded law.

    build/yade-concrete -n -j1 -x scripts/compression.py --mpi 2 --n 2000 --out runs/c-mpi2

runs the compression test on 1 + N MPI ranks: rank 0 (master) holds the two platens (walls), ranks 1..N each hold
a slab of the specimen cut along its longest axis at equal sphere counts. mpy spawns the workers itself
(MPI_Comm_spawn of the same yade command line: every rank runs the script; see yade.mpy.initialize).

How our classes go through mpy (read from /usr/lib/x86_64-linux-gnu/yade-double/py/yade/mpy.py, 2023.02a):
- at the first mpirun, mpy broadcasts the master's scene (O.sceneToString) and every worker erases all bodies
  of the other subdomains with their interactions (eraseRemote), then imports, as copies, the remote bodies
  whose bounds overlap its subdomain's box (parallelCollide), and the collider makes new interactions for them.
  A bond made before the split across a border would therefore come back as a new, unbonded contact. So the
  bonding step is made *after* the split, in parallel: the builder's serial bonds are dropped, and the first
  parallel step bonds with the bond range, with ``cohesiveThresholdIter`` moved by the same offset;
- a bond across a border exists on both workers (each has the other's body as a copy) and both compute it,
  each integrating only its own body (NewtonIntegrator skips other subdomains): the same force on both
  sides, and the same break on both sides, in the same step. Break counters therefore count such bonds twice:
  the break events of all workers are gathered at every sample and deduplicated by (id1, id2);
- the collider keeps Bo1_Sphere_Aabb.aabbEnlargeFactor = bond range after bonding (the serial scene resets it
  to 1): mpy keeps a remote copy only while its bounds overlap the subdomain's, and a bonded partner across a
  gap of up to (range - 1)(R1 + R2) must stay a copy on both sides; bonds keep their geometry with
  Ig2.interactionDetectionFactor = 1 as in the serial scene, so this adds only virtual interactions;
- platens are the master's bodies: workers never integrate them, so mpy.MASTER_UPDATE_STATES = True sends their
  positions to the workers every step; their forces come from the workers (mpy sums them on the master).
  The master keeps dead copies of the spheres (ERASE_REMOTE_MASTER = False) so that mergeScene() at the end
  gives it every final position for damage.csv.

A sample (every ``sample_every`` steps, on every rank at the same step) gathers from the workers the gauge-band
positions, kinetic energy, speeds, new break events and numeric errors of their own spheres; the master makes
the series row and the stop decision, broadcast to all ranks, which pause at the same step.
Results are not bit-equal to the serial run: forces are summed in another order (per subdomain, then on the
master for the platens), so round-off differs from the first step and grows through the breaks; see
docs/distributed.md for the measured agreement.
"""
import os
import sys
import time

import numpy as np

from . import measure, params as P, specimen
from . import scene as S

OMPI_LOOPBACK = dict(OMPI_MCA_btl="self,vader,tcp", OMPI_MCA_btl_tcp_if_include="lo", OMPI_MCA_oob_tcp_if_include="lo",
                     OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1")
EVENT_WIDTH = 10  # Law2_ScGeom_ConcretePhys_Concrete.breakEventData: iter, time, id1, id2, x, y, z, mode, fn, fs
STEP_OFFSET = 1  # the parallel bonding step
EVENT_KEYS = ["iter", "time", "id1", "id2", "x", "y", "z", "mode", "fn", "fs"]

_current = None


def tick():
    if _current is not None:
        _current.sample()


class GatheredLaw:
    """Stands in for the master's law (which computes nothing: the spheres are the workers'): the counters and
    break events gathered from all workers, each bond once."""

    def __init__(self, law):
        self._law = law
        self.events = {}  # (id1, id2) -> event row (first seen)
        self.duplicates = 0  # events seen on two workers (bonds across a border)
        self.duplicate_mismatch = 0  # ... of which the two workers disagreed on the step or the mode
        self.numericError = ""

    def add(self, rows):
        for r in rows:
            key = (int(r[2]), int(r[3]))
            old = self.events.get(key)
            if old is None:
                self.events[key] = list(r)
            else:
                self.duplicates += 1
                if int(old[0]) != int(r[0]) or int(old[7]) != int(r[7]):
                    self.duplicate_mismatch += 1

    @property
    def bondsBrokenTension(self):
        return sum(1 for e in self.events.values() if int(e[7]) == 1)

    @property
    def bondsBrokenShear(self):
        return sum(1 for e in self.events.values() if int(e[7]) == 2)

    def breakEvents(self):
        rows = sorted(self.events.values(), key=lambda e: (e[0], e[1], e[2], e[3]))
        out = {k: [] for k in EVENT_KEYS}
        for e in rows:
            for k, v in zip(EVENT_KEYS, e):
                out[k].append(int(v) - (STEP_OFFSET if k == "iter" else 0) if k in ("iter", "id1", "id2", "mode") else float(v))
        return out

    def __getattr__(self, name):  # anything else: the master's law object
        return getattr(self._law, name)


def refuse(p):
    """What --mpi does not support (checked on every rank before the workers are spawned)."""
    if p.law != "concrete":
        raise P.ParamError("mpi: only --law concrete (its break counters and events are gathered from the workers)")
    if p.potential_pairs == "drop":
        raise P.ParamError(f"mpi: potential_pairs ({P.cli_flag('potential_pairs')}) drop is not supported (the workers' bounds stay at the "
                           "bond range after bonding, so that bonded partners stay copies): run with auto or keep")
    if getattr(p, "clump", None):
        raise P.ParamError("mpi: clump particles are not supported (mpy would split clumps across subdomains)")
    if p.confinement_factor > 0:
        # ConcreteConfinement computes each particle's mean stress from its own interactions: a copy of a
        # remote body misses the interactions it has in its own subdomain
        raise P.ParamError("mpi: the confinement option (confinement_factor, which the calibrated grades use) needs every interaction of a "
                           "particle on one rank; not supported: run the paper's law (--calibration provisional) or without --mpi")
    if p.vtk:
        raise P.ParamError("mpi: --vtk is not supported (use VTKRecorder's parallelMode in a script)")
    if p.checkpoint_every:
        raise P.ParamError("mpi: --checkpoint-every is not supported (the scene is split across ranks)")
    if p.damping_frame != "absolute":
        # ConcreteAffineDamping fits the affine field to the bodies it sees: a worker sees only its subdomain's
        raise P.ParamError(f"mpi: damping_frame ({P.cli_flag('damping_frame')}) {p.damping_frame!r} is not supported (each worker would fit "
                           "the velocity field of its own subdomain only): run with the absolute damping or without --mpi")
    if p.fast_start != 1:
        raise P.ParamError(f"mpi: fast_start ({P.cli_flag('fast_start')}) {p.fast_start:g} is not supported (the master sets the platens' speed "
                           f"once, before the split): run with {P.cli_flag('fast_start')} 1")


class MpiLabTest(S.LabTest):
    """A LabTest on 1 + n_workers MPI ranks (yade.mpy). Build it on every rank (the same packing and ids)."""

    def order_threads(self):
        """Params.body_order's auto by its serial rule (its size threshold alone): every rank must number the same
        spheres alike, whatever its OpenMP threads."""
        return 1

    def resolve_potential_pairs(self, p, n):
        """Kept: the workers' bounds stay at the bond range after bonding (see the module doc), which finds them again."""
        return "keep"

    def __init__(self, p, mp, out=None):
        from yade import O

        self.mp = mp
        rank = mp.rank
        super().__init__(p, out=out if rank == 0 else None, verbose=(rank == 0))
        self.n_workers = mp.numThreads - 1
        if self.n_workers < 1:
            raise P.ParamError("mpi: at least one worker is needed (mpy.initialize(1 + workers))")
        # subdomains: equal-count slabs along the specimen's longest axis; platens stay with the master (0)
        self.split_axis, order = specimen.sweep_order(np.stack([np.asarray(self.pk[k], float) for k in ("x", "y", "z")], axis=1))
        self.owner = np.empty(len(self.ids), dtype=np.int64)
        for k, chunk in enumerate(np.array_split(order, self.n_workers)):
            self.owner[chunk] = k + 1
        for i, b in enumerate(self.ids):
            O.bodies[int(b)].subdomain = int(self.owner[i])
        for b in self.platens:
            O.bodies[int(b)].subdomain = 0
        if rank == 0:
            # the master keeps dead copies of the spheres (mpy.ERASE_REMOTE_MASTER = False, for the final positions);
            # their bounds from the builder's step stay, and mpy's unboundRemoteBodies() does not remove them: the
            # master's collider then made wall contacts with the copies at their initial positions, whose forces were
            # added to the workers' (measured: platen forces 3x the serial ones). groupMask 0: they collide with nothing.
            for b in self.ids:
                O.bodies[int(b)].groupMask = 0
        # undo the serial bonding (mpy would turn bonds across borders into unbonded contacts, see module doc);
        # the parallel bonding step is the first step of run()
        O.interactions.clear()
        self.bo1.aabbEnlargeFactor = p.bond_range
        self.ig2.interactionDetectionFactor = p.bond_range
        self.ip2.cohesiveThresholdIter = O.iter + 10  # the serial builder bonds at step 0 with threshold 10
        self.dt_run = O.dt
        O.dt = 1e-30
        self.platen_vel = [tuple(O.bodies[int(b)].state.vel) for b in self.platens]
        for b in self.platens:
            O.bodies[int(b)].state.vel = (0, 0, 0)
        import yade.wrapper as w

        for e in O.engines:
            if getattr(e, "label", "") == "sampler":
                e.command = "import yade_concrete.mpi as _m; _m.tick()"
            if isinstance(e, w.InsertionSortCollider):
                e.label = "collider"  # mpy's parallelCollide() calls the collider by this label (a builtin)
        O.engines = O.engines  # (re)registers the labels
        self.serial_pairs = self.pairs
        self.law = GatheredLaw(self.law) if rank == 0 else self.law
        self.nev = 0
        self.mine = None
        self.bonded_step_done = False
        global _current
        _current = self

    # ---- after the split, on every rank -----------------------------------------------------------------------
    def _engines(self):
        from yade import O
        import yade.wrapper as w

        for e in O.engines:
            if isinstance(e, w.InteractionLoop):
                return e.geomDispatcher.functors[0], e.physDispatcher.functors[0], e.lawDispatcher.functors[0]
        raise RuntimeError("no InteractionLoop")

    def _local_bonds(self):
        """Intact bonds this worker computes (at least one of its own spheres), as a set of (id1, id2)."""
        from yade import O
        import yade.wrapper as w

        rank = self.mp.rank
        out = set()
        for I in O.interactions:
            if not I.isReal or not isinstance(I.phys, w.ConcretePhys) or not I.phys.bonded:
                continue
            b1, b2 = O.bodies[I.id1], O.bodies[I.id2]
            if (b1 and b1.subdomain == rank) or (b2 and b2.subdomain == rank):
                out.add((min(I.id1, I.id2), max(I.id1, I.id2)))
        return out

    def gather_bonds(self):
        """(on every rank) the union of the workers' intact bonds, on the master (None elsewhere); and the number
        of bonds that two workers both hold (across a border)."""
        mine = self._local_bonds() if self.mp.rank > 0 else set()
        allb = self.mp.comm.gather(sorted(mine), root=0)
        if self.mp.rank != 0:
            return None, None
        union, total = set(), 0
        for lst in allb:
            union.update(map(tuple, lst))
            total += len(lst)
        return union, total - len(union)

    def after_bonding(self):
        """(on every rank, after the parallel bonding step) reset the bond range of Ig2, the step and the
        platen speeds; check the bonds against the serial builder's."""
        from yade import O

        ig2, ip2, law = self._engines()
        ig2.interactionDetectionFactor = 1.0  # Bo1 keeps the bond range (module doc)
        rank = self.mp.rank
        self.mine = [int(b) for b in self.ids if O.bodies[int(b)] is not None and O.bodies[int(b)].subdomain == rank] if rank > 0 else []
        for b in self.mine:
            O.bodies[b].state.vel = (0, 0, 0)
            O.bodies[b].state.angVel = (0, 0, 0)
        O.dt = self.dt_run
        if rank == 0:
            for b, v in zip(self.platens, self.platen_vel):
                O.bodies[int(b)].state.vel = v
        self.wlaw = law
        union, shared = self.gather_bonds()
        if rank == 0:
            serial = set(map(tuple, np.sort(self.serial_pairs, axis=1).tolist()))
            self.mpi_info = dict(workers=self.n_workers, split_axis="xyz"[self.split_axis], bonds_serial=len(serial), bonds_mpi=len(union),
                                 bonds_across_borders=shared, bonds_missing=len(serial - union), bonds_extra=len(union - serial),
                                 spheres_per_worker=[int(np.sum(self.owner == k)) for k in range(1, self.n_workers + 1)])
            if union != serial:
                print(f"[yade-concrete] mpi WARNING: the parallel bonds differ from the serial ones: {len(serial - union)} missing, "
                      f"{len(union - serial)} extra", flush=True)
            print(f"[yade-concrete] mpi: {self.n_workers} workers, spheres per worker {self.mpi_info['spheres_per_worker']}, "
                  f"{len(union)} bonds ({shared} across borders, computed on both sides), serial builder {len(serial)}", flush=True)
        # one step more than the serial scene (the builder's bonding step, then the parallel one): sample at the
        # same number of real steps as the serial run and number the rows as it does
        import yade.wrapper as w

        for e in O.engines:
            if isinstance(e, w.PyRunner) and getattr(e, "label", "") == "sampler":
                e.iterLast = O.iter - 1
        self.iter0 = O.iter
        self.t_wall0 = time.time()
        self.t_print = self.t_wall0
        self.bonded_step_done = True

    # ---- sampling: a collective on all ranks --------------------------------------------------------------------
    def _gauge_sums(self):
        from yade import O

        ax = self.axis
        mine = set(self.mine)
        s = []
        for band in (self.band1, self.band2):
            zs = [O.bodies[int(i)].state.pos[ax] for i in band if int(i) in mine]
            s.append((float(np.sum(zs)), len(zs)))
        return s

    def _gauge_length(self):
        if not getattr(self, "bonded_step_done", False):  # during the builder (serial, all bodies on every rank)
            return S.LabTest._gauge_length(self)
        raise RuntimeError("mpi: gauge length is gathered in sample()")

    def sample(self):
        from yade import O

        if self.finished or not self.bonded_step_done:
            return
        mp, rank = self.mp, self.mp.rank
        if rank > 0:
            law = self.wlaw
            data = law.breakEventData
            new = np.asarray(data[self.nev * EVENT_WIDTH:], float).reshape(-1, EVENT_WIDTH).tolist()
            self.nev = len(data) // EVENT_WIDTH
            ke = vsum = 0.0
            for i in self.mine:
                st = O.bodies[i].state
                ke += 0.5 * st.mass * st.vel.squaredNorm() + 0.5 * sum(st.inertia[k] * st.angVel[k] ** 2 for k in range(3))
                vsum += st.vel.norm()
            local = dict(gauge=self._gauge_sums(), ke=ke, vsum=vsum, n=len(self.mine), events=new, err=str(law.numericError or ""))
        else:
            local = None
        parts = mp.comm.gather(local, root=0)
        stop = None
        if rank == 0:
            stop = self._master_row([q for q in parts if q is not None])
        stop = mp.comm.bcast(stop, root=0)
        if stop:
            self.finished, self.stop_reason = True, stop
            S.stop_after_step()

    def _master_row(self, parts):
        from yade import O

        p, ax = self.p, self.axis
        for q in parts:
            self.law.add(q["events"])
            if q["err"]:
                self.law.numericError = q["err"]
        b0, b1 = O.bodies[self.platens[0]], O.bodies[self.platens[1]]
        L = b1.state.pos[ax] - b0.state.pos[ax]
        strain = (self.L0 - L) / self.L0
        f1 = -O.forces.f(self.platens[0])[ax]
        f2 = O.forces.f(self.platens[1])[ax]
        F = 0.5 * (f1 + f2)
        stress = F / self.area if p.test == "compression" else measure.splitting_stress(F, self.H, self.D)
        z = [sum(q["gauge"][k][0] for q in parts) / max(1, sum(q["gauge"][k][1] for q in parts)) for k in (0, 1)]
        gl = z[1] - z[0]
        gauge = (self.gauge0 - gl) / self.gauge0
        bt, bs = self.law.bondsBrokenTension, self.law.bondsBrokenShear
        ke = sum(q["ke"] for q in parts)
        vmean = sum(q["vsum"] for q in parts) / max(1, sum(q["n"] for q in parts))
        row = dict(step=O.iter - STEP_OFFSET, time=O.time, strain=strain, strain_gauge=gauge, stress=stress, force_1=f1, force_2=f2,
                   broken_tension=bt, broken_shear=bs, broken_total=bt + bs, kinetic_energy=ke, mean_speed=vmean, dt=O.dt,
                   strain_rate=p.strain_rate)
        for k in S.SERIES_COLUMNS:
            self.series[k].append(row[k])
        if self.out is not None:
            self.out.series_row(row)
        agree = abs(f1 - f2) <= p.agree_tol * max(abs(f1), abs(f2), 1e-300)
        if agree and stress > self.peak and stress > 0:
            self.peak, self.i_peak = stress, len(self.series["step"]) - 1
        if self.law.numericError:
            return f"numeric error: {self.law.numericError}"
        if self.i_peak is not None and stress < p.stop_fraction * self.peak and strain > self.series["strain"][self.i_peak]:
            return f"{measure.STOP_DROP} {p.stop_fraction} of the peak"
        if strain >= p.strain_limit:
            return f"strain limit {p.strain_limit} reached"
        if p.progress and time.time() - self.t_print > 10:
            self.t_print = time.time()
            el = self.t_print - self.t_wall0
            print(f"[yade-concrete] mpi step {O.iter} strain {strain:.3e} stress {stress/1e6:.2f} MPa peak {self.peak/1e6:.2f} MPa "
                  f"broken {bt+bs} ({(O.iter-self.iter0)/el:.0f} steps/s)", flush=True)
        return None

    # ---- the end: bonds and positions from the workers -----------------------------------------------------
    def gather_positions(self):
        from yade import O

        mine = [(i, tuple(O.bodies[i].state.pos)) for i in self.mine] if self.mp.rank > 0 else []
        parts = self.mp.comm.gather(mine, root=0)
        if self.mp.rank == 0:
            got = 0
            for lst in parts:
                for i, pos in lst:
                    O.bodies[int(i)].state.pos = pos
                    got += 1
            if got != len(self.ids):
                raise RuntimeError(f"mpi: {got} final positions gathered for {len(self.ids)} spheres")

    def bonded_pairs(self):
        if getattr(self, "final_pairs", None) is not None:
            return self.final_pairs
        return S.LabTest.bonded_pairs(self)


def _patch_send_recv_states(mp):
    """mpy 2023.02a, sendRecvStates(): with MASTER_UPDATE_STATES the master returns after sending ("positions
    sent from master, done") before the comm.barrier() that every worker calls at its end; the master then
    enters the next collective (checkAndCollide's allreduce) while the workers wait in the barrier: a deadlock
    in the first step (measured: the run hung after the first 'sending ... states'). Add the master's barrier."""
    if getattr(mp.sendRecvStates, "_yade_concrete", False):
        return
    orig = mp.sendRecvStates

    def sendRecvStates():
        orig()
        if mp.rank == 0 and mp.MASTER_UPDATE_STATES:
            mp.comm.barrier()

    sendRecvStates._yade_concrete = True
    mp.sendRecvStates = sendRecvStates  # the PyRunner calls sys.modules['yade.mpy'].sendRecvStates()


def run(t, max_steps=None):
    """Run an MpiLabTest on every rank: the parallel bonding step, then mpirun until the stop rule (or
    max_steps); the master writes the run folder. Returns the summary on the master, None elsewhere."""
    mp = t.mp
    from yade import O

    mp.MASTER_UPDATE_STATES = True
    _patch_send_recv_states(mp)
    mp.ERASE_REMOTE_MASTER = False
    # every rank built the same scene: each keeps its own (no broadcast of the master's scene, whose
    # O.stringToScene leaves the builtin label 'collider' that parallelCollide() calls on the worker's old
    # collider: no subdomain bounds, no intersections, measured)
    mp.DISTRIBUTED_INSERT = True
    mp.mpirun(1)  # splits the scene, bonds in parallel (dt ~ 0)
    t.after_bonding()
    t0, it0 = time.time(), O.iter
    end = None if not max_steps else O.iter + max_steps
    while not t.finished:
        n = 10 ** 9 if end is None else end - O.iter
        if n <= 0:
            break
        mp.mpirun(n)
    wall = time.time() - t0
    steps = O.iter - it0
    union, shared = t.gather_bonds()  # intact bonds now, every worker
    t.gather_positions()  # the master's copies of the spheres get the workers' final positions
    if mp.rank != 0:
        return None
    t.final_pairs = np.array(sorted(union), dtype=np.int64).reshape(-1, 2)
    t.mpi_info.update(steps=int(steps), wall_s=wall, steps_per_s=steps / wall if wall > 0 else float("nan"),
                      sphere_steps_per_s_per_worker=len(t.ids) * steps / wall / t.n_workers if wall > 0 else float("nan"),
                      break_events_on_two_workers=t.law.duplicates, break_events_two_workers_disagree=t.law.duplicate_mismatch,
                      bonds_intact_across_borders_end=shared)
    reason = t.stop_reason or (f"max_steps {max_steps} reached" if max_steps else "stopped from outside")
    t.finished = False
    _finish(t, reason)
    return t.result


def _finish(t, reason):
    from . import output

    t.finished, t.stop_reason = True, reason
    t.wall_s = time.time() - t.t_wall0
    t.result = t.summary()
    t.result["mpi"] = t.mpi_info
    k = "fc_MPa" if t.p.test == "compression" else "ft_MPa"
    e_txt = "" if t.result.get("E_GPa") is None else f"E = {t.result['E_GPa']:.2f} GPa, "  # the splitting test has no E
    print(f"[yade-concrete] {t.p.test} {t.p.grade} {t.p.law} (mpi, {t.n_workers} workers): stopped at step {t.series['step'][-1] if t.series['step'] else 0} "
          f"({reason}); {k} = {t.result[k]:.3f}, {e_txt}{t.wall_s:.1f} s, "
          f"{t.mpi_info['steps_per_s']:.0f} steps/s", flush=True)
    if t.out is not None:
        t.out.finish(t)
        output.write_json(os.path.join(t.out.path, "mpi.json"), t.mpi_info)


def main(test, p, out, workers, max_steps=None):
    """The --mpi N path of scripts/compression.py and scripts/brazilian.py (runs on every rank)."""
    for k, v in dict(OMPI_LOOPBACK, OMPI_MCA_mpi_yield_when_idle="1").items():  # (yield: a waiting rank leaves its core)
        os.environ.setdefault(k, v)

    from yade import mpy as mp

    # mpy re-runs, on each worker, the first .py file it finds up the call stack (makeMpiArgv): from here that is
    # this module, not the script. Give it the command line of this process (the script and its options).
    mp.makeMpiArgv = lambda: (list(sys.yade_argv), False)
    try:
        refuse(p)
    except P.ParamError as e:
        print(f"{test}.py: error: {e}", file=sys.stderr)
        sys.exit(2)
    if os.environ.get("YADE_CONCRETE_MPI_VERBOSE"):
        mp.VERBOSE_OUTPUT = True
    if mp.rank == 0:
        from . import output

        output.check_out(out)
    mp.initialize(1 + int(workers))
    if mp.rank == 0:
        t = MpiLabTest(p, mp, out=out)
        mp.comm.barrier()  # the packing is cached now: the workers read it
    else:
        mp.comm.barrier()
        t = MpiLabTest(p, mp, out=None)
    return run(t, max_steps)
