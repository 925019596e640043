"""Calibration of the micro-parameters to the lab table, by the model's scaling rather than brute force.

Fixed by the paper: R, nu_c (poisson), mu (friction angle), density. Free: Ec (young), T (tensile_strength),
C (cohesion, held at a fixed ratio C/T) and one shape parameter of the model that sets the strength ratio
(e.g. confinement_factor). The model is elastic-brittle-frictional, so at fixed shape and C/T:
  - the macroscopic modulus is proportional to Ec (E = e(shape) Ec);
  - both strengths are proportional to T (fc' = a(shape) T, ft = b(shape) T), and fc'/ft = a/b depends on the
    shape alone.
Hence: (1) the shape parameter is solved for the grade's fc'/ft with scipy.optimize.brentq on runs at a
reference (Ec0, T0) that all grades share; (2) T and Ec follow by one scaling each; (3) the final set is run over
the seeds and its errors reported; (4) with Setup.refine > 0, while an error exceeds Setup.tol_pct, steps (1)-(3)
are repeated with the last set as the reference scale. The scaling is exact only in the model's static limit:
at the balanced preset's rate the ratio fc'/ft moves by a few % between reference scales (C30, session 4: 28.6
at the reference, 27.0 at the scaled set), so a shape solved at the answer's own scale is the fixed point.
Every run's result is kept as a JSON file under calibration/runs/ (keyed by all its parameters), so an
interrupted calibration resumes without redoing runs.
"""
import dataclasses
import hashlib
import itertools
import json
import math
import os
import statistics
import signal
import subprocess
import tempfile
import time

from . import output, params as P

HERE = os.path.dirname(os.path.abspath(__file__))
CAL_DIR = os.path.join(os.path.dirname(os.path.dirname(HERE)), "calibration")


def targets(grade, path=None):
    with open(path or os.path.join(CAL_DIR, "targets.json")) as f:
        d = json.load(f)
    if grade not in d["grades"]:
        raise P.ParamError(f"unknown grade {grade!r}; the targets have {sorted(d['grades'])}")
    g = dict(d["grades"][grade])
    g.setdefault("E_GPa", 4.7 * g["fc_MPa"] ** 0.5)  # ACI 318: 4700 sqrt(fc') MPa
    return g


def run_key(fields):
    s = json.dumps(fields, sort_keys=True)
    return hashlib.sha1(s.encode()).hexdigest()[:16]


def kept_one(fields, runs_dir):
    """run_one's kept result for these fields, or None: runs nothing."""
    path = os.path.join(runs_dir, run_key(fields) + ".json")
    if not os.path.isfile(path):
        return None
    with open(path) as f:
        return json.load(f)["result"]


def run_one(fields, runs_dir):
    """One test with these Params fields (its result cached in runs_dir); returns the summary's measures."""
    kept = kept_one(fields, runs_dir)
    if kept is not None:
        return kept
    os.makedirs(runs_dir, exist_ok=True)
    path = os.path.join(runs_dir, run_key(fields) + ".json")
    from . import scene

    t0 = time.time()
    # the fields say everything (material, model, loading): no calibration/<grade>.json may fill in the rest
    # without fast_start in the fields, a constant rate (the runs kept in calibration/runs/ were made so), and without
    # fast_start_until, Params' default end (not a preset's)
    t = scene.build(plots=False, progress=False, verbose=False, calibration=P.PROVISIONAL_NAME,
                    **dict({"fast_start": 1.0, "fast_start_until": P.Params.fast_start_until}, **fields))
    s = scene.run(t)
    res = {k: s.get(k) for k in ("fc_MPa", "ft_MPa", "E_GPa", "eps_peak", "steps", "wall_s", "n_particles", "stop_reason",
                                 "bonds_broken_tension", "bonds_broken_shear", "coordination", "porosity")}
    if fields.get("fast_start", 1.0) > 1:  # where it ended
        res.update({k: s.get(k) for k in ("fast_start_end_strain", "fast_start_strain_per_transit")})
    res["wall_total_s"] = time.time() - t0
    res["threads"] = __import__("yade").O.numThreads  # scripts/calibrate.py runs one (OMP_NUM_THREADS=1 unless set)
    output.write_json(path, {"fields": fields, "result": res})
    return res


def run_many(fields_list, runs_dir, jobs=1):
    """run_one of each of fields_list, in its order. With jobs > 1 the runs not kept yet are first made by up to `jobs`
    worker processes at once, each one run of one thread unless OMP_NUM_THREADS says otherwise (/usr/bin/python3 -c,
    booting the build this process boots): a 2-core machine makes a calibration's runs two at a time. A worker that
    fails stops no other; the runs made are kept, then a RuntimeError names each failed run and its error's last line."""
    if not (isinstance(jobs, int) and jobs >= 1):
        raise P.ParamError(f"jobs {jobs!r}: the number of runs at once, an integer >= 1")
    todo = list({run_key(f): f for f in fields_list if kept_one(f, runs_dir) is None}.values()) if jobs > 1 else []
    if len(todo) > 1:
        _run_in_workers(todo, runs_dir, jobs)
    return [run_one(f, runs_dir) for f in fields_list]


