"""The same specimen serially (-j1, -j2) and through yade.mpy with 1, 2, ... workers: fc', ft, E and throughput.

  /usr/bin/python3 scripts/mpi_compare.py --n 2000 --workers 1,2 --reorder 1000,5000 --out results/mpi/n2000

With --reorder K1,K2: also the serial run going through a checkpoint (O.save/O.load) every K steps, which only
reorders the interactions: the round-off scatter to hold the MPI runs against.
Each run is its own build/yade-concrete process (one at a time; an MPI run is 1 + N processes), on the loopback
MPI settings of yade_concrete.mpi.OMPI_LOOPBACK. Writes <out>/<test>-<case>/ (run folders) and <out>/table.json,
and prints a markdown table (docs/distributed.md). Runs already in <out> are reused.
"""
import argparse
import json
import os
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "py"))
LAUNCHER = os.path.join(REPO, "build", "yade-concrete")


def run_case(test, case, n, seed, out, extra):
    folder = os.path.join(out, f"{test}-{case}")
    if not os.path.isfile(os.path.join(folder, "summary.json")):
        if os.path.isdir(folder):
            os.rename(folder, folder + f".incomplete-{int(time.time())}")
        from yade_concrete.mpi import OMPI_LOOPBACK

        env = dict(os.environ, **OMPI_LOOPBACK, OMPI_MCA_mpi_yield_when_idle="1")
        threads = "-j2" if case == "serial-j2" else "-j1"
        cmd = [LAUNCHER, threads, "-n", "-x", os.path.join(REPO, "scripts", f"{test}.py"), "--n", str(n), "--seed", str(seed),
               "--out", folder, "--no-plots", "--calibration", "provisional"] + extra  # the paper's law: MPI refuses confinement
        t0 = time.time()
        with open(folder + ".log", "w") as log:
            r = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, env=env, timeout=3600)
        print(f"[mpi_compare] {test} {case}: exit {r.returncode}, {time.time() - t0:.0f} s ({' '.join(cmd)})", flush=True)
        if r.returncode != 0 or not os.path.isfile(os.path.join(folder, "summary.json")):
            raise SystemExit(f"{test} {case} failed, see {folder}.log")
    with open(os.path.join(folder, "summary.json")) as f:
        s = json.load(f)
    m = s.get("mpi", {})
    k = "fc_MPa" if test == "compression" else "ft_MPa"
    steps_per_s = m.get("steps_per_s", s["steps"] / s["wall_s"])
    return dict(test=test, case=case, strength_MPa=s[k], E_GPa=s.get("E_GPa"), steps=s["steps"], wall_s=m.get("wall_s", s["wall_s"]),
                steps_per_s=steps_per_s, sphere_steps_per_s_per_process=s["n_particles"] * steps_per_s / max(1, m.get("workers", 1)),
                bonds_broken=s["bonds_broken"], bonds=s["bonds_initial"], mpi=m, n=s["n_particles"])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", default="1,2")
    ap.add_argument("--tests", default="compression,brazilian")
    ap.add_argument("--out", required=True)
    ap.add_argument("--reorder", default="", help="serial runs through O.save/O.load every K steps (comma list), e.g. 1000,5000")
    a = ap.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    rows = []
    for test in a.tests.split(","):
        rows.append(run_case(test, "serial-j1", a.n, a.seed, a.out, []))
        rows.append(run_case(test, "serial-j2", a.n, a.seed, a.out, []))
        for k in [int(x) for x in a.reorder.split(",") if x]:
            # the serial run going through O.save/O.load every k steps: the interactions come back in another
            # order (scene.py, checkpoints), nothing else changes: the scatter of a pure reordering of force sums
            rows.append(run_case(test, f"serial-reorder{k}", a.n, a.seed, a.out, ["--checkpoint-every", str(k)]))
        for w in [int(x) for x in a.workers.split(",")]:
            rows.append(run_case(test, f"mpi-{w}", a.n, a.seed, a.out, ["--mpi", str(w)]))
    with open(os.path.join(a.out, "table.json"), "w") as f:
        json.dump(rows, f, indent=1)
    print("| test | run | fc' or ft MPa | vs serial -j1 | E GPa | steps | steps/s | sphere-steps/s per process | bonds across borders | break events on 2 workers |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        ref = next(q for q in rows if q["test"] == r["test"] and q["case"] == "serial-j1")
        d = (r["strength_MPa"] - ref["strength_MPa"]) / ref["strength_MPa"] * 100
        E = f"{r['E_GPa']:.2f}" if r["E_GPa"] is not None and r["E_GPa"] == r["E_GPa"] else "-"
        m = r["mpi"]
        print(f"| {r['test']} | {r['case']} | {r['strength_MPa']:.3f} | {d:+.2f} % | {E} | {r['steps']} | {r['steps_per_s']:.0f} | "
              f"{r['sphere_steps_per_s_per_process']:.3g} | {m.get('bonds_across_borders', '-')} | {m.get('break_events_on_two_workers', '-')} |")


if __name__ == "__main__":
    main()
