"""YADE's VTKRecorder in its two file modes, on the splitting scene that crashed (session 9's check of scene.py).

/usr/bin/python3 scripts/vtk_modes.py [--runs 36] [--jobs 3] [--n 300] [--vtk 500] [--modes separate,multiblock]
    [--mem-gb 6] [--out bench/vtk_modes.json]

Each run is `build/yade-concrete -n -x scripts/vtk_modes.py --one SEED --mode M ...` in a fresh process: the
C25 splitting scene of that seed (the calibrated grade, with its confinement engine) with --vtk, and the
VTKRecorder's multiblock flag set by the mode. `--jobs` runs go at once, as when the crash was first seen. Each
process gets an address-space limit of --mem-gb (ulimit -v), so that a run that takes all memory fails with
std::bad_alloc instead of drawing the OOM killer on the machine. Counted per mode: exit codes, and the runs that
wrote the file of VTKRecorder's parallel branch (snap-intrs_<iter>_0.vtp), which YADE 2023.02a's separate-file
mode enters when its uninitialised MPI rank reads 0.
"""

import argparse
import collections
import glob
import json
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def one(seed, mode, n, vtk, out):
    """Inside yade: one splitting run with the VTKRecorder in the given mode."""
    from yade import O

    from yade_concrete import scene

    t = scene.build(test="brazilian", n=n, seed=seed, vtk=vtk, out=out, plots=False, progress=False)
    O.engines[-1].multiblock = mode == "multiblock"
    scene.run(t)


def launch(seed, mode, a, tmp):
    out = os.path.join(tmp, f"{mode}-{seed}")
    cmd = [os.path.join(REPO, "build", "yade-concrete"), "-n", "-x", os.path.abspath(__file__), "--one", str(seed), "--mode", mode,
           "--n", str(a.n), "--vtk", str(a.vtk), "--out", out]
    limit = int(a.mem_gb * 1024 * 1024)
    r = subprocess.run(["bash", "-c", f'ulimit -v {limit}; exec "$@"', "-"] + cmd, capture_output=True, text=True)
    parallel_files = glob.glob(os.path.join(out, "vtk", "snap-intrs_*_0.vtp"))
    tail = (r.stdout + r.stderr).strip().splitlines()[-1:] if r.returncode else []
    return dict(seed=seed, mode=mode, rc=r.returncode, parallel_branch=bool(parallel_files), last_line=tail[0] if tail else "")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=36, help="seeds 1..runs in each mode")
    ap.add_argument("--jobs", type=int, default=3)
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--vtk", type=int, default=500, help="VTKRecorder period in steps")
    ap.add_argument("--modes", default="separate,multiblock")
    ap.add_argument("--mem-gb", type=float, default=6.0)
    ap.add_argument("--out", default=os.path.join(REPO, "bench", "vtk_modes.json"))
    ap.add_argument("--one", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--mode", help=argparse.SUPPRESS)
    a = ap.parse_args(sys.argv[1:])
    if a.one is not None:
        return one(a.one, a.mode, a.n, a.vtk, a.out)
    modes = a.modes.split(",")
    for m in modes:
        if m not in ("separate", "multiblock"):
            sys.exit(f"vtk_modes.py: error: --modes: unknown mode {m!r} (separate or multiblock)")
    with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(a.jobs) as pool:
        jobs = [(s, m) for s in range(1, a.runs + 1) for m in modes]  # the modes alternate, so both see the same load
        runs = list(pool.map(lambda sm: launch(sm[0], sm[1], a, tmp), jobs))
    summary = {}
    for m in modes:
        rs = [r for r in runs if r["mode"] == m]
        summary[m] = dict(runs=len(rs), failed=sum(r["rc"] != 0 for r in rs), exit_codes=dict(collections.Counter(str(r["rc"]) for r in rs)),
                          parallel_branch=sum(r["parallel_branch"] for r in rs),
                          failed_in_parallel_branch=sum(r["parallel_branch"] and r["rc"] != 0 for r in rs))
        print(f"{m}: {summary[m]['failed']} of {len(rs)} runs failed (exit codes {summary[m]['exit_codes']}); "
              f"{summary[m]['parallel_branch']} wrote the parallel branch's file, {summary[m]['failed_in_parallel_branch']} of them failed")
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump(dict(command=" ".join(["scripts/vtk_modes.py"] + sys.argv[1:]), n=a.n, vtk=a.vtk, jobs=a.jobs, summary=summary, runs=runs), f, indent=1)
    print(f"written {a.out}")


if __name__ == "__main__":
    main()