def _run_in_workers(todo, runs_dir, jobs):
    # one process per run, at most `jobs` at once; each keeps its run in runs_dir (run_one), so the caller reads them back.
    # A worker boots the build this process boots and dies with this process (distributed.die_with_parent: killed,
    # interrupted or failed, no worker runs on); it is stopped with its own children (a packing being grown)
    from . import boot, distributed

    code = boot.child_code("import json; from yade_concrete import calibrate; calibrate.run_one(json.loads(sys.argv[1]), sys.argv[2])")
    env = dict(os.environ, OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "1"))
    pending, running, failed = list(todo), [], []
    try:
        while pending or running:
            while pending and len(running) < jobs:
                f, err = pending.pop(0), tempfile.TemporaryFile(mode="w+")
                running.append((f, err, subprocess.Popen(["/usr/bin/python3", "-c", code, json.dumps(f), runs_dir], stdout=subprocess.DEVNULL,
                                                         stderr=err, env=env, preexec_fn=distributed.die_with_parent)))
            time.sleep(0.2)
            for job in [j for j in running if j[2].poll() is not None]:
                running.remove(job)
                f, err, proc = job
                if proc.returncode != 0:
                    err.seek(0)
                    last = ([line.strip() for line in err if line.strip()] or [f"exit status {proc.returncode}"])[-1]
                    failed.append(f"{f.get('test')} seed {f.get('seed')} (run {run_key(f)}): {last}")
                err.close()
    finally:
        for _, err, proc in running:  # interrupted: stop the workers still running and their children (their runs are not kept)
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            proc.wait()
            err.close()
    if failed:
        raise RuntimeError(f"{len(failed)} of {len(todo)} runs failed (the others are kept in {runs_dir}):\n  " + "\n  ".join(failed))


@dataclasses.dataclass
class Setup:
    """What a calibration holds fixed: resolution, seeds, model options, C/T, and the reference scale."""
    n: int = 2000  # the balanced preset's resolution: fc' within 2 % of the accurate reference (bench/README.md); n 800 is ~10 % low
    seeds: tuple = (1, 2, 3)
    shape_seeds: tuple = None  # seeds of the shape solve and of the scaling run (None: all seeds)
    model: dict = dataclasses.field(default_factory=dict)  # law options (Params fields), e.g. confinement_signed
    shape: str = None  # the Params field solved for fc'/ft (None: the model has no free shape)
    bracket: tuple = None  # (lo, hi) of the shape parameter
    cohesion_over_tensile: float = 1.0
    young0: float = 30e9
    tensile0: float = 10e6
    runs_dir: str = os.path.join(CAL_DIR, "runs")
    refine: int = 0  # extra rounds of (shape, scaling, final set) at the last set's scale while an error exceeds tol_pct
    tol_pct: float = 2.0  # the goal on |error| of fc' and ft
    ledger: dict = None  # run key -> its simulation wall time, of every run a calibration used (calibrate() sets it)
    refine_bracket: tuple = None  # (lo, hi) of the shape in the refinement rounds (None: bracket)
    platen_friction: float = None  # compression platens [deg] (None: Params' default, 30, and not in the run keys); splitting unchanged
    rate_factor: float = None  # both tests at this multiple of the balanced preset's rate (None: 1, and not in the run keys)
    rate_basis_n: int = None  # the n the model's own rates hold at (None: n); at another n they are scaled by the size rule, as params.resolve scales a grade's
    validate_n: int = None  # with validate: the grade run at this n instead of its calibration's (validation_key's "_n<N>")
    jobs: int = 1  # runs at once, each a process of one thread (run_many); not in the run keys
    measure_only: bool = False  # the reference set (young0, tensile0, the model as given) measured on the seeds and kept as it is: no scaling, no refinement

    def fields(self, test, seed, young, tensile, shape_value=None):
        # the loading of the balanced preset, pinned in the fields (and so in the run keys of calibration/runs/), its
        # rate scaled to n as a run of the calibrated grade at n will be (params.size_scaled_rate; n 2000: unchanged).
        # A model with its own damping (damping_frame, damping) gets that frame's balanced preset (params.PRESET_FRAME),
        # the loading a run of the grade at that damping gets; the model's fields win over the preset's
        frame = self.model.get("damping_frame", P.Params.damping_frame)
        alpha = self.model.get("damping", P.Params.damping)
        pf = P.preset_fields("balanced", test, frame)
        loading = {k: v for k, v in pf.items() if k != "n" and k not in P.FAST_START_FIELDS}  # at a constant rate (run_one)
        loading["strain_rate"] = P.size_scaled_rate(pf["strain_rate"], pf["n"], self.n, test, frame, alpha)
        f = dict(test=test, grade="C25", n=self.n, seed=seed, young=young, tensile_strength=tensile,
                 cohesion=self.cohesion_over_tensile * tensile)
        f.update(loading)
        own = P.for_test(self.model, test)  # a rate of the model's own (e.g. {"brazilian": {"strain_rate": 0.5}}) wins, at another n scaled
        if "strain_rate" in own and self.rate_basis_n is not None:
            own["strain_rate"] = P.size_scaled_rate(own["strain_rate"], self.rate_basis_n, self.n, test, frame, alpha)
        f.update(own)
        if self.rate_factor is not None:
            f["strain_rate"] *= self.rate_factor
        if self.shape:
            f[self.shape] = shape_value
        if self.platen_friction is not None and test == "compression":
            f["platen_friction"] = self.platen_friction
        return f


