"""Parameters of one run: grades, presets, validation, and the one place that maps names.

One name per concept (DESIGN.md): the C++ attribute (camelCase), the Python field (snake_case), the CLI flag
(--kebab-case) and the CSV/JSON key (snake_case) are derived from each other here and nowhere else:

    C++ (ConcreteMat)   Python / JSON / CSV     CLI
    young               young                   --young            [Pa]  E_c of the paper's eq. (5)
    poisson             poisson                 --poisson          [-]   nu_c = Ks/Kn (not a continuum Poisson ratio)
    frictionAngle       friction_angle          --friction-angle   [deg in Python/CLI; rad in C++]
    density             density                 --density          [kg/m3]
    cohesion            cohesion                --cohesion         [Pa]  C: Fs_max = C R^2
    tensileStrength     tensile_strength        --tensile-strength [Pa]  T: Fn_min = T R^2

Grades C20/C25/C30. Until calibration/<grade>.json exists (the calibration issue writes it), a grade carries
the PROVISIONAL set below, stated in every params.json ("calibrated": false). It is NOT a calibration:

  * poisson 0.2, friction 30 deg, density 2340 kg/m3, R = 2 mm: the paper's values.
  * young: chosen so that the macroscopic chord modulus of our default packing (dense, bond range 1.5) is near
    ACI 318's E = 4700 sqrt(fc') MPa for the lab fc' (measured ratio E_macro/E_c = 0.98 on that packing).
  * tensile_strength: scaled so that the compression test of our default specimen reaches the lab fc'
    (the response of an elastic-brittle-frictional model with C/T fixed scales linearly with T). Because the
    bonded-sphere law gives fc'/ft ~ 5 (MEASURED.md) instead of the lab's ~24, the splitting ft of this set is
    about 5x the lab's 1.1-1.2 MPa: the set is meant for the compression test.
  * cohesion = tensile_strength (C/T barely matters: all bonds fail in tension, MEASURED.md).

Mapping to the stock laws (same packing, same bonds, same contact stiffness for a touching pair):

  cohfrict: CohFrictMat(young=E_c, poisson=nu_c, frictionAngle=mu, density, normalCohesion=T, shearCohesion=C,
            isCohesive=True, momentRotationLaw=False, fragile=True); Ip2_CohFrictMat_CohFrictMat_CohFrictPhys
            (setCohesionNow=True at the bonding step, setCohesionOnNewContacts=False);
            Law2_ScGeom6D_CohFrictPhys_CohesionMoment; Ig2_Sphere_Sphere_ScGeom6D. CohFrictPhys gives
            kn = E_c R, ks = nu_c kn, normalAdhesion = T R^2, shearAdhesion = C R^2: term by term the paper's
            law. Its bonds carry the gap/overlap at bonding as prestress (MEASURED.md), so the scene sets
            CohFrictPhys.unp = penetrationDepth at bonding, which makes them stress-free like ours.
  cpm:      CpmMat(young=2 E_c/pi, poisson=nu_c, frictionAngle=mu, density, sigmaT=C/pi,
            epsCrackOnset=T/(2 E_c), relDuctility, damLaw=1). Cpm's contact is kn = E A / L with A = pi R^2
            and L = 2R for touching spheres, so E = 2E_c/pi gives kn = E_c R; the normal strain at the force
            T R^2 is T R^2/(kn L) = T/(2E_c) = epsCrackOnset; sigmaT is a cohesion *stress* on A = pi R^2, so
            sigmaT = C/pi gives the same cohesive force C R^2. Cpm softens (relDuctility, default 5 here):
            no counterpart in the paper. For a long bond (L > 2R) Cpm's stiffness is smaller (E A / L) than ours
            (E_c R for any length): an unavoidable difference of the laws, not of the mapping.
"""
import dataclasses
import json
import math
import os
import re

GRADES = ("C20", "C25", "C30")
LAWS = ("concrete", "cohfrict", "cpm")
TESTS = ("compression", "brazilian")

# lab table of the paper (Table 2) -- targets, not inputs
LAB = {
    "C20": {"fc_MPa": 22.08, "ft_MPa": 1.12},
    "C25": {"fc_MPa": 29.08, "ft_MPa": 1.20},
    "C30": {"fc_MPa": 32.31, "ft_MPa": 1.13},
}

# PROVISIONAL grade parameters (see module docstring for how they were chosen). Measured on the default
# compression specimen (n 3000, seed 1, R 2 mm, bond range 1.5, rate 0.5/s, damping 0.4, porosity 0.411,
# 12.96 bonds/sphere): young 41.5 GPa, T = C = 43 MPa gave fc' 83.0 MPa and a gauge chord E of 40.85 GPa
# (E/young = 0.984). fc' scales with T and does not depend on young (elastic-brittle-frictional model);
# E scales with young. Hence T = 43 MPa * fc'_lab / 83.0 and young = 4700 sqrt(fc'_lab) MPa / 0.984.
PROVISIONAL = {
    "C20": {"young": 22.45e9, "tensile_strength": 11.44e6, "cohesion": 11.44e6},
    "C25": {"young": 25.76e9, "tensile_strength": 15.06e6, "cohesion": 15.06e6},
    "C30": {"young": 27.15e9, "tensile_strength": 16.74e6, "cohesion": 16.74e6},
}
COMMON = {"poisson": 0.2, "friction_angle": 30.0, "density": 2340.0}

