"""Calibrate the grades to the lab table (issue 6): shape parameter for fc'/ft by brentq, Ec and T by scaling,
the final set over seeds; writes calibration/<grade>.json (which --grade then loads) and calibration/README.md.

    /usr/bin/python3 scripts/calibrate.py --grades C20,C25,C30 --n 800 --seeds 1,2,3 \\
        --model '{"confinement_signed": true}' --shape confinement_factor --bracket 0.5,1.2

Runs are kept in calibration/runs/ (one JSON per run, keyed by its parameters): a stopped calibration resumes.
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "py"))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--grades", default="C20,C25,C30")
    ap.add_argument("--n", type=int, default=None,
                    help="resolution (default 2000: the balanced preset, bench/README.md); with --validate: the grades at this n instead "
                         "of their calibration's, their own rates scaled to it as a run of the grade at n gets them (writes 'validation_nN')")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--shape-seeds", default=None, help="seeds of the shape solve and the scaling run (default: all of --seeds)")
    ap.add_argument("--model", default="{}", help="law options held fixed, as JSON of Params fields")
    ap.add_argument("--shape", default=None, help="the Params field solved for fc'/ft")
    ap.add_argument("--bracket", default=None, help="lo,hi of the shape parameter")
    ap.add_argument("--cohesion-over-tensile", type=float, default=1.0)
    ap.add_argument("--young0", type=float, default=30e9)
    ap.add_argument("--tensile0", type=float, default=10e6)
    ap.add_argument("--refine", type=int, default=0, help="extra rounds at the last set's scale while |error| of fc' or ft > --tol-pct (default 0)")
    ap.add_argument("--refine-bracket", default=None, help="lo,hi of the shape parameter in the refinement rounds (default: --bracket)")
    ap.add_argument("--tol-pct", type=float, default=2.0, help="the goal on |error| of fc' and ft for --refine (default 2)")
    ap.add_argument("--measure", action="store_true",
                    help="measure the set given by --young0, --tensile0 and --model on --seeds and write it as <grade>.json in --out, "
                         "unscaled whatever its errors (a pilot for --predict, or the base of its step at a new n): solves nothing")
    ap.add_argument("--validate", default=None, metavar="SEEDS",
                    help="run the calibrated sets of --grades (read from --out or calibration/) on these other seeds, e.g. 4,5,6: "
                         "writes 'validation' into each <grade>.json and validation.md; solves nothing")
    ap.add_argument("--platen-friction", type=float, default=None, metavar="DEG",
                    help="with --validate: compression platens of this friction (e.g. 0, frictionless; default 30 as calibrated): "
                         "writes 'validation_platen_friction_DEG' (and its .md) instead of 'validation'")
    ap.add_argument("--rate-factor", type=float, default=None, metavar="F",
                    help="with --validate: both tests at F times their calibrated rate (e.g. 0.25, a check that the rate is quasi-static): "
                         "writes 'validation_rate_factor_F' (and its .md); on the calibration's own seeds each run is paired with its kept run")
    ap.add_argument("--paired", default=None, metavar="KEY0,KEY1",
                    help="print each grade's validation KEY1 against KEY0 (two validations of its <grade>.json in --out or calibration/, "
                         "e.g. validation_rate_factor_0.5,validation_rate_factor_0.25), paired seed by seed on the seeds both ran; "
                         "runs nothing, writes nothing")
    ap.add_argument("--rescale", default=None, metavar="KEY",
                    help="print each grade's set moved to the loading of its validation KEY (e.g. validation_rate_factor_0.5) by the "
                         "paired change on the seeds both ran, Ec and T by scaling (calibrate.rescaled_set), and the command that runs it "
                         "on the grade's seeds; runs nothing, writes nothing")
    ap.add_argument("--predict", default=None, metavar="FOLDER0,FOLDER1",
                    help="with --shape: print each grade's set for a changed model (e.g. another damping) predicted from two measurements, "
                         "FOLDER0/<grade>.json and FOLDER1/<grade>.json (or FOLDER/<grade>/<grade>.json; the changed model at calibration/<grade>.json's material, two "
                         "values of --shape, the same few seeds; calibrate.predict_set), and the command that runs it on the grade's seeds; "
                         "runs nothing")
    ap.add_argument("--base", default=None, metavar="FOLDER",
                    help="with --predict: step from FOLDER/<grade>.json, the grade's many-seed calibration of the same model (which missed "
                         "the lab's fc'/ft), with the two measurements' slope in --shape (at any one material; calibrate.step_set), "
                         "instead of interpolating from calibration/<grade>.json")
    ap.add_argument("--transfer", default=None, metavar="FOLDER0,FOLDER1",
                    help="with --reference and --shape: print each grade's set carried over from the reference grade's two calibrations, "
                         "FOLDER0/<reference>.json (with FOLDER0/<grade>.json: the same model and n) and FOLDER1/<reference>.json (another n "
                         "or model): the shape moved by the reference's difference, Ec and T by its ratios (calibrate.transfer_set), and "
                         "the command that calibrates it at FOLDER1's n on the reference's seeds; runs nothing")
    ap.add_argument("--reference", default=None, metavar="GRADE",
                    help="with --transfer: the grade calibrated in both folders (e.g. C25); with --predict and --base: the grade "
                         "whose two measurements in FOLDER0 and FOLDER1 give the slope (default: each grade its own)")
    ap.add_argument("--E-target-GPa", type=float, default=None, help="override ACI 318's 4700 sqrt(fc') MPa (all grades)")
    ap.add_argument("--jobs", type=int, default=1, metavar="N",
                    help="runs at once, each a process of one thread (default 1; a 2-core machine: 2): the same runs and results, "
                         "kept in calibration/runs/ as one at a time makes them")
    ap.add_argument("--out", default=None, help="folder of the <grade>.json results (default calibration/, where --grade loads them)")
    a = ap.parse_args()
    if a.jobs < 1:
        sys.exit(f"calibrate.py: error: --jobs {a.jobs}: the number of runs at once, >= 1")
    if a.measure:
        clash = [f for f, v in (("--validate", a.validate), ("--paired", a.paired), ("--rescale", a.rescale), ("--predict", a.predict),
                                ("--shape", a.shape), ("--refine", a.refine)) if v]
        if clash:
            sys.exit(f"calibrate.py: error: --measure runs the set as given: it does not go with {', '.join(clash)}")
        if not a.out:
            sys.exit("calibrate.py: error: --measure writes a measurement, not a grade: give it an --out folder "
                     "(calibration/ holds the grades --grade loads)")
    # one OpenMP thread per run unless asked otherwise: a run at -j2 sums forces in a varying order and is not repeated
    # bit for bit, while a kept run (calibration/runs/) is the user's -j1 command of its fields, bit for bit
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from yade_concrete import boot

    boot.boot()
    from yade_concrete import calibrate as C, output, params as P

    if a.out:
        os.makedirs(a.out, exist_ok=True)

    try:
        model = json.loads(a.model)
        if not isinstance(model, dict):
            raise ValueError
    except ValueError:
        sys.exit(f"calibrate.py: error: --model must be a JSON object of Params fields, got {a.model!r}")
    def read_grade(g, flag):
        # <grade>.json of --out (or calibration/), for a flag that reads calibrations; a missing or bad file ends the run
        path = os.path.join(a.out or C.CAL_DIR, f"{g}.json")
        try:
            with open(path) as f:
                return path, json.load(f)
        except (OSError, ValueError) as e:
            sys.exit(f"calibrate.py: error: {flag} {g}: {e}")

    if a.paired:
        keys = a.paired.split(",")
        if len(keys) != 2:
            sys.exit(f"calibrate.py: error: --paired takes two validation keys, KEY0,KEY1, got {a.paired!r}")
        for g in a.grades.split(","):
            path, r = read_grade(g, "--paired")
            try:
                v0, v1 = (r[k] for k in keys)
            except KeyError as e:
                sys.exit(f"calibrate.py: error: --paired {g}: {path} has no validation {e}; it has {sorted(k for k in r if k.startswith('validation'))}")
            p = C.paired_between(v0, v1)
            if p is None:
                sys.exit(f"calibrate.py: error: --paired {g}: {keys[0]} and {keys[1]} share fewer than two seeds")
            print(f"{g}: {C.validation_name(keys[1])} against {C.validation_name(keys[0])} on seeds {','.join(map(str, p['seeds']))}: "
                  f"{C.paired_text(p)}", flush=True)
        return
    if a.rescale:
        for g in a.grades.split(","):
            base = read_grade(g, "--rescale")[1]
            try:
                r = C.rescaled_set(base, a.rescale)
            except ValueError as e:
                sys.exit(f"calibrate.py: error: --rescale {g}: {e}")
            pr, res = r["predicted"], base["resolution"]
            print(f"{g}: {C.validation_name(a.rescale)}, paired {C.paired_text(r['paired'])}; young {r['young']!r}, T {r['tensile_strength']!r} "
                  f"(predicted over seeds {res['seeds'][0]}-{res['seeds'][-1]}: fc' {pr['fc']:.2f}, ft {pr['ft']:.3f}, E {pr['E']:.2f}):\n"
                  f"  /usr/bin/python3 scripts/calibrate.py --grades {g} --n {res['n']} --seeds {','.join(map(str, res['seeds']))} "
                  f"--young0 {r['young']!r} --tensile0 {r['tensile_strength']!r} --model '{json.dumps(r['model'], sort_keys=True)}' "
                  f"--out {os.path.join(os.path.relpath(a.out or C.CAL_DIR, os.getcwd()), 'rescaled', g)}", flush=True)
        return
    if a.reference and not (a.transfer or (a.predict and a.base)):
        sys.exit("calibrate.py: error: --reference goes with --transfer (it names the grade calibrated in both folders) "
                 "or with --predict and --base (the grade whose two measurements give the slope)")
    if a.transfer:
        folders = a.transfer.split(",")
        if len(folders) != 2 or not a.shape or not a.reference:
            sys.exit("calibrate.py: error: --transfer takes two folders, FOLDER0,FOLDER1, and goes with --reference (the grade "
                     "calibrated in both) and --shape (the field it moves)")
        for g in a.grades.split(","):
            try:
                base, ref0, ref1 = (json.load(open(os.path.join(d, f"{x}.json"))) for d, x in
                                    ((folders[0], g), (folders[0], a.reference), (folders[1], a.reference)))
                r = C.transfer_set(base, ref0, ref1, a.shape)
            except (OSError, ValueError, KeyError) as e:
                sys.exit(f"calibrate.py: error: --transfer {g}: {e}")
            pr, mat = r["predicted"], base["material"]
            cot = mat["cohesion"] / mat["tensile_strength"]
            model = json.dumps(dict(r["model"], **{a.shape: round(r["shape"], 4)}), sort_keys=True)
            print(f"{g}: {a.shape} {r['shape']:.4f}, young {r['young']:.6g}, T {r['tensile_strength']:.1f} (if it moves as {a.reference} "
                  f"did, over seeds {r['seeds'][0]}-{r['seeds'][-1]}: fc' {pr['fc']:.2f}, ft {pr['ft']:.3f}, E {pr['E']:.2f}):\n"
                  f"  /usr/bin/python3 scripts/calibrate.py --grades {g} --n {r['n']} --seeds {','.join(map(str, r['seeds']))} "
                  f"--young0 {r['young']:.6g} --tensile0 {r['tensile_strength']:.1f}{'' if cot == 1 else f' --cohesion-over-tensile {cot!r}'} "
                  f"--model '{model}' --out {os.path.relpath(folders[1], os.getcwd())}", flush=True)
        return
    if a.base and not a.predict:
        sys.exit("calibrate.py: error: --base goes with --predict (it names the calibration the step starts from)")
    if a.predict:
        folders = a.predict.split(",")
        if len(folders) != 2 or not a.shape:
            sys.exit("calibrate.py: error: --predict takes two folders, FOLDER0,FOLDER1, and goes with --shape (the field they differ in)")
        for g in a.grades.split(","):
            try:
                # FOLDER/<grade>.json, or FOLDER/<grade>/<grade>.json (a calibration run per grade with --out FOLDER/<grade>)
                # the measurements of the slope may be another grade's (--reference): step_set uses only their slopes
                base, at0, at1 = (json.load(open(next((f for f in (os.path.join(d, f"{x}.json"), os.path.join(d, x, f"{x}.json")) if os.path.isfile(f)),
                                                      os.path.join(d, f"{x}.json"))))
                                  for d, x in ((a.base or C.CAL_DIR, g), *((d, a.reference or g) for d in folders)))
                r = (C.step_set if a.base else C.predict_set)(base, at0, at1, a.shape)
            except (OSError, ValueError, KeyError) as e:
                sys.exit(f"calibrate.py: error: --predict {g}: {e}")
            model = json.dumps(dict(at0["model"], **{a.shape: round(r["shape"], 4)}))
            # never calibration/<grade>.json itself: a model at another damping goes to that damping's folder
            frame, alpha = at0["model"].get("damping_frame"), at0["model"].get("damping")
            # and a base at another n than the balanced preset's to that n's folder (params.sized_calibration_dir)
            out = os.path.relpath(P.sized_calibration_dir(P.damping_calibration_dir(frame or P.Params.damping_frame, P.Params.damping if alpha is None else alpha)
                                                          if frame or alpha is not None else os.path.join(C.CAL_DIR, "predicted"), base["resolution"]["n"]), os.getcwd())
            pr = r["predicted"]
            print(f"{g}: {a.shape} {r['shape']:.4f}, young {r['young']:.6g}, T {r['tensile_strength']:.1f} (predicted over seeds "
                  f"{base['resolution']['seeds'][0]}-{base['resolution']['seeds'][-1]}: fc' {pr['fc']:.2f}, ft {pr['ft']:.3f}, E {pr['E']:.2f}):\n"
                  f"  /usr/bin/python3 scripts/calibrate.py --grades {g} --n {base['resolution']['n']} --seeds {','.join(map(str, base['resolution']['seeds']))} "
                  f"--young0 {r['young']:.6g} --tensile0 {r['tensile_strength']:.1f} --model '{model}' --out {os.path.join(out, g)}", flush=True)
        return
    if (a.shape is None) != (a.bracket is None):
        sys.exit("calibrate.py: error: --shape and --bracket go together")
    if a.n is not None and a.n <= 0:
        sys.exit(f"calibrate.py: error: --n {a.n}: a number of particles, > 0")
    setup = C.Setup(n=a.n or C.Setup.n, seeds=tuple(int(s) for s in a.seeds.split(",")), model=model, shape=a.shape,
                    bracket=tuple(float(x) for x in a.bracket.split(",")) if a.bracket else None,
                    cohesion_over_tensile=a.cohesion_over_tensile, young0=a.young0, tensile0=a.tensile0, refine=a.refine, tol_pct=a.tol_pct,
                    refine_bracket=tuple(float(x) for x in a.refine_bracket.split(",")) if a.refine_bracket else None,
                    shape_seeds=tuple(int(s) for s in a.shape_seeds.split(",")) if a.shape_seeds else None,
                    platen_friction=a.platen_friction, rate_factor=a.rate_factor, validate_n=a.n if a.validate else None,
                    measure_only=a.measure, jobs=a.jobs)
    if a.rate_factor is not None and not (a.validate and 0 < a.rate_factor < float("inf")):
        sys.exit(f"calibrate.py: error: --rate-factor {a.rate_factor:g}: a positive factor that goes with --validate (it checks a calibrated set at other rates)")
    if a.platen_friction is not None and not a.validate:
        sys.exit("calibrate.py: error: --platen-friction checks a calibrated set: it goes with --validate (the calibration uses 30 deg platens)")
    try:
        for t in P.TESTS:  # the model's fields (a test's own ones too) and the platens are valid
            P.resolve(test=t, n=setup.n, **P.for_test(model, t), **({"platen_friction": a.platen_friction} if t == "compression" else {}))
    except P.ParamError as e:
        sys.exit(f"calibrate.py: error: {e}")
    results = []
    if a.validate:
        seeds = tuple(int(s) for s in a.validate.split(","))
        by_key = {}
        for g in a.grades.split(","):
            path = os.path.join(a.out or C.CAL_DIR, f"{g}.json")
            if not os.path.isfile(path):
                sys.exit(f"calibrate.py: error: --validate: no calibration {path} (run the calibration first)")
            with open(path) as f:
                r = json.load(f)
            key = C.validation_key(a.platen_friction, a.rate_factor, C.validated_n(r, setup))
            v = C.validate(r, seeds, setup)
            with open(path) as f:  # read again: another validation of this grade may have written its key meanwhile
                r = json.load(f)
            r[key] = v
            C.write_grade(r, path)
            by_key.setdefault(key, []).append(r)
            name = C.validation_name(key)
            paired = "".join(f", {n} {v['paired_pct'][k][0]:+.1f} ± {v['paired_pct'][k][1]:.1f} % paired" for k, n in (("fc", "fc'"), ("ft", "ft"))) if "paired_pct" in v else ""
            print(f"{g} on seeds {a.validate}{'' if name == 'validation' else ', ' + name}: fc' {v['achieved']['fc']:.2f} ({v['error_pct']['fc']:+.1f} %), ft {v['achieved']['ft']:.3f} "
                  f"({v['error_pct']['ft']:+.1f} %), E {v['achieved']['E']:.1f} GPa ({v['error_pct']['E']:+.1f} %){paired}", flush=True)
        for key, results in by_key.items():
            output.write_atomic(os.path.join(a.out or C.CAL_DIR, f"{key}.md"), C.validation_md(results, " ".join(sys.argv), key))
        return
    for g in a.grades.split(","):
        r = C.calibrate(g, setup, a.E_target_GPa)
        C.write_grade(r, os.path.join(a.out, f"{g}.json") if a.out else None)
        results.append(r)
        print(f"{g}: fc' {r['achieved']['fc']:.2f} ({r['error_pct']['fc']:+.1f} %), ft {r['achieved']['ft']:.3f} "
              f"({r['error_pct']['ft']:+.1f} %), E {r['achieved']['E']:.1f} GPa ({r['error_pct']['E']:+.1f} %)", flush=True)
    table = os.path.join(a.out or C.CAL_DIR, "table.md")
    try:  # the other grades' rows of a table already in the folder stay, under their own commands
        with open(table) as f:
            previous = f.read()
    except FileNotFoundError:
        previous = None
    output.write_atomic(table, C.table_md(results, " ".join(sys.argv), previous))


if __name__ == "__main__":
    try:
        main()
    except RuntimeError as e:  # e.g. a run of --jobs failed (calibrate.run_many): the runs made are kept, the same command resumes
        sys.exit(f"calibrate.py: error: {e}")