def measure(setup, young, tensile, shape_value=None, seeds=None):
    """Mean (and per-seed) fc', ft, E of both tests at this material."""
    out = {"fc": [], "ft": [], "E": [], "wall": 0.0, "runs": 0}
    pairs = [tuple(setup.fields(t, s, young, tensile, shape_value) for t in ("compression", "brazilian")) for s in seeds or setup.seeds]
    done = run_many([f for pair in pairs for f in pair], setup.runs_dir, setup.jobs)
    for (fc, fb), c, b in zip(pairs, done[0::2], done[1::2]):
        if setup.ledger is not None:
            setup.ledger.update({run_key(fc): c["wall_s"], run_key(fb): b["wall_s"]})
        out["fc"].append(c["fc_MPa"])
        out["E"].append(c["E_GPa"])
        out["ft"].append(b["ft_MPa"])
        out["wall"] += c["wall_s"] + b["wall_s"]
        out["runs"] += 2
    for k in ("fc", "ft", "E"):
        v = out[k]
        out[k + "_mean"] = statistics.mean(v)
        out[k + "_spread_pct"] = 100 * statistics.stdev(v) / statistics.mean(v) if len(v) > 1 else None
    out["ratio_mean"] = out["fc_mean"] / out["ft_mean"]
    return out


def solve_shape(setup, ratio_target):
    """The shape value whose fc'/ft (mean over setup.shape_seeds, reference scale) is the target:
    scipy.optimize.brentq. The mean over seeds, not one seed: a seed's noise (several % at N 800) would move
    the root by more than the 2 % goal."""
    from scipy.optimize import brentq

    seeds = setup.shape_seeds or setup.seeds
    evals = {}

    def f(x):
        evals[x] = measure(setup, setup.young0, setup.tensile0, x, seeds)["ratio_mean"] - ratio_target
        return evals[x]

    lo, hi = setup.bracket
    flo, fhi = f(lo), f(hi)
    if flo * fhi > 0:
        raise RuntimeError(f"fc'/ft over {setup.shape} in [{lo}, {hi}] is {flo + ratio_target:.2f} .. {fhi + ratio_target:.2f}: "
                           f"the target {ratio_target:.2f} is not bracketed")
    # one seed is noisy at the few-% level: a finer root than 1 % of the bracket buys nothing. Where the mean over
    # the seeds is itself noisy in the shape (C30: fc'/ft jumps by +-5 % between shapes 0.003 apart, near the
    # runaway), brentq may not converge: then the evaluated shape closest to the target is taken
    root, info = brentq(f, lo, hi, xtol=1e-2 * (hi - lo), rtol=1e-3, maxiter=10, full_output=True, disp=False)
    return root if info.converged else min(evals, key=lambda x: abs(evals[x]))


def scale_material(young0, tensile0, E0, fc0, ft0, E_target, fc_target, ft_target):
    """(young, tensile_strength) from one measurement (E0, fc0, ft0) at (young0, tensile0), by the model's scaling:
    E = e young, so young = young0 E_target / E0; fc' = a T and ft = b T, so T minimises the relative errors
    (a T / fc_t - 1)^2 + (b T / ft_t - 1)^2, i.e. T = (a/fc_t + b/ft_t) / (a^2/fc_t^2 + b^2/ft_t^2)."""
    if not all(v > 0 for v in (young0, tensile0, E0, fc0, ft0, E_target, fc_target, ft_target)):
        raise ValueError(f"scale_material needs positive values, got {(young0, tensile0, E0, fc0, ft0, E_target, fc_target, ft_target)}")
    a, b = fc0 / tensile0, ft0 / tensile0
    tensile = (a / fc_target + b / ft_target) / (a**2 / fc_target**2 + b**2 / ft_target**2)
    return young0 * E_target / E0, tensile


def _scaled_set(base, pred, shape):
    """The set at `shape` from the means `pred` predicted there at base's material: T by scale_material's least squares,
    Ec by E, and the means those give (predict_set, step_set)."""
    mat, tg = base["material"], base["target"]
    young, tensile = scale_material(mat["young"], mat["tensile_strength"], pred["E"], pred["fc"], pred["ft"], tg["E_GPa"], tg["fc_MPa"], tg["ft_MPa"])
    k = tensile / mat["tensile_strength"]
    return {"shape": shape, "young": young, "tensile_strength": tensile,
            "predicted": {"fc": pred["fc"] * k, "ft": pred["ft"] * k, "E": pred["E"] * young / mat["young"]}}