# Speed/accuracy presets (issue 7), chosen by measurement from the sweep of scripts/tradeoff.py (C25, 3 seeds per
# point; bench/tradeoff/table.md, bench/README.md) by one rule, tradeoff.cheapest_within: the point with the fewest
# particle-steps whose fc' (compression) or ft (splitting) is within 2 % (balanced) / 5 % (fast) of the accurate
# reference, its seed spread within the same tolerance and E within 5 %. Accurate is the reference itself (the most
# accurate point run over 3 seeds). Resolution costs more accuracy than rate does: n 1000 at 1/s is -6 % on both
# strengths, n 2000 at 2/s within +3 %. Without --preset a run is "balanced" (where a calibration of the grade gives
# its own resolution n, that n is kept). "lab" is not a speed choice but the real specimen: the 150 mm cylinder at
# R = 2 mm (~100,000 spheres, hours).
#
# Every preset starts fast (Params.fast_start, loading.py): the platens FAST_START times faster until damage begins.
# FAST_START is the largest factor of `scripts/tradeoff.py --fast-start` (tradeoff.fs_choice, bench/tradeoff/fast_start.md)
# that moved fc', ft and E by at most half the balanced preset's tolerance at every point measured (the presets' own,
# and 4,000-20,000 spheres at their slowest rates). On a specimen whose wave transit is too long for it, a preset's fast
# start is capped (loading.max_fast_start).
#
# A calibrated grade (calibration/<grade>.json) has Weibull-scattered bonds that break from the first steps, so that a
# stress ends its fast start: Params.fast_start_load of the grade's lab strength (loading.onset_stress). It starts fast
# only in the tests of CALIBRATED_FAST_START_TESTS, tradeoff.fs_grade_choice of `scripts/tradeoff.py --fast-start --grades
# C20,C25,C30` (10 validation seeds per grade, each paired with its constant-rate run). Session 15's study of the 1/s
# grades (bench/tradeoff/fast_start_grades.md): in splitting, ft moved by -0.6 to +0.2 % with 44-48 % fewer steps; in
# compression fc' fell by 2.3-3.8 %, because the fast platens break bonds there: the damage of the first half of the load
# is rate-dependent. Session 24's grades at 0.5/s, splitting again (`... --tests brazilian --out
# bench/tradeoff/grades_rate0.5`, FS_GRADE_STUDIES): C25's ft fell by 1.8 % (paired -1.6 % +- 0.9 %), above half the
# 2 %, so no test starts fast. A grade runs at the constant rate at which it was calibrated, unless --fast-start is given.
FAST_START = 8.0
CALIBRATED_FAST_START_TESTS = ()
# the fast start studies of the grades, newest first: a test's rows come from the newest study that ran it
FS_GRADE_STUDIES = ("bench/tradeoff/grades_rate0.5/fast_start_grades.json", "bench/tradeoff/fast_start_grades.json")
# Where the presets' fast start ends (Params.fast_start_until, the fraction of the bonds broken): tradeoff.fs_until_choice
# of the same study in each test, the latest end of tradeoff.FS_UNTIL that kept every point within half the balanced
# tolerance (session 15): 2e-3, ten times the first bonds' 2e-4 (Params' default, at which the study's earlier runs
# were made), in both tests. At 2e-3 fc' moved by at most 0.9 % and ft by 0.6 % at 2,000-20,000 spheres, with 54-56 % /
# 68-74 % fewer steps than at a constant rate (45-50 % / 52-61 % until 2e-4).
FAST_START_UNTIL = 2e-3
FAST_START_FIELDS = ("fast_start", "fast_start_until")  # a preset's fields of its fast start (calibrate.Setup.fields leaves them out)
_FS = {"fast_start": FAST_START, "fast_start_until": FAST_START_UNTIL}
PRESETS = {
    "fast": {t: {"n": 2000, "dt_safety": 0.8, "strain_rate": 2.0, "damping": 0.4, **_FS} for t in ("compression", "brazilian")},
    "balanced": {t: {"n": 2000, "dt_safety": 0.8, "strain_rate": 1.0, "damping": 0.4, **_FS} for t in ("compression", "brazilian")},
    "accurate": {t: {"n": 4000, "dt_safety": 0.5, "strain_rate": 0.25, "damping": 0.4, **_FS} for t in ("compression", "brazilian")},
    "lab": {t: {"diameter": 0.150, "n": None, **_FS} for t in ("compression", "brazilian")},
}
DEFAULT_PRESET = "balanced"

# The quasi-static rate against the specimen's size, measured (issue 7): q(n), the rate at which the strength is 2 % above
# the slowest rate's (0.25/s, or 0.125/s at n 10000 and 20000, where the peak still moved by more than 1 % between 0.25
# and 0.5/s), read off a fit of the strength against the rate at each size (tradeoff.qs_fit_rate: not quantized by
# the factor-2 grid of rates run), falls as n^QS_RATE_EXPONENT (least squares in log-log over n 1000-20000 of
# `/usr/bin/python3 scripts/tradeoff.py --quasi-static --tests <test> --seeds 1,2`, bench/tradeoff/quasi_static*.md):
# faster than the transit time's 1/D ~ n^(-1/3), because the rate effect grows faster than D. A preset's rate was
# measured at its own n: a larger specimen (--n, --diameter, a calibration's n, the lab preset) run without
# --strain-rate gets that rate times (n / preset's n)^exponent, the same rate error at its size (the balanced 1/s
# unscaled is +6.4 % on fc' and +5.6 % on ft at n 10000 against 0.125/s). A smaller one keeps the
# preset's rate: slower than it needs, never faster than measured. Beyond n 20000 the exponent is extrapolated.
QS_RATE_EXPONENT = {"compression": -0.598, "brazilian": -0.481}
# the same with the damping of the velocity fluctuation (damping_frame "affine"; `scripts/tradeoff.py --quasi-static
# --tests <test> --seeds 1,2 --damping-frame affine`, bench/tradeoff/quasi_static*_affine.md, session 16; compression with
# the 0.125/s reference at n 10000 of session 17, -0.583 without it; splitting over n 1000-10000 only). Its quasi-static
# rates are higher at every size, but splitting's fall more steeply: its balanced 1/s scaled to n 10000 is 0.357/s
# (NewtonIntegrator's: 0.461/s), at a smaller error.
# The running-mean damping (damping_frame "running", session 34) at alpha 0.4 is not studied: the steeper of the two
# frames' exponents (the slower rate at every larger size, never faster than measured for either)
QS_RATE_EXPONENT_FRAME = {"absolute": QS_RATE_EXPONENT, "affine": {"compression": -0.581, "brazilian": -0.640},
                          "running": {"compression": -0.598, "brazilian": -0.640}}
# the same at another damping alpha (Params.damping; the two above are alpha 0.4's): {(frame, alpha): {test: exponent}},
# from `scripts/tradeoff.py --quasi-static --tests <test> --damping-frame <frame> --damping <alpha>` (bench/tradeoff/
# quasi_static*_<frame>_damping<alpha>.md). Alpha 0.2 with the affine damping (sessions 17-19): compression over n
# 2000-20000, 3 seeds (n 2000 capped at 4/s, the grid's top); splitting over n 1000-20000, 3 seeds (n 1000 capped;
# at n 20000 down to 0.125/s since session 33, where 0.5/s had been +1.3 % against 0.25/s: the size's fit rate went from
# 0.783 to 0.625/s and the exponent from -0.571 to -0.630; the grades at n 10000 were calibrated, sessions 26-28, at
# -0.571's 0.199/s, which their models hold). An alpha not in
# it gets its frame's alpha 0.4 exponent (rate_exponent), and the rate's source says so; one above every alpha studied in
# its frame gets a warning there (_size_rate), since the rate effect grows with alpha (session 17).
# The running-mean damping at alpha 0.2 (session 34, damping_transits 0.3; compression over n 2000-20000 on seeds 1-2,
# splitting on seed 1, bench/tradeoff/quasi_static[_brazilian]_running_damping0.2.md): no gentler than the affine's.
QS_RATE_EXPONENT_DAMPING = {("affine", 0.2): {"compression": -0.293, "brazilian": -0.630},
                            ("running", 0.2): {"compression": -0.588, "brazilian": -0.590}}
