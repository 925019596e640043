"""Command line of scripts/compression.py and scripts/brazilian.py (thin: parse, then call the package).

Also reads a yade-batch parameter table (yade.utils.readParamsFromTable) when run by yade-batch: its columns
are Params field names (grade, law, n, radius, seed, strain_rate, damping, out, ...; strings quoted, as the
table values are Python expressions)."""
import argparse
import dataclasses
import os
import sys
import time

from . import params as P


def parser(test):
    ap = argparse.ArgumentParser(prog=f"{test}.py", description=f"yade-concrete: the paper's {test} test as a YADE scene")
    ap.add_argument("--grade", default="C25", help="C20, C25 or C30 (default C25)")
    ap.add_argument("--law", default="concrete", help="concrete (ours, default), cohfrict or cpm")
    ap.add_argument("--calibration", default=None, metavar="FOLDER",
                    help="take the grade's material and model from FOLDER/<grade>.json (default: calibration/<grade>.json if it exists, "
                         "else the provisional set; at --damping-frame F --damping A, calibration/F_dampingA/<grade>.json if it exists; "
                         "at an n the grade was calibrated at, that folder's n<N>/<grade>.json if it exists), "
                         "e.g. calibration/attempt-confinement-n2000; 'provisional': the provisional set of params.py")
    ap.add_argument("--preset", default=None, help="speed against accuracy: fast, balanced (the default) or accurate (bench/README.md); lab: the real 150 mm cylinder")
    ap.add_argument("--out", default=None, help="run folder (default runs/<test>-<grade>-<law>-n<N>-s<seed>-<time>)")
    ap.add_argument("--vtk", type=int, default=0, help="VTKRecorder period in steps (0: no VTK)")
    ap.add_argument("--no-plots", action="store_true")
    ap.add_argument("--max-steps", type=int, default=None)
    ap.add_argument("--mpi", type=int, default=0, metavar="N", help="run on N MPI workers + a master through yade.mpy (docs/distributed.md)")
    ap.add_argument("--resume", default=None, metavar="FOLDER", help="continue the run in FOLDER from its last checkpoint (other options are taken from it)")
    types = {f.name: f.type for f in dataclasses.fields(P.Params)}
    for name in ("n", "radius", "diameter", "aspect", "size_spread", "seed", "strain_rate", "fast_start", "fast_start_until", "fast_start_load", "fast_start_ramp",
                 "damping", "damping_transits", "young", "poisson", "friction_angle", "density", "cohesion", "tensile_strength", "bond_range", "dt_safety", "stop_fraction", "strain_limit", "sample_every",
                 "platen_friction", "platen_young", "cpm_rel_ductility", "agree_tol", "checkpoint_every",
                 "confinement_factor", "confinement_cap", "weibull_modulus", "rolling_friction", "rolling_stiffness", "end_cap"):
        t = types[name]
        conv = int if t in (int, "int") or name in ("n", "seed", "sample_every", "checkpoint_every") else float
        ap.add_argument(P.cli_flag(name), dest=name, type=conv, default=None)
    ap.add_argument(P.cli_flag("damping_frame"), dest="damping_frame", default=None, choices=P.DAMPING_FRAMES,
                    help="the velocity the damping acts on: absolute (NewtonIntegrator's, default), affine (its fluctuation about the "
                         "specimen's best-fit affine velocity field: ConcreteAffineDamping; a smaller rate effect, bench/README.md) or "
                         "running (about each body's running-mean velocity over --damping-transits wave transits: ConcreteRunningDamping)")
    ap.add_argument(P.cli_flag("integrator"), dest="integrator", default=None, choices=P.INTEGRATORS,
                    help="the engine that moves the bodies: concrete (ConcreteNewtonIntegrator: NewtonIntegrator's steps bit for "
                         "bit, with --damping-frame affine's damping in its own pass), yade (NewtonIntegrator) or auto (default: "
                         "concrete with the affine damping, else yade); bench/README.md, session 38")
    ap.add_argument(P.cli_flag("body_order"), dest="body_order", default=None, choices=P.BODY_ORDERS,
                    help=f"the spheres' id order: sweep (along the specimen's longest axis, which the collider sweeps: less memory "
                         f"traffic in a large specimen), packing (the packing's own), auto (default: sweep from {P.SWEEP_ORDER_MIN_N:,} "
                         "spheres on, and at any size with -j2 or more; the same physics, other round-off; bench/README.md, sessions 30-31)")
    ap.add_argument(P.cli_flag("potential_pairs"), dest="potential_pairs", default=None, choices=P.POTENTIAL_PAIRS,
                    help="the potential pairs that the bonding step's enlarged bounds found: drop (one collider run right after bonding, "
                         "then the interactions back in their memory order: fewer entries in the interaction loop), keep (until the "
                         "collider next runs), auto (default: drop where the body order's auto sweeps; the same physics, other "
                         "round-off; bench/README.md, sessions 31-32)")
    ap.add_argument(P.cli_flag("confinement_signed"), dest="confinement_signed", action="store_const", const=True, default=None,
                    help="confinement option: the mean stress counts tensile contact forces too (see docs/strength_ratio.md)")
    ap.add_argument(P.cli_flag("confinement_all_contacts"), dest="confinement_all_contacts", action="store_const", const=True, default=None,
                    help="confinement option: the mean stress counts the platen contacts too (see docs/strength_ratio.md)")
    ap.add_argument(P.cli_flag("confinement_per_contact"), dest="confinement_per_contact", action="store_const", const=True, default=None,
                    help="confinement option: a particle's mean stress is its mean contact term times the mean coordination (see docs/strength_ratio.md)")
    return ap