def predict_set(base, at0, at1, shape):
    """A grade's set predicted for a changed model (e.g. another damping) from two short measurements, without a solve.

    base: the grade's calibration (a <grade>.json) on many seeds; at0, at1: the changed model at base's material and at
    two values of the shape parameter `shape`, each on a few of base's seeds (their <grade>.json). The fc'/ft of the
    few seeds' means is interpolated linearly in the shape to the target, corrected to all of base's seeds by base's
    own ratio (all seeds / the few, same packings); the strengths and E are interpolated there, T follows by
    scale_material's least squares and Ec by E. Returns {shape, young, tensile_strength, predicted: {fc, ft, E} at the
    new set}."""
    seeds = at0["resolution"]["seeds"]
    if at1["resolution"]["seeds"] != seeds or not set(seeds) <= set(base["resolution"]["seeds"]):
        raise ValueError(f"predict_set: both measurements need the same seeds, all among the base's: {seeds}, {at1['resolution']['seeds']}")
    if at0["material"] != at1["material"] or at0["material"]["young"] != base["material"]["young"] \
            or at0["material"]["tensile_strength"] != base["material"]["tensile_strength"]:
        raise ValueError("predict_set: both measurements need the base's material (only the shape and the model's options differ)")
    idx = [base["resolution"]["seeds"].index(x) for x in seeds]

    def few(d, k, from_base=False):
        v = d["per_seed"][k]
        return statistics.mean([v[i] for i in idx] if from_base else v)

    corr = {k: base["achieved"][k] / few(base, k, True) for k in ("fc", "ft", "E")}
    x0, x1 = at0["model"][shape], at1["model"][shape]
    r0, r1 = few(at0, "fc") / few(at0, "ft"), few(at1, "fc") / few(at1, "ft")
    if x0 == x1 or r0 == r1:
        raise ValueError(f"predict_set: the two measurements need different {shape} and fc'/ft, got {x0}, {x1} and {r0}, {r1}")
    tg = base["target"]
    w = (tg["fc_over_ft"] * corr["ft"] / corr["fc"] - r0) / (r1 - r0)
    pred = {k: ((1 - w) * few(at0, k) + w * few(at1, k)) * corr[k] for k in ("fc", "ft", "E")}
    return _scaled_set(base, pred, x0 + w * (x1 - x0))


def step_set(base, at0, at1, shape):
    """A grade's set stepped from its own many-seed calibration `base` toward the lab's fc'/ft, by the slope of two
    short measurements: one secant (Newton) step in the shape parameter, without a solve.

    base: the grade's <grade>.json of a model, which missed the lab's fc'/ft (its scaling moved T only); at0, at1: the
    same model (all fields but `shape` equal to base's) at two values of `shape`, on the same few seeds and at one
    material (any: only their slopes are used). Each of fc', ft and E is taken log-linear in the shape,
    ln q = ln q_base + s_q (x - x_base) with s_q = ln(q1/q0) / (x1 - x0), so fc'/ft has the slope s_fc - s_ft; the step
    goes to the shape where fc'/ft is the target's, the three means follow there, T by scale_material's least squares and
    Ec by E. Returns {shape, young, tensile_strength, predicted: {fc, ft, E} at the new set}."""
    seeds = at0["resolution"]["seeds"]
    if at1["resolution"]["seeds"] != seeds or at0["material"] != at1["material"]:
        raise ValueError(f"step_set: both measurements need the same seeds and material: seeds {seeds}, {at1['resolution']['seeds']}")
    held = [{k: v for k, v in d["model"].items() if k != shape} for d in (base, at0, at1)]
    if held[1] != held[0] or held[2] != held[0]:
        raise ValueError(f"step_set: the measurements need the base's model but for {shape}: base {held[0]}, {held[1]}, {held[2]}")
    x0, x1, xb = at0["model"][shape], at1["model"][shape], base["model"][shape]
    mean = {k: (statistics.mean(at0["per_seed"][k]), statistics.mean(at1["per_seed"][k])) for k in ("fc", "ft", "E")}
    if x0 == x1 or not all(v > 0 for pair in mean.values() for v in pair):
        raise ValueError(f"step_set: the two measurements need different {shape} and positive means, got {x0}, {x1} and {mean}")
    slope = {k: math.log(q1 / q0) / (x1 - x0) for k, (q0, q1) in mean.items()}
    if slope["fc"] == slope["ft"]:
        raise ValueError(f"step_set: fc'/ft does not change with {shape} between {x0} and {x1}")
    tg, ach = base["target"], base["achieved"]
    dx = math.log(tg["fc_over_ft"] * ach["ft"] / ach["fc"]) / (slope["fc"] - slope["ft"])
    pred = {k: ach[k] * math.exp(slope[k] * dx) for k in ("fc", "ft", "E")}
    return _scaled_set(base, pred, xb + dx)