QS_RATE_EXPONENT_BASE_DAMPING = 0.4  # the alpha of QS_RATE_EXPONENT_FRAME's studies
RATE_BASIS_PRESET = "balanced"  # the rate a preset without one (lab) scales

# The speed presets' rate and fast start with the damping of the velocity fluctuation (damping_frame "affine"), picked by
# the presets' own rule (`/usr/bin/python3 scripts/tradeoff.py --presets --damping-frame affine`, bench/tradeoff/
# presets_affine.md, tradeoff.preset_frame_study, session 17): the balanced point (n 2000, dt_safety 0.8, damping 0.4)
# at 1, 2 and 4 /s, 3 seeds, against the sweep's reference; the cheapest within the preset's tolerance whose fast start
# moves the strength by at most half of it and which, scaled to 4,000-20,000 spheres (size_scaled_rate), stays below
# the affine quasi-static study's rate at that tolerance. The fast start closes the platens at 8/s at most
# (tradeoff.PF_FAST_RATE): at 16/s E came out 11.5 % low with this damping. Compression: balanced 2/s (fc' -1.4 % against
# the reference, 1.34 / 0.785 / 0.525 /s at 4,000 / 10,000 / 20,000 spheres), fast 4/s; splitting: balanced stays 1/s (2/s
# scaled to 10,000 spheres is 0.714/s, above that size's 0.702/s), fast 2/s. The accurate preset keeps its 0.25/s.
PRESET_FRAME = {"affine": {
    "balanced": {"compression": {"strain_rate": 2.0, "fast_start": 4.0}, "brazilian": {"strain_rate": 1.0, "fast_start": 8.0}},
    "fast": {"compression": {"strain_rate": 4.0, "fast_start": 2.0}, "brazilian": {"strain_rate": 2.0, "fast_start": 4.0}},
}}


def rate_exponent(test, frame="absolute", damping=QS_RATE_EXPONENT_BASE_DAMPING):
    """(exponent, alpha it was measured at) of the quasi-static rate against n for a test, damping frame and alpha:
    QS_RATE_EXPONENT_DAMPING's where that alpha was studied, else the frame's alpha 0.4 one (QS_RATE_EXPONENT_FRAME)."""
    own = QS_RATE_EXPONENT_DAMPING.get((frame, damping))
    if own is not None:
        return own[test], damping
    return QS_RATE_EXPONENT_FRAME[frame][test], QS_RATE_EXPONENT_BASE_DAMPING


def size_scaled_rate(rate, n_basis, n, test, frame="absolute", damping=QS_RATE_EXPONENT_BASE_DAMPING):
    """The strain rate of a specimen of n particles at the rate error that `rate` has at n_basis particles
    (rate_exponent of the damping frame and alpha; 3 significant digits); `rate` itself for n <= n_basis."""
    if n <= n_basis:
        return rate
    return float(f"{rate * (n / n_basis) ** rate_exponent(test, frame, damping)[0]:.3g}")


def preset_fields(name, test, frame="absolute"):
    """The fields a preset sets for a test (a copy), with the damping frame's own rate and fast start where it has
    them (PRESET_FRAME); ParamError for an unknown preset or test."""
    if name not in PRESETS:
        raise ParamError(f"unknown preset {name!r} (--preset); known: {', '.join(PRESETS)}")
    if test not in PRESETS[name]:
        raise ParamError(f"unknown test {test!r}; known: {', '.join(TESTS)}")
    return dict(PRESETS[name][test], **PRESET_FRAME.get(frame, {}).get(name, {}).get(test, {}))


MIN_PARTICLES = 200  # below this a cylinder of uniform spheres has D/R < ~8: no continuum left to measure

# C++ attribute <-> Python field (the only place; CLI flag = '--' + field.replace('_', '-'))
CPP_NAME = {
    "young": "young",
    "poisson": "poisson",
    "friction_angle": "frictionAngle",
    "density": "density",
    "cohesion": "cohesion",
    "tensile_strength": "tensileStrength",
}


# Optional sub-models of our law (issue 10, docs/strength_ratio.md), all OFF by default: `--law concrete` alone
# is the paper's law. Python field -> (C++ object, attribute); CLI flag = cli_flag(field).
LAW_OPTIONS = {
    "confinement_factor": ("Law2_ScGeom_ConcretePhys_Concrete", "confinementFactor"),  # beta; > 0 adds a ConcreteConfinement engine
    "confinement_signed": ("ConcreteConfinement", "signedStress"),  # sigma_m counts tensile forces too
    "confinement_all_contacts": ("ConcreteConfinement", "allContacts"),  # sigma_m counts the platen contacts too
    "confinement_per_contact": ("ConcreteConfinement", "perContact"),  # sigma_m = mean coordination x the particle's mean contact term
    "confinement_cap": ("Law2_ScGeom_ConcretePhys_Concrete", "confinementCap"),  # gain <= cap * limit (None: no cap)
    "weibull_modulus": ("Ip2_ConcreteMat_ConcreteMat_ConcretePhys", "weibullModulus"),  # 0: no scatter; weibullSeed = seed
    "rolling_friction": ("Law2_ScGeom_ConcretePhys_Concrete", "rollingFriction"),  # eta_r; 0: no rolling resistance
    "rolling_stiffness": ("Law2_ScGeom_ConcretePhys_Concrete", "rollingStiffness"),  # alpha_r, kr = alpha_r ks R1 R2
    "joint_elements": ("Law2_ScGeom_ConcretePhys_Concrete", "jointElements"),  # flat-joint-like bond: N sectors (0: off)
    "joint_radius": ("Law2_ScGeom_ConcretePhys_Concrete", "jointRadius"),  # interface radius / Rmin
}


def law_options_on(p):
    """The law options of p that are switched on (field -> value)."""
    return {k: getattr(p, k) for k in LAW_OPTIONS
            if k not in ("rolling_stiffness", "joint_radius") and getattr(p, k) not in (None, False, 0, 0.0)}