def main(test, argv=None):
    argv = sys.argv[1:] if argv is None else argv
    ap = parser(test)
    a = vars(ap.parse_args(argv))
    if os.environ.get("YADE_BATCH"):
        from yade import utils

        defaults = {k: v for k, v in a.items()}
        utils.readParamsFromTable(noTableOk=True, unknownOk=False, **defaults)
        from yade.params import table

        a.update({k: getattr(table, k) for k in defaults})
    max_steps = a.pop("max_steps")
    plots = not a.pop("no_plots")
    resume = a.pop("resume")
    mpi_workers = a.pop("mpi")
    if resume and mpi_workers:
        print(f"{test}.py: error: --resume and --mpi together: an mpy run has no checkpoint", file=sys.stderr)
        sys.exit(2)
    if resume:
        from . import scene

        try:
            t = scene.resume(resume)
        except P.ParamError as e:
            print(f"{test}.py: error: {e}", file=sys.stderr)
            sys.exit(2)
        print(f"[yade-concrete] resuming {resume} at step {__import__('yade').O.iter}", flush=True)
        return scene.run(t, max_steps)
    try:
        p = P.resolve(test=test, plots=plots, **a)
        out = p.out or os.path.join("runs", f"{test}-{p.grade}-{p.law}-n{P.estimate_n(p)}-s{p.seed}-{time.strftime('%Y%m%d-%H%M%S')}")
        from . import output, scene

        if mpi_workers and p.end_cap > 0:
            raise P.ParamError("end_cap (--end-cap) and --mpi together: the workers bond their spheres anew, without the cap")
        if not mpi_workers:  # with --mpi, the master checks it (every rank runs this script)
            output.check_out(out)
    except P.ParamError as e:
        print(f"{test}.py: error: {e}", file=sys.stderr)
        sys.exit(2)
    p.out = out
    for note in (p.calibration_note, p.size_note):
        if note:
            print(f"[yade-concrete] note: {note}", flush=True)
    if mpi_workers and p.fast_start_source is not None:  # a preset's fast start: --mpi runs at a constant rate (mpi.refuse)
        print(f"[yade-concrete] --mpi: a constant rate, without {p.fast_start_source}'s fast start {p.fast_start:g}", flush=True)
        p.fast_start, p.fast_start_source = 1.0, None
    if mpi_workers:
        from . import mpi

        return mpi.main(test, p, out, mpi_workers, max_steps)
    try:
        t = scene.LabTest(p, out=out)
    except P.ParamError as e:  # found once the specimen is built (the fast start against its wave transit time)
        print(f"{test}.py: error: {e}", file=sys.stderr)
        sys.exit(2)
    print(f"[yade-concrete] {test} {p.grade} law={p.law}: {len(t.ids)} spheres, D={t.D*1e3:.1f} mm H={t.H*1e3:.1f} mm, "
          f"porosity {t.pk['porosity']:.3f}{'' if t.body_order == 'packing' else ', ids in sweep order along ' + 'xyz'[t.sort_axis]}"
          f"{', potential pairs of the bond range dropped' if t.potential_pairs == 'drop' else ''}, bonds/sphere {t.coordination:.2f}, strain rate {p.strain_rate:g}/s"
          f"{'' if p.strain_rate_source is None else ' (' + p.strain_rate_source + ')'}"
          f"{'' if p.fast_start == 1 else f', {p.fast_start:g}x that until {t.fast_start_end()} (fast start' + ('' if p.fast_start_source is None else ', ' + p.fast_start_source) + ')'}"
          f"{'' if p.damping_frame == 'absolute' else f', damping {p.damping:g} of the velocity fluctuation ({p.damping_frame})'}"
          f", output {out}", flush=True)
    res = scene.run(t, max_steps)
    return res