def transfer_set(base, ref_base, ref_at, shape):
    """A grade's set for another model or n, carried over from another grade's two calibrations, without a measurement.

    base: the grade's <grade>.json; ref_base: the reference grade's calibration of the same model at the same n (all
    fields but `shape` equal to base's); ref_at: the reference grade calibrated again at the new model or n (e.g. n
    10000). The grade is taken to move as the reference did: the shape by the reference's difference, Ec and T by its
    ratios, the model and seeds (with each test's rate) the reference's at the new n. The means expected there are
    base's, each times the reference's ratio of its achieved means (so base's own errors are carried over). Returns
    {shape, young, tensile_strength, model, n, seeds, predicted: {fc, ft, E}}."""
    held = [{k: v for k, v in d["model"].items() if k != shape} for d in (base, ref_base)]
    if held[0] != held[1] or base["resolution"]["n"] != ref_base["resolution"]["n"]:
        raise ValueError(f"transfer_set: the reference's calibration needs the grade's model but for {shape}, at its n: "
                         f"{held[0]} at n {base['resolution']['n']}, reference {held[1]} at n {ref_base['resolution']['n']}")
    if not all(shape in d["model"] for d in (base, ref_base, ref_at)):
        raise ValueError(f"transfer_set: all three calibrations need a {shape}")
    mb, m0, m1 = (d["material"] for d in (base, ref_base, ref_at))
    if not all(m[k] > 0 for m in (mb, m0, m1) for k in ("young", "tensile_strength")):
        raise ValueError(f"transfer_set: Ec and T must be positive, got {[(m['young'], m['tensile_strength']) for m in (mb, m0, m1)]}")
    s = base["model"][shape] + ref_at["model"][shape] - ref_base["model"][shape]
    return {"shape": s, "young": mb["young"] * m1["young"] / m0["young"],
            "tensile_strength": mb["tensile_strength"] * m1["tensile_strength"] / m0["tensile_strength"],
            "model": dict(ref_at["model"], **{shape: s}), "n": ref_at["resolution"]["n"], "seeds": list(ref_at["resolution"]["seeds"]),
            "predicted": {k: base["achieved"][k] * ref_at["achieved"][k] / ref_base["achieved"][k] for k in ("fc", "ft", "E")}}


def _round(setup, young0, tensile0, tg, E_t, ratio_t, bracket):
    """One round at the reference scale (young0, tensile0): shape (in bracket), scaling, final set. Returns
    (shape, young, tensile, final measurement, scaled, reference): scaled is False when the reference set was the answer;
    reference is the reference set's measurement when it was made on all the seeds (else None)."""
    ref_setup = dataclasses.replace(setup, young0=young0, tensile0=tensile0, bracket=bracket)
    shape = solve_shape(ref_setup, ratio_t) if setup.shape else None
    ref = measure(setup, young0, tensile0, shape, setup.shape_seeds or setup.seeds)
    if setup.measure_only:
        return shape, young0, tensile0, ref, False, None
    on_all = setup.shape_seeds is None or tuple(setup.shape_seeds) == tuple(setup.seeds)
    if on_all and _within(_errors(ref, tg, E_t), setup.tol_pct):
        # the reference set itself meets the goal on all the seeds: it is the answer. Scaling it by a factor near 1
        # would only draw the seed noise again (near C30's runaway, beta 1.1333 -> 1.136 moved one seed's fc' by -10 %)
        return shape, young0, tensile0, ref, False, None
    young, tensile = scale_material(young0, tensile0, ref["E_mean"], ref["fc_mean"], ref["ft_mean"], E_t, tg["fc_MPa"], tg["ft_MPa"])
    return shape, young, tensile, measure(setup, young, tensile, shape), True, ref if on_all else None


def _errors(fin, tg, E_t):
    return {k: 100 * (fin[k + "_mean"] - t) / t for k, t in (("fc", tg["fc_MPa"]), ("ft", tg["ft_MPa"]), ("E", E_t))}


E_TOL_PCT = 5.0  # issue 6: E within 5 %


def _strength_miss(err):
    return max(abs(err["fc"]), abs(err["ft"]))


def _within(err, tol_pct):
    return _strength_miss(err) <= tol_pct and abs(err["E"]) <= E_TOL_PCT