# the velocity Cundall's damping (eq. 9) acts on (Params.damping_frame): "absolute", NewtonIntegrator's own in an
# aperiodic scene; "affine", the fluctuation about the best-fit affine velocity field (the plugin's ConcreteAffineDamping,
# NewtonIntegrator.damping 0), as YADE damps periodic cells (bench/README.md, session 16); "running", the fluctuation
# about each body's own running-mean velocity over damping_transits wave transits of the loaded length (the plugin's
# ConcreteRunningDamping): it follows steady motion that is not affine too, the split disc's; measured no gentler rate
# rule than the affine's in either test (bench/README.md, session 34)
DAMPING_FRAMES = ("absolute", "affine", "running")
# Params.body_order: the order of the spheres' body ids, and so of their objects in memory (scene.py, specimen.sweep_order).
# sweep: along the specimen's longest axis, which the collider then sweeps to create the contacts, so that consecutive
# contacts touch bodies next to each other in memory; packing: the packing's own (random) order; auto: sweep from
# SWEEP_ORDER_MIN_N spheres on, and at any size on two OpenMP threads or more (specimen.body_order). Measured
# (bench/README.md, sessions 30-31), the compression test in sweep order against the packing's: the lab cylinder 0.73x at
# -j1 and -j2, 40,000 spheres 0.78x / 0.81x, 20,000 spheres 0.99x at -j1 (noise) but 0.85x at -j2, and 0.88-0.91x at
# -j2 from 2,000 to 10,000 spheres. The threshold lies above 20,000, the largest size with kept runs
# (bench/tradeoff/runs), and a run on two threads sums its forces in another order each time anyway, so every run that
# repeated bit for bit still does. Another order is the same physics, other round-off.
BODY_ORDERS = ("auto", "packing", "sweep")
# Params.integrator: the engine that moves the bodies. concrete: ConcreteNewtonIntegrator, NewtonIntegrator's leap-frog
# bit for bit, which with damping_frame "affine" applies ConcreteAffineDamping's damping in its own pass over the bodies
# (the damping and the integration 0.66x their time at 50,000 spheres, 0.74-0.79x at 10,000-20,000; the step 0.90-0.97x);
# yade: YADE's NewtonIntegrator (and the damping engine's own pass); auto: concrete with the affine damping, else yade
# (without it ConcreteNewtonIntegrator measured 0.99-1.07x NewtonIntegrator's time: nothing to gain; bench/README.md,
# session 38). The same trajectories to the last bit.
INTEGRATORS = ("auto", "concrete", "yade")
SWEEP_ORDER_MIN_N = 30_000
# Params.potential_pairs: the bonding step's bounds (bond_range times a sphere's radius) make potential pairs out to the
# bond range, 60 % of InteractionLoop's entries at 10,000 spheres and more, each a geometry call per step, until the
# collider next runs. drop: one collider run right after bonding, with every bound at the radius plus the full
# verletDist (as the bonding step's bounds have), drops them; keep: they stay; auto: drop by body_order's rule (from
# SWEEP_ORDER_MIN_N spheres, or on two threads or more; LabTest.resolve_potential_pairs). Since session 32 drop then
# puts the interaction container back in its objects' order (ConcreteInteractionOrder: the run's erases scramble it).
# Whole tests (bench/README.md, session 32): 0.75-0.83x at -j1 over 2,000-20,000 spheres in the packing's order, and
# 0.79-0.83x at -j2 in sweep order (session 31, not ordered: 0.87x to 1.00x); the lab cylinder's step 0.86-0.89x.
# The same physics, other round-off.
POTENTIAL_PAIRS = ("auto", "keep", "drop")

# particle shapes (Params.clump; specimen.clump_template): members on a line (2), a triangle (3), a tetrahedron (4)
CLUMP_TEMPLATES = ("dimer", "trimer", "tetra")


def cli_flag(field):
    return "--" + field.replace("_", "-")


def calibration_dir():
    here = os.path.dirname(os.path.abspath(__file__))
    return os.path.join(os.path.dirname(os.path.dirname(here)), "calibration")


