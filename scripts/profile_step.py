"""Where a step's time goes: run under callgrind (instruction counts: repeatable whatever else the machine does).

    OMP_NUM_THREADS=1 valgrind --tool=callgrind --callgrind-out-file=cg.out --toggle-collect='*moveToNextTimeStep*' \
        /usr/bin/python3 scripts/profile_step.py
    callgrind_annotate --inclusive=yes cg.out | head -60

The C25 compression scene at 2,000 spheres (the main job's law and engines), 230 steps after bonding.
`--direct`: without the scene's ConcreteForceFlush, so that the law adds every contact force to O.forces itself.
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "py"))
from yade_concrete import boot; boot.boot()
from yade_concrete import params as P, scene
from yade import O
p = P.resolve(test="compression", n=2000, plots=False, progress=False, calibration=P.PROVISIONAL_NAME)  # the paper's law, as docs/profile.md
t = scene.LabTest(p, out=None, verbose=False)
if "--direct" in sys.argv[1:]:
    O.engines = [e for e in O.engines if e.label != "forceFlush"]
O.run(200, True)   # past the start
O.engines[-1].dead = True  # the sampler (Python) out of the profile
O.run(30, True)
print("done", O.iter)