def calibrate(grade, setup, E_target=None):
    """Calibrated parameters of one grade, its achieved values over the seeds and their errors."""
    t0 = time.time()
    tg = targets(grade)
    E_t = E_target or tg["E_GPa"]
    ratio_t = tg["fc_MPa"] / tg["ft_MPa"]
    young0, tensile0 = setup.young0, setup.tensile0
    setup = dataclasses.replace(setup, ledger={})
    rounds, best = [], None
    for i in range(1 + max(0, setup.refine)):
        bracket = setup.bracket if i == 0 else (setup.refine_bracket or setup.bracket)
        shape, young, tensile, fin, scaled, ref = _round(setup, young0, tensile0, tg, E_t, ratio_t, bracket)
        err = _errors(fin, tg, E_t)
        rounds.append({"young0": young0, "tensile0": tensile0, "bracket": list(bracket) if bracket else None, "shape": shape,
                       "young": young, "tensile_strength": tensile, "error_pct": err, "fc_over_ft": fin["ratio_mean"], "scaled": scaled}
                      | ({"reference_error_pct": _errors(ref, tg, E_t)} if ref else {}))
        if setup.measure_only or _within(err, setup.tol_pct):
            break
        # no set met the goal yet: the best measured on all the seeds so far, by the larger strength error (the scaling is
        # exact only in the static limit: at n 10000 a 0.6 % step of T moved fc' by +1.8 %, session 28)
        cands = [(_strength_miss(rounds[-1]["reference_error_pct"]), (young0, tensile0, ref, i))] if ref else []
        for miss, cand in cands + [(_strength_miss(err), (young, tensile, fin, None))]:
            if best is None or miss <= best[0]:
                best = (miss, shape) + cand
        young0, tensile0 = young, tensile
    kept_ref = None
    if not (setup.measure_only or _within(err, setup.tol_pct)) and best[4] is not fin:
        _, shape, young, tensile, fin, kept_ref = best  # an earlier set (a reference, or another round's scaled set) missed by less
        err, scaled = _errors(fin, tg, E_t), kept_ref is None
    material = dict(young=young, tensile_strength=tensile, cohesion=setup.cohesion_over_tensile * tensile,
                    poisson=P.COMMON["poisson"], friction_angle=P.COMMON["friction_angle"], density=P.COMMON["density"])
    model = dict(setup.model)
    if setup.shape:
        model[setup.shape] = shape
    return {
        "grade": grade,
        "target": {"fc_MPa": tg["fc_MPa"], "ft_MPa": tg["ft_MPa"], "E_GPa": E_t, "fc_over_ft": ratio_t},
        "material": material,
        "model": model,
        "resolution": {"n": setup.n, "radius_m": 2e-3, "seeds": list(setup.seeds)},
        "achieved": {k: fin[k + "_mean"] for k in ("fc", "ft", "E")} | {"fc_over_ft": fin["ratio_mean"]},
        "per_seed": {k: fin[k] for k in ("fc", "ft", "E")},
        "seed_spread_pct": {k: fin[k + "_spread_pct"] for k in ("fc", "ft", "E")},
        "error_pct": err,
        "rounds": rounds,
        "runs": len(setup.ledger),  # every run used: shape solves, references, final sets of all rounds
        "runs_wall_s": sum(setup.ledger.values()),  # their simulations' own wall time (single-threaded)
        "wall_s": time.time() - t0,  # this call's wall time (less where runs came from calibration/runs/)
        "method": ("shape by brentq on the mean fc'/ft over the shape seeds, " if setup.shape else "the model held as given (no shape solved), ")
                  + ("Ec and T as given, measured only (no scaling): a measurement, not a calibration" if setup.measure_only else
                     "Ec and T by scaling of their mean, final set over the seeds" if scaled else
                     f"Ec and T of round {kept_ref + 1}'s reference set: no set met the goal and its scaled set missed by more"
                     if kept_ref is not None else
                     "Ec and T as given: their reference set met the goal on all the seeds, so it was kept (no scaled set)")
                  + ("; repeated at the last set's scale while |error| > tol_pct" if setup.refine and not setup.measure_only else ""),
    }


def validation_key(platen_friction=None, rate_factor=None, n=None):
    """Where a <grade>.json keeps a validation: "validation", or against other compression platens
    "validation_platen_friction_<deg>" (e.g. frictionless: validation_platen_friction_0), or at another multiple of the
    calibrated rates "validation_rate_factor_<f>" (both: validation_platen_friction_<deg>_rate_factor_<f>), or at
    another resolution than the calibration's "validation_n<N>" (first: validation_n10000_rate_factor_0.5)."""
    key = "validation" + ("" if n is None else f"_n{n:d}") + ("" if platen_friction is None else f"_platen_friction_{platen_friction:g}")
    return key + ("" if rate_factor is None else f"_rate_factor_{rate_factor:g}")


def validation_name(key):
    """A validation's name in validation_md's table, from its validation_key: 'validation', 'platens 0 deg', 'rate x 0.25',
    'n 10000'."""
    m = P.VALIDATION_KEY.fullmatch(key)
    if not m:
        raise ValueError(f"validation_name: {key!r} is not a validation_key")
    return ", ".join(([f"n {m[1]}"] if m[1] else []) + ([f"platens {m[2]} deg"] if m[2] else []) + ([f"rate x {m[3]}"] if m[3] else [])) or "validation"


def paired_change(result, v):
    """Per-seed change of validation v against result's own runs on the same seeds (v's seeds all among result's: the
    same packings, so the seed noise cancels): {k: (mean %, standard error %)} for fc', ft, E; None if a seed is not
    among result's or fewer than two."""
    d = _paired_pct(result, v)
    return None if d is None or len(v["seeds"]) < 2 else _mean_se(d)


def _paired_pct(result, v):
    # {k: [% change of each of v's seeds against result's run on that seed]}, None if a seed is not among result's
    seeds = result["resolution"]["seeds"]
    if not set(v["seeds"]) <= set(seeds):
        return None
    return {k: [100 * (x / result["per_seed"][k][seeds.index(s)] - 1) for s, x in zip(v["seeds"], v["per_seed"][k])] for k in ("fc", "ft", "E")}


def _mean_se(d):
    return {k: (statistics.mean(x), statistics.stdev(x) / math.sqrt(len(x))) for k, x in d.items()}


def paired_pooled(results, key):
    """paired_change of validation `key` over several grades at once: every grade's per-seed changes in one sample (a
    loading's effect, e.g. a rate factor, measured on all the pairs). Returns ({k: (mean %, standard error %)}, pairs),
    or None with fewer than two grades paired."""
    ds = [d for d in (_paired_pct(r, r[key]) for r in results if r.get(key, {}).get("paired_pct")) if d]
    if len(ds) < 2:
        return None
    pooled = {k: [x for d in ds for x in d[k]] for k in ("fc", "ft", "E")}
    return _mean_se(pooled), len(pooled["fc"])