@dataclasses.dataclass
class Params:
    test: str = "compression"
    grade: str = "C25"
    law: str = "concrete"
    # material (None: from the grade)
    young: float = None
    poisson: float = None
    friction_angle: float = None  # degrees
    density: float = None
    cohesion: float = None
    tensile_strength: float = None
    cpm_rel_ductility: float = 5.0
    # optional sub-models of our law (LAW_OPTIONS; all off by default = the paper's law)
    confinement_factor: float = 0.0
    confinement_signed: bool = False
    confinement_all_contacts: bool = False
    confinement_per_contact: bool = False
    confinement_cap: float = None
    weibull_modulus: float = 0.0
    rolling_friction: float = 0.0
    rolling_stiffness: float = 1.0
    joint_elements: int = 0  # flat-joint-like bond (Law2.jointElements): 0 off, else 1-16 interface sectors
    joint_radius: float = 1.0  # its interface radius / Rmin (Law2.jointRadius)
    # specimen: give n, or diameter; radius is the sphere radius (mean, with size_spread)
    n: int = None
    radius: float = 2e-3
    diameter: float = None
    aspect: float = None  # H/D for compression (2), L/D for the splitting slice (0.5)
    size_spread: float = 0.0  # radii uniform in R(1 +- size_spread)
    seed: int = 1
    bond_range: float = 1.5  # interactionDetectionFactor at bonding
    clump: str = None  # particle shape (issue 10): None = spheres; a CLUMP_TEMPLATES name = each particle a rigid clump of that many spheres
    clump_overlap: float = 0.5  # 1 - (centre distance of neighbour members) / (2 member radius); 0: touching members
    dense_packing: bool = False  # grow the packing slowly towards random close packing (specimen.DENSE); reports its solid fraction
    body_order: str = "auto"  # BODY_ORDERS: the spheres' id order (packing, sweep: along the longest axis; auto: sweep from SWEEP_ORDER_MIN_N spheres or on 2+ threads)
    potential_pairs: str = "auto"  # POTENTIAL_PAIRS: the bonding range's potential pairs after bonding (keep, drop: one collider run; auto: drop by body_order's rule)
    end_cap: float = 0.0  # capped ends (issue 10): bonds between spheres whose centres lie within end_cap x radius of a platen face never break (0: off)
    # loading
    strain_rate: float = 0.5  # 1/s: platen closing speed / (H or D)
    strain_rate_source: str = None  # set by resolve when no strain_rate is given: the preset's rate, or its size-scaled one (size_scaled_rate)
    fast_start: float = 1.0  # platens this many times faster than strain_rate until damage begins (loading.py); 1: a constant rate
    fast_start_source: str = None  # set by resolve when a preset gave fast_start (then capped to the specimen, loading.max_fast_start)
    fast_start_until: float = 2e-4  # the fraction of the initial bonds damaged that ends a fast start (at least one bond); the presets': FAST_START_UNTIL
    fast_start_load: float = 0.5  # where bond strengths scatter (weibull_modulus > 0): the fraction of the grade's lab strength (the anticipated one) whose stress ends a fast start instead
    fast_start_ramp: float = 2.0  # wave transits of the loaded length over which a fast start slows to strain_rate
    damping: float = 0.4  # NewtonIntegrator.damping = alpha of the paper's eq. (9)
    damping_frame: str = "absolute"  # DAMPING_FRAMES: the velocity the damping acts on (absolute: NewtonIntegrator's; affine: ConcreteAffineDamping's fluctuation; running: ConcreteRunningDamping's)
    integrator: str = "auto"  # INTEGRATORS: the engine that moves the bodies (concrete: ConcreteNewtonIntegrator; yade: NewtonIntegrator; auto: concrete with the affine damping); the same trajectories
    damping_transits: float = 0.3  # damping_frame "running": the running mean's time scale in wave transits of the loaded length (loading.transit_time); 0.3: the smallest rate effect at 4,000 spheres without the slow rates scattering (bench/README.md, session 34)
    dt_safety: float = 0.8  # dt = dt_safety * stable_fraction(bond_range) * PWaveTimeStep (scene.py)
    platen_young: float = 200e9
    platen_friction: float = 30.0  # degrees
    stop_fraction: float = 0.5  # stop when stress < stop_fraction * peak after the peak
    strain_limit: float = None  # default 0.01 compression, 0.004 brazilian (platen strain)
    sample_every: int = 100  # steps between samples (the PyRunner period)
    agree_tol: float = 0.1  # a peak counts only where both platen forces agree within this fraction
    # output
    out: str = None
    vtk: int = 0  # VTKRecorder period in steps (0: none)
    checkpoint_every: int = 0  # steps between checkpoints (O.save of the scene + the run's state) in the run folder; 0: none
    plots: bool = True
    progress: bool = True
    calibration: str = None  # folder of <grade>.json calibrations (None: calibration/ of the repository; PROVISIONAL_NAME: none, the provisional set)
    calibrated: bool = False  # set when <calibration>/<grade>.json supplied the material
    calibration_note: str = None  # set by resolve when the run's damping is not the one the grade was calibrated at
    size_note: str = None  # set by resolve when a calibrated grade runs at another n than it was calibrated at: what its checks at other n measured

    def as_dict(self):
        return dataclasses.asdict(self)


COMPRESSION_ONLY = ("end_cap",)  # fields of the compression test only: a model that holds them leaves them out of the other tests


def for_test(fields, test):
    """The fields a model gives a test: without the compression-only ones (COMPRESSION_ONLY) for the other tests, and
    with the test's own fields, which a model holds under the test's name and which win over the shared ones: e.g.
    {"damping": 0.2, "brazilian": {"strain_rate": 0.5}} gives the splitting test its own rate (a calibration at it,
    scripts/calibrate.py --model). ParamError if a test's entry is not an object of fields."""
    for t in TESTS:
        if t in fields and not isinstance(fields[t], dict):
            raise ParamError(f"a model's {t!r} entry holds that test's own fields (a JSON object), got {fields[t]!r}")
    out = {k: v for k, v in fields.items() if k not in TESTS and (test == "compression" or k not in COMPRESSION_ONLY)}
    out.update(fields.get(test, {}))
    return out


class ParamError(ValueError):
    """A bad argument: the message names the parameter and what is allowed."""


PROVISIONAL_NAME = "provisional"  # calibration="provisional" (--calibration provisional): the PROVISIONAL set, no calibration


def damping_calibration_dir(frame, damping):
    """calibration/<frame>_damping<alpha>/: the grades calibrated at that damping (their model holds damping_frame and
    damping; scripts/calibrate.py --model). A run of a grade at that damping, without --calibration, loads them."""
    return os.path.join(calibration_dir(), f"{frame}_damping{damping:g}")


def sized_calibration_dir(folder, n):
    """<folder>/n<N>/: the grades of a calibration folder (calibration/ or a damping_calibration_dir) calibrated at n
    particles instead of the balanced preset's n (at that n: the folder itself)."""
    return folder if n in (None, PRESETS[DEFAULT_PRESET]["compression"]["n"]) else os.path.join(folder, f"n{int(n)}")


def calibrated_dampings(grade):
    """[(frame, alpha)] the grade has a calibration at: Params' default damping (calibration/<grade>.json), then the
    damping_calibration_dir folders that hold <grade>.json."""
    d = calibration_dir()
    out = [(Params.damping_frame, Params.damping)] if os.path.isfile(os.path.join(d, f"{grade}.json")) else []
    names = sorted(os.listdir(d)) if os.path.isdir(d) else []
    for frame in DAMPING_FRAMES:
        for name in names:
            if name.startswith(frame + "_damping") and os.path.isfile(os.path.join(d, name, f"{grade}.json")):
                try:
                    out.append((frame, float(name[len(frame + "_damping"):])))
                except ValueError:
                    pass
    return out


def _calibration(grade, folder=None):
    if folder == PROVISIONAL_NAME:
        return None
    if folder is not None and not os.path.isdir(folder):
        raise ParamError(f"calibration (--calibration) {folder!r} is not a folder (of <grade>.json files written by scripts/calibrate.py)")
    path = os.path.join(folder or calibration_dir(), f"{grade}.json")
    if not os.path.isfile(path):
        if folder is not None:
            raise ParamError(f"calibration (--calibration) {folder!r} has no {grade}.json")
        return None
    with open(path) as f:
        d = json.load(f)
    mat = d.get("material", d)
    return {
        "material": {k: float(mat[k]) for k in CPP_NAME if k in mat and k not in COMMON},
        "model": dict(d.get("model", {})),  # law options of the calibrated model (our law only)
        "n": d.get("resolution", {}).get("n"),  # the resolution it was calibrated at: the default n of the grade
        # its checks at other resolutions (scripts/calibrate.py --validate SEEDS --n N, at its own rates scaled to N): {N: validation}
        "at_n": {int(m[1]): v for k, v in d.items() if (m := VALIDATION_KEY.fullmatch(k)) and m[1] and not m[2] and not m[3] and "error_pct" in v},
    }


