"""Strength-ratio study (issue 10): /usr/bin/python3 scripts/strength_ratio.py [--n 800 2000 ...] [--table-only]

Runs the candidate table of py/yade_concrete/ratio.py (PLAN: candidates x N x seeds x platen frictions, both
tests; each run a fresh process, its result kept in results/strength_ratio/<run>.json, so an interrupted study
resumes), then writes docs/strength_ratio.md from every JSON found. --periodic runs the platen-free material
test instead (ratio.PERIODIC_PLAN: uniaxial compression of a periodic cell, py/yade_concrete/periodic.py)."""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "py"))
from yade_concrete import ratio  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--n", type=int, nargs="*", default=None, help="only the plan rows of these N")
ap.add_argument("--bench", action="store_true", help="measure the cost per step of the options (results/strength_ratio/bench.json)")
ap.add_argument("--table-only", action="store_true", help="write the document from the kept runs, run nothing")
ap.add_argument("--periodic", action="store_true", help="the platen-free material test in a periodic cell (ratio.PERIODIC_PLAN)")
ap.add_argument("--core-density", action="store_true", help="solid fraction of the packings, whole and core (results/strength_ratio/core_density.json)")
ap.add_argument("--surface-stress", action="store_true", help="the mean stress of the confinement engine by region of a cylinder (ratio.surface_stress)")
a = ap.parse_args()
if a.bench:
    ratio.bench()
elif a.surface_stress:
    ratio.surface_stress()
elif a.core_density:
    ratio.core_density()
elif a.periodic:
    ratio.study_periodic(only_n=a.n)
elif not a.table_only:
    ratio.study(only_n=a.n)
print(ratio.write_doc())
