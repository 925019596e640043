"""Our law vs stock CohFrictMat and CpmMat, both lab tests, one cached packing:
build/yade-concrete -n -x scripts/compare.py [--n 2000] [--out runs/compare] (see --help and py/yade_concrete/compare.py)."""
import argparse
import sys

from yade_concrete import compare, params as P

ap = argparse.ArgumentParser(prog="compare.py", description=compare.__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument("--n", type=int, default=2000, help="spheres per specimen (default 2000: a few minutes on 2 cores)")
ap.add_argument("--grade", default="C25")
ap.add_argument("--seed", type=int, default=1)
ap.add_argument("--out", default="runs/compare")
ap.add_argument("--tests", default=",".join(P.TESTS))
ap.add_argument("--variants", default=",".join(compare.VARIANTS))
ap.add_argument("--max-steps", type=int, default=None)
a = ap.parse_args(sys.argv[1:])
try:
    compare.run(a.out, tests=a.tests.split(","), variants=a.variants.split(","), max_steps=a.max_steps, grade=a.grade, n=a.n, seed=a.seed,
                command="build/yade-concrete -n -x scripts/compare.py " + " ".join(sys.argv[1:]))
except P.ParamError as e:
    print(f"compare.py: error: {e}", file=sys.stderr)
    sys.exit(2)