# the keys of a <grade>.json's checks (calibrate.validation_key): (n, platens, rate factor), each None where the check kept
# the calibration's; validation_n<N> is the grade at another n, at its own rates scaled to it
VALIDATION_KEY = re.compile(r"validation(?:_n(\d+))?(?:_platen_friction_([^_]+))?(?:_rate_factor_([^_]+))?")


def size_note(grade, cal, n):
    """What a run of a grade calibrated at cal["n"] particles should know at n particles (None at the calibrated n): that
    its fc', ft and E are the lab's only at its own n, and what its checks at other n measured (cal["at_n"])."""
    if not cal["n"] or n == cal["n"]:
        return None
    seen = "; ".join(f"at n {m} (seeds {','.join(map(str, v['seeds']))}) fc' {v['error_pct']['fc']:+.1f} %, ft {v['error_pct']['ft']:+.1f} %, "
                     f"E {v['error_pct']['E']:+.1f} % against the lab" for m, v in sorted(cal["at_n"].items()))
    sized = [(f, a, sized_calibration_dir(d, n)) for f, a, d in
             [(Params.damping_frame, Params.damping, calibration_dir())]
             + [(f, a, damping_calibration_dir(f, a)) for f, a in calibrated_dampings(grade) if (f, a) != (Params.damping_frame, Params.damping)]]
    at = [f"--damping-frame {f} --damping {a:g} ({os.path.relpath(d, os.path.dirname(calibration_dir()))})"
          for f, a, d in sized if os.path.isfile(os.path.join(d, f"{grade}.json"))]
    return (f"{grade} was calibrated at n {cal['n']}, not at this run's n {n}: its fc', ft and E are the lab's at n {cal['n']} "
            + (f"(checked: {seen}; calibration/README.md)" if seen else "(not checked at another n)")
            + (f"; a calibration of it at n {n}: {', '.join(at)}" if at else ""))


def resolve(**kw):
    """Params from keyword arguments (None = default), filled from the grade and test, validated.
    Raises ParamError naming the first bad parameter; touches no file."""
    fields = {f.name for f in dataclasses.fields(Params)}
    preset = kw.pop("preset", None)
    unknown = sorted(set(kw) - fields)
    if unknown:
        raise ParamError(f"unknown parameter(s) {unknown}; known: {sorted(fields)}")
    base = {}
    test = kw.get("test") or Params.test
    if test not in TESTS:
        raise ParamError(f"unknown test {test!r}; known: {', '.join(TESTS)}")
    # a grade run at a damping it was calibrated at (damping_calibration_dir) loads that calibration
    grade, law = kw.get("grade") or Params.grade, kw.get("law") or Params.law
    frame = kw.get("damping_frame") or Params.damping_frame
    alpha = Params.damping if kw.get("damping") is None else kw["damping"]
    asked = kw.get("calibration")
    if (asked is None and law == "concrete" and grade in GRADES and isinstance(alpha, (int, float))
            and (frame, alpha) != (Params.damping_frame, Params.damping)
            and os.path.isfile(os.path.join(damping_calibration_dir(frame, alpha), f"{grade}.json"))):
        kw["calibration"] = damping_calibration_dir(frame, alpha)
    # and at an n it was calibrated at (sized_calibration_dir of that folder: --n, or a preset's n), that n's calibration
    n = kw["n"] if kw.get("n") is not None else preset_fields(preset, test, frame).get("n") if preset is not None else None
    if asked is None and law == "concrete" and grade in GRADES and isinstance(n, int) and not isinstance(n, bool):
        folder = kw.get("calibration") or calibration_dir()
        sized = sized_calibration_dir(folder, n)
        if sized != folder and os.path.isfile(os.path.join(sized, f"{grade}.json")):
            kw["calibration"] = sized
    # a calibration whose model holds a damping runs at it, with that frame's presets
    cal = _calibration(grade, kw.get("calibration")) if grade in GRADES else None
    cal_model = for_test(cal["model"], test) if cal and law == "concrete" else {}
    frame = kw.get("damping_frame") or cal_model.get("damping_frame") or Params.damping_frame
    # an explicit preset overrides the calibration's resolution; the default one fills only what nothing else set
    soft = preset_fields(DEFAULT_PRESET, test, frame) if preset is None else {}
    if preset is not None:
        base.update(preset_fields(preset, test, frame))
    base.update({k: v for k, v in kw.items() if v is not None})
    p = Params(**base)
    if p.test not in TESTS:
        raise ParamError(f"unknown test {p.test!r}; known: {', '.join(TESTS)}")
    if p.grade not in GRADES:
        raise ParamError(f"unknown grade {p.grade!r} (--grade); known: {', '.join(GRADES)}")
    if p.law not in LAWS:
        raise ParamError(f"unknown law {p.law!r} (--law); known: {', '.join(LAWS)}")
    mat = dict(COMMON)
    mat.update(PROVISIONAL[p.grade])
    if cal:
        mat.update(cal["material"])
        p.calibrated = True
        if p.law == "concrete":
            # an option given explicitly wins, also at its default value: --end-cap 0 runs a capped grade uncapped
            for k, v in for_test(cal["model"], p.test).items():
                if k not in base:
                    setattr(p, k, v)
        if cal["n"] and p.n is None and p.diameter is None and "n" not in base:
            p.n = int(cal["n"])
    for k, v in mat.items():
        if getattr(p, k) is None:
            setattr(p, k, v)
    for k, v in soft.items():
        if k not in base and not (k in cal_model and p.law == "concrete") and not (k == "n" and (p.n is not None or p.diameter is not None)):
            setattr(p, k, v)
    if cal and p.law == "concrete":
        at = (cal["model"].get("damping_frame", Params.damping_frame), cal["model"].get("damping", Params.damping))
        if (p.damping_frame, p.damping) != at:
            known = ", ".join(f"{f} {a:g}" for f, a in calibrated_dampings(p.grade))
            p.calibration_note = (f"{p.grade} was calibrated at {at[0]} damping {at[1]:g}, not at {p.damping_frame} {p.damping:g}: its fc' and ft "
                                  f"are not the lab's at this damping (the default sets lose 15-24 % of fc' at affine 0.2, README; "
                                  f"the grade's calibrated dampings: {known})")
    if p.aspect is None:
        p.aspect = 2.0 if p.test == "compression" else 0.5
    if p.strain_limit is None:
        p.strain_limit = 0.01 if p.test == "compression" else 0.004
    _validate(p)
    if cal and p.law == "concrete":
        p.size_note = size_note(p.grade, cal, estimate_n(p))
    if kw.get("strain_rate") is None:
        # a rate the grade was calibrated at (its model holds it) is the basis at the damping it was calibrated at, unless a
        # preset with a rate of its own is asked for (fast, balanced, accurate): the lab preset is a size, and scales the
        # grade's rate to it. At another damping (calibration_note) the frame's preset gives the rate, as for any set
        if ("strain_rate" in cal_model and p.law == "concrete" and p.calibration_note is None
                and (preset is None or "strain_rate" not in preset_fields(preset, p.test, p.damping_frame))):
            _scale_rate(p, cal_model["strain_rate"], int(cal["n"] or PRESETS[DEFAULT_PRESET][p.test]["n"]), f"{p.grade}'s calibrated")
        else:
            _size_rate(p, preset or DEFAULT_PRESET)
    if kw.get("fast_start") is None:
        # as it was calibrated: at a constant rate (calibrate.run_one). A grade calibrated at another damping (its model
        # holds one) starts fast in no test: at alpha 0.2 affine the fast start 8 took 3.4 % +- 1.5 % off C25's ft
        # (seeds 1-10, session 21), where CALIBRATED_FAST_START_TESTS was chosen at the default damping
        if cal and (p.test not in CALIBRATED_FAST_START_TESTS or cal_model.get("damping_frame") or "damping" in cal_model):
            p.fast_start = 1.0
        elif p.fast_start != 1:
            p.fast_start_source = f"the {preset or DEFAULT_PRESET} preset"
    return p


