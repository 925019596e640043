"""How Cundall's damping relates to the specimen's velocity field during a test (bench/README.md, session 16):

    build/yade-concrete -j1 -n -x scripts/damping_probe.py [--test compression] [--n 4000] [--strain-rate 1] [--every 600]
        [--damping-frame absolute|affine] [--seed 1]

The paper's law (provisional set), a constant rate. Every --every steps: the rms speed of the best-fit affine velocity
field and of the fluctuation about it, the share of spheres whose velocity along the load axis has the field's sign,
and the share of force components whose damping sign sgn(f v) (NewtonIntegrator's, absolute velocity) differs from
sgn(f v_fluctuation) (ConcreteAffineDamping's) -- measure.damping_bias; scene.damping_probe runs it."""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "py"))
from yade_concrete.params import DAMPING_FRAMES  # noqa: E402

ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
ap.add_argument("--test", default="compression", choices=("compression", "brazilian"))
ap.add_argument("--n", type=int, default=4000)
ap.add_argument("--strain-rate", type=float, default=1.0)
ap.add_argument("--every", type=int, default=600)
ap.add_argument("--damping-frame", default="absolute", choices=DAMPING_FRAMES)
ap.add_argument("--seed", type=int, default=1)
a = ap.parse_args(sys.argv[1:])
if "yade" not in sys.modules:
    from yade_concrete import boot; boot.boot()
from yade_concrete import params as P, scene

t = scene.build(test=a.test, n=a.n, seed=a.seed, strain_rate=a.strain_rate, damping_frame=a.damping_frame, fast_start=1.0,
                calibration=P.PROVISIONAL_NAME, plots=False, progress=False, verbose=False)
print("| step | strain | stress MPa | field rms m/s | fluctuation rms m/s | velocity along the load axis with the field's sign | damping sign differs |")
print("|---|---|---|---|---|---|---|")
for r in scene.damping_probe(t, a.every):
    print(f"| {r['step']} | {r['strain']:.2e} | {r['stress_MPa']:.1f} | {r['field_rms']:.2e} | {r['fluct_rms']:.2e} | {100 * r['field_sign_share']:.0f} % "
          f"| {100 * r['damping_sign_differs']:.0f} % |", flush=True)