def paired_text(p):
    """A paired change (paired_change, paired_between) in words: "fc' +1.1 % ± 1.8 %, ft ..., E ..."."""
    return ", ".join(f"{n} {p[k][0]:+.1f} % ± {p[k][1]:.1f} %" for k, n in (("fc", "fc'"), ("ft", "ft"), ("E", "E")))


def rescaled_set(base, key):
    """A grade's set moved to the loading of its validation `key` (e.g. validation_rate_factor_0.5: both tests at half
    the calibrated rates), without a solve: the calibration's means over all its seeds moved by the validation's paired
    change (paired_change, on the seeds both ran), T by scale_material's least squares and Ec by E (_scaled_set), the
    model's shape unchanged. A rate factor goes into the model as each test's own rate (params.for_test), the rate the
    validation ran. Returns {young, tensile_strength, predicted: {fc, ft, E}, model, paired}."""
    m = P.VALIDATION_KEY.fullmatch(key)
    if not m or key not in base:
        raise ValueError(f"rescaled_set: {base.get('grade')} has no validation {key!r}; it has {sorted(k for k in base if k.startswith('validation'))}")
    if m[1] is not None:
        raise ValueError(f"rescaled_set: {key!r} ran at another resolution, with other packings: a set is calibrated at its own n; only a rate factor moves a set")
    if m[2] is not None:
        raise ValueError(f"rescaled_set: {key!r} changes the platens, which are the lab's (30 deg) in a calibration; only a rate factor moves a set")
    p = paired_change(base, base[key])
    if p is None:
        raise ValueError(f"rescaled_set: {key!r} of {base.get('grade')} has fewer than two of the calibration's seeds to pair")
    pred = {k: base["achieved"][k] * (1 + p[k][0] / 100) for k in ("fc", "ft", "E")}
    r = _scaled_set(base, pred, None)
    model = dict(base["model"])
    if m[3] is not None:
        setup, mat = _grade_setup(base), base["material"]
        for t in P.TESTS:
            rate = setup.fields(t, base["resolution"]["seeds"][0], mat["young"], mat["tensile_strength"])["strain_rate"] * float(m[3])
            model[t] = dict(model.get(t, {}), strain_rate=rate)
    return {"young": r["young"], "tensile_strength": r["tensile_strength"], "predicted": r["predicted"], "model": model, "paired": p}


def paired_between(v0, v1):
    """Per-seed change of validation v1 against validation v0 (e.g. two rate factors) on the seeds both ran:
    paired_change with v0 in the place of the calibration, plus "seeds"; None if they share fewer than two seeds."""
    seeds = [s for s in v0["seeds"] if s in v1["seeds"]]
    pick = lambda v: {k: [v["per_seed"][k][v["seeds"].index(s)] for s in seeds] for k in ("fc", "ft", "E")}
    out = paired_change({"resolution": {"seeds": seeds}, "per_seed": pick(v0)}, {"seeds": seeds, "per_seed": pick(v1)})
    return None if out is None else dict(out, seeds=seeds)


def _grade_setup(result, setup=None):
    # the grade's whole model (its shape value included) held fixed at its calibration's n, or at setup.validate_n with its
    # own rates scaled to that n; runs_dir, platens and the rest from setup
    mat, n0 = result["material"], result["resolution"]["n"]
    setup = setup or Setup()
    return dataclasses.replace(setup, model=dict(result["model"]), shape=None, bracket=None, n=setup.validate_n or n0, rate_basis_n=n0,
                               cohesion_over_tensile=mat["cohesion"] / mat["tensile_strength"])


def validated_n(result, setup):
    """The n of a validation of result with setup that differs from the calibration's (its validation_key's n), else None."""
    n = setup.validate_n if setup is not None else None
    return None if n in (None, result["resolution"]["n"]) else n


def kept_run(result, test, seed, platen_friction=None, runs_dir=None):
    """The kept run (calibration/runs/) of a grade's set: one test, one seed, compression platens platen_friction
    (None: as calibrated). Runs nothing; a run not kept is a LookupError that names the command that makes it."""
    setup = _grade_setup(result, Setup(platen_friction=platen_friction, runs_dir=runs_dir or Setup.runs_dir))
    mat = result["material"]
    path = os.path.join(setup.runs_dir, run_key(setup.fields(test, seed, mat["young"], mat["tensile_strength"])) + ".json")
    if not os.path.isfile(path):
        pf = "" if platen_friction is None else f" --platen-friction {platen_friction:g}"
        raise LookupError(f"no kept {test} run of {result['grade']} seed {seed}{pf}: "
                          f"/usr/bin/python3 scripts/calibrate.py --grades {result['grade']} --validate {seed}{pf}")
    with open(path) as f:
        return json.load(f)["result"]