def _size_rate(p, name):
    """p.strain_rate from the preset `name` scaled to p's size (size_scaled_rate); records where it came from."""
    pf = preset_fields(name, p.test, p.damping_frame)
    if "strain_rate" not in pf or "n" not in pf:
        name, pf = RATE_BASIS_PRESET, preset_fields(RATE_BASIS_PRESET, p.test, p.damping_frame)
    _scale_rate(p, pf["strain_rate"], pf["n"], f"the {name} preset's")


def _scale_rate(p, rate, n_basis, whose):
    """p.strain_rate from `rate` at n_basis particles, scaled to p's size (size_scaled_rate); records where it came from."""
    n = estimate_n(p)
    p.strain_rate = size_scaled_rate(rate, n_basis, n, p.test, p.damping_frame, p.damping)
    exponent, measured_at = rate_exponent(p.test, p.damping_frame, p.damping)
    studied = max([QS_RATE_EXPONENT_BASE_DAMPING] + [a for (frame, a) in QS_RATE_EXPONENT_DAMPING if frame == p.damping_frame])
    p.strain_rate_source = (f"{whose} {rate:g}/s at n {n_basis}"
                            + ("" if n <= n_basis else f" scaled to n {n} by (n/{n_basis})^{exponent:g}"
                               + ("" if measured_at == p.damping else f", measured at damping {measured_at:g}"))
                            + ("" if p.damping_frame == "absolute" else f" ({p.damping_frame} damping)")
                            + ("" if p.damping <= studied else
                               f"; damping {p.damping:g} is above every alpha whose rate effect was measured ({studied:g}), and the "
                               "rate effect grows with alpha: this rate may be too fast to be quasi-static, give --strain-rate"))


def _positive(p, names, allow_zero=False):
    for k in names:
        v = getattr(p, k)
        if v is None or not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
            what = "non-negative" if allow_zero else "positive"
            raise ParamError(f"{k} ({cli_flag(k)}) must be a finite {what} number, got {v!r}")