def validate(result, seeds, setup=None):
    """The calibrated set of `result` (a <grade>.json) run on other packing seeds than it was solved on (an
    out-of-sample check of the match), or with setup.platen_friction on other compression platens.
    With other platens or setup.rate_factor, on seeds among the calibration's at its n, it adds "paired_pct" (paired_change);
    at another n (setup.validate_n: other packings) it pairs with nothing, and paired_between pairs two such validations.
    Returns {"seeds", "per_seed", "achieved", "error_pct", "seed_spread_pct", "runs_wall_s"[, "paired_pct"]}."""
    mat = result["material"]
    fin = measure(_grade_setup(result, setup), mat["young"], mat["tensile_strength"], None, tuple(seeds))
    tg = result["target"]
    v = {"seeds": list(seeds), "per_seed": {k: fin[k] for k in ("fc", "ft", "E")},
         "achieved": {k: fin[k + "_mean"] for k in ("fc", "ft", "E")} | {"fc_over_ft": fin["ratio_mean"]},
         "error_pct": _errors(fin, tg, tg["E_GPa"]), "seed_spread_pct": {k: fin[k + "_spread_pct"] for k in ("fc", "ft", "E")},
         "runs_wall_s": fin["wall"]}
    if setup is not None and (setup.platen_friction is not None or setup.rate_factor is not None) and validated_n(result, setup) is None:
        paired = paired_change(result, v)
        if paired:
            v["paired_pct"] = paired
    return v


def _spread(x):
    return "-" if x is None else f"{x:.1f}"  # one seed: no spread


def validation_md(results, command, key="validation"):
    """Calibration seeds against other seeds (or other platens, key = validation_key(pf)): the table of
    calibration/README.md's validation."""
    lines = [f"`{command}`", "",
             "| grade | seeds | fc' target | fc' | err % | spread % | ft target | ft | err % | spread % | E | err % |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        t = r["target"]
        name_v = validation_name(key)
        own = "calibration" + (f", n {r['resolution']['n']}" if P.VALIDATION_KEY.fullmatch(key)[1] else "")
        for name, d in ((own, {"seeds": r["resolution"]["seeds"], **{k: r[k] for k in ("achieved", "error_pct", "seed_spread_pct")}}),
                        (name_v, r.get(key))):
            if not d:
                continue
            a, e, s = d["achieved"], d["error_pct"], d["seed_spread_pct"]
            lines.append(f"| {r['grade']} | {','.join(str(x) for x in d['seeds'])} ({name}) | {t['fc_MPa']:.2f} | {a['fc']:.2f} | {e['fc']:+.1f} | "
                         f"{_spread(s['fc'])} | {t['ft_MPa']:.2f} | {a['ft']:.3f} | {e['ft']:+.1f} | {_spread(s['ft'])} | {a['E']:.1f} | {e['E']:+.1f} |")
    paired = [(r["grade"], r[key]["paired_pct"]) for r in results if r.get(key, {}).get("paired_pct")]
    if paired:
        lines += ["", f"Paired with the calibration's own runs on the same seeds ({validation_name(key)} against as calibrated; mean ± standard error):", ""]
        lines += [f"- {g}: {paired_text(p)}" for g, p in paired]
        pooled = paired_pooled(results, key)
        if pooled:
            lines.append(f"- the {len(paired)} grades pooled ({pooled[1]} pairs): {paired_text(pooled[0])}")
    return "\n".join(lines) + "\n"


def write_grade(result, path=None):
    os.makedirs(os.path.dirname(os.path.abspath(path or CAL_DIR + "/x")), exist_ok=True)
    output.write_json(path or os.path.join(CAL_DIR, f"{result['grade']}.json"), result)


_TABLE_HEAD = ["| grade | fc' target | fc' achieved | err % | spread % | ft target | ft achieved | err % | spread % | E target | E achieved | err % | spread % | model | runs | runs' wall s |",
               "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]


def table_md(results, command, previous=None):
    """The table of calibration/README.md: target, achieved (mean over seeds), error, seed spread per grade.

    previous: the text of a table.md already in the folder; its rows of grades not in `results` come first, each block
    under its own command (so the grades of a folder can be calibrated by one command each)."""
    kept, command0, skip = [], None, {None, "grade", *(r["grade"] for r in results)}
    for line in (previous or "").splitlines():
        grade = line.split("|")[1].strip() if line.startswith("| ") else None
        if line.startswith("`"):
            command0 = line
        elif command0 and grade not in skip:
            kept.append((command0, line))
    lines = []
    for c, rows in itertools.groupby(kept, key=lambda x: x[0]):
        lines += [c, "", *_TABLE_HEAD, *(row for _, row in rows), ""]
    lines += [f"`{command}`", "", *_TABLE_HEAD]
    for r in results:
        t, a, e, s = r["target"], r["achieved"], r["error_pct"], r["seed_spread_pct"]
        lines.append(f"| {r['grade']} | {t['fc_MPa']:.2f} | {a['fc']:.2f} | {e['fc']:+.1f} | {_spread(s['fc'])} | {t['ft_MPa']:.2f} | {a['ft']:.3f} | "
                     f"{e['ft']:+.1f} | {_spread(s['ft'])} | {t['E_GPa']:.1f} | {a['E']:.1f} | {e['E']:+.1f} | {_spread(s['E'])} | "
                     f"{json.dumps(r['model'])} | {r['runs']} | {r.get('runs_wall_s', r['wall_s']):.0f} |")
    return "\n".join(lines) + "\n"