def _validate(p):
    _positive(p, ["confinement_factor", "weibull_modulus", "rolling_friction", "rolling_stiffness"], allow_zero=True)
    if p.confinement_cap is not None:
        _positive(p, ["confinement_cap"], allow_zero=True)
    if not isinstance(p.joint_elements, int) or isinstance(p.joint_elements, bool) or not 0 <= p.joint_elements <= 16:
        raise ParamError(f"joint_elements ({cli_flag('joint_elements')}) must be an integer in [0, 16] (0: off), got {p.joint_elements!r}")
    _positive(p, ["joint_radius"])
    if p.joint_elements and (p.rolling_friction > 0 or p.confinement_factor > 0):
        raise ParamError(f"joint_elements ({cli_flag('joint_elements')}) replaces the rolling and confinement options: "
                         "do not combine it with rolling_friction or confinement_factor")
    for k in ("confinement_signed", "confinement_all_contacts", "confinement_per_contact"):
        if not isinstance(getattr(p, k), bool):
            raise ParamError(f"{k} ({cli_flag(k)}) must be true or false, got {getattr(p, k)!r}")
    if p.law != "concrete" and law_options_on(p):
        raise ParamError(f"{sorted(law_options_on(p))} are options of --law concrete only, not of {p.law!r}")
    _positive(p, ["young", "density", "radius", "aspect", "strain_rate", "bond_range", "dt_safety", "platen_young", "strain_limit",
                  "sample_every", "cpm_rel_ductility"])
    _positive(p, ["poisson", "cohesion", "tensile_strength", "damping", "size_spread", "stop_fraction", "agree_tol", "vtk"], allow_zero=True)
    if not 0 <= p.friction_angle < 90 or not 0 <= p.platen_friction < 90:
        raise ParamError(f"friction_angle / platen_friction (degrees) must be in [0, 90), got {p.friction_angle}, {p.platen_friction}")
    if p.damping >= 1:
        raise ParamError(f"damping (--damping) must be in [0, 1), got {p.damping}")
    if p.damping_frame not in DAMPING_FRAMES:
        raise ParamError(f"damping_frame ({cli_flag('damping_frame')}) must be one of {', '.join(DAMPING_FRAMES)}, got {p.damping_frame!r}")
    if not (isinstance(p.damping_transits, (int, float)) and not isinstance(p.damping_transits, bool) and math.isfinite(p.damping_transits)
            and p.damping_transits > 0):
        raise ParamError(f"damping_transits ({cli_flag('damping_transits')}) must be a finite number > 0 (the running mean's time scale in "
                         f"wave transits), got {p.damping_transits!r}")
    if p.size_spread >= 0.5:
        raise ParamError(f"size_spread (--size-spread) must be in [0, 0.5), got {p.size_spread}")
    _positive(p, ["fast_start"])
    _positive(p, ["fast_start_ramp"], allow_zero=True)
    if p.fast_start < 1:
        raise ParamError(f"fast_start ({cli_flag('fast_start')}) must be >= 1 (how many times faster than the strain rate the "
                         f"platens close until damage begins; 1: a constant rate), got {p.fast_start!r}")
    _positive(p, ["fast_start_until", "fast_start_load"])
    if p.fast_start_load >= 1:
        raise ParamError(f"fast_start_load ({cli_flag('fast_start_load')}) must be in (0, 1) (a fraction of the grade's lab strength), "
                         f"got {p.fast_start_load!r}")
    if p.fast_start_until >= 1:
        raise ParamError(f"fast_start_until ({cli_flag('fast_start_until')}) must be in (0, 1) (a fraction of the initial bonds), "
                         f"got {p.fast_start_until!r}")
    if not 0 < p.stop_fraction < 1:
        raise ParamError(f"stop_fraction (--stop-fraction) must be in (0, 1), got {p.stop_fraction}")
    if p.bond_range < 1:
        raise ParamError(f"bond_range (--bond-range) must be >= 1, got {p.bond_range}")
    if p.dt_safety > 1:
        raise ParamError(f"dt_safety (--dt-safety) must be in (0, 1], got {p.dt_safety}")
    if p.n is not None:
        if not isinstance(p.n, int) or isinstance(p.n, bool):
            raise ParamError(f"n (--n) must be an integer particle count, got {p.n!r}")
        if p.n < MIN_PARTICLES:
            raise ParamError(f"n (--n) = {p.n}: too few particles; a specimen needs at least {MIN_PARTICLES}")
    if p.diameter is not None:
        _positive(p, ["diameter"])
    n_est = estimate_n(p)
    if n_est < MIN_PARTICLES:
        raise ParamError(f"diameter/radius give about {n_est} particles: too few; at least {MIN_PARTICLES} needed")
    if not isinstance(p.checkpoint_every, int) or isinstance(p.checkpoint_every, bool) or p.checkpoint_every < 0:
        raise ParamError(f"checkpoint_every (--checkpoint-every) must be a non-negative integer number of steps, got {p.checkpoint_every!r}")
    if not isinstance(p.seed, int) or isinstance(p.seed, bool) or p.seed < 0:
        raise ParamError(f"seed (--seed) must be a non-negative integer, got {p.seed!r}")
    if p.clump is not None and p.clump not in CLUMP_TEMPLATES:
        raise ParamError(f"clump ({cli_flag('clump')}) must be one of {', '.join(CLUMP_TEMPLATES)} (or None: spheres), got {p.clump!r}")
    _positive(p, ["clump_overlap"], allow_zero=True)
    if p.potential_pairs not in POTENTIAL_PAIRS:
        raise ParamError(f"potential_pairs ({cli_flag('potential_pairs')}) must be one of {', '.join(POTENTIAL_PAIRS)}, got {p.potential_pairs!r}")
    if p.integrator not in INTEGRATORS:
        raise ParamError(f"integrator ({cli_flag('integrator')}) must be one of {', '.join(INTEGRATORS)}, got {p.integrator!r}")
    if p.body_order not in BODY_ORDERS:
        raise ParamError(f"body_order ({cli_flag('body_order')}) must be one of {', '.join(BODY_ORDERS)}, got {p.body_order!r}")
    if p.body_order == "sweep" and p.clump is not None:
        raise ParamError(f"body_order ({cli_flag('body_order')}) sweep orders spheres; a clump's members keep their clump's order: "
                         "use packing or auto with --clump")
    if not isinstance(p.dense_packing, bool):
        raise ParamError(f"dense_packing ({cli_flag('dense_packing')}) must be true or false, got {p.dense_packing!r}")
    _positive(p, ["end_cap"], allow_zero=True)
    if p.end_cap > 0 and p.test != "compression":
        raise ParamError(f"end_cap ({cli_flag('end_cap')}) caps the ends of the compression cylinder; the {p.test} test loads "
                         "its specimen through bearing strips, leave it 0 there")
    if p.end_cap > 0 and p.law != "concrete":
        raise ParamError(f"end_cap ({cli_flag('end_cap')}) needs our law (--law concrete), got --law {p.law}")
    if not p.clump_overlap < 0.95:
        raise ParamError(f"clump_overlap ({cli_flag('clump_overlap')}) must be in [0, 0.95), got {p.clump_overlap!r}")


PHI_GUESS = 0.60  # solid fraction the packing reaches (measured 0.60-0.62 for our frictionless growth)


def sphere_volume(p):
    s = p.size_spread  # mean of r^3 for r uniform in R(1 +- s): R^3 (1 + s^2)
    return 4.0 / 3.0 * math.pi * p.radius**3 * (1 + s * s)


def estimate_n(p):
    if p.n is not None:
        return p.n
    D = p.diameter
    return int(round(PHI_GUESS * math.pi / 4 * D * D * p.aspect * D / sphere_volume(p)))


def nominal_diameter(p):
    """Diameter for the requested n (the packing scales it to make the radius exact: the actual D is reported)."""
    if p.diameter is not None and p.n is None:
        return p.diameter
    return (p.n * sphere_volume(p) / (PHI_GUESS * math.pi / 4 * p.aspect)) ** (1 / 3)


# ---- mapping to materials -------------------------------------------------------------------------------------

def concrete_mat_kw(p):
    """keyword arguments of ConcreteMat (C++ names)."""
    d = {CPP_NAME[k]: getattr(p, k) for k in CPP_NAME}
    d["frictionAngle"] = math.radians(p.friction_angle)
    return d


def cohfrict_mat_kw(p):
    return dict(young=p.young, poisson=p.poisson, frictionAngle=math.radians(p.friction_angle), density=p.density,
                normalCohesion=p.tensile_strength, shearCohesion=p.cohesion, isCohesive=True, momentRotationLaw=False, fragile=True)


def cpm_mat_kw(p):
    E = 2 * p.young / math.pi
    return dict(young=E, poisson=p.poisson, frictionAngle=math.radians(p.friction_angle), density=p.density,
                sigmaT=p.cohesion / math.pi, epsCrackOnset=p.tensile_strength / (2 * p.young), relDuctility=p.cpm_rel_ductility, damLaw=1)


def platen_mat_kw(p):
    return dict(young=p.platen_young, poisson=0.3, frictionAngle=math.radians(p.platen_friction), density=7850.0)
