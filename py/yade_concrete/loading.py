"""The platens' strain rate during a test: constant, or a fast start (plain functions, no YADE).

A fast start closes the platens `fast_start` times faster than the test's strain rate while the specimen is still
elastic, and slows them to the strain rate once damage begins: when `fast_start_until` of the initial bonds are
damaged (at least one). The slow-down is a linear ramp over `fast_start_ramp` wave transits of the loaded length,
so that no unloading wave runs through the specimen. The peak is then reached at the test's own rate. The sampler
runs as many times more often as the platens are faster (sample_period): a sample every sample_every steps' worth of
strain at the test's rate, so that the fast start ends within that strain of the first damage, and the elastic part of
the series (the chord modulus) keeps its resolution.

Where the bonds' strengths scatter (Weibull, Params.weibull_modulus > 0, as in the calibrated grades) the weakest bonds
break from the first steps, so damage marks no onset. There the fast start ends at a stress instead: fast_start_load
of the grade's lab strength (fc' or the splitting ft), the anticipated strength of ASTM C39's "first half of the
anticipated loading" (onset_stress). Measured on the calibrated grades (`scripts/tradeoff.py --fast-start --grades
C20,C25,C30`, bench/tradeoff/fast_start_grades.md): at 8, ft within 0.6 % with 44-48 % fewer steps; fc' 2.3-3.8 % low,
because there the fast platens break more of the weak bonds. So a calibrated grade starts fast only in splitting
(params.CALIBRATED_FAST_START_TESTS).

This is the lab's practice too: ASTM C39 allows a higher loading rate during the first half of the anticipated
loading, provided the designated rate holds over the latter half. Measured (`scripts/tradeoff.py --fast-start`,
bench/tradeoff/fast_start.md, bench/README.md "Session 14"): at 8x, fc' and ft stayed within 0.8 % of the constant
rate's (the same seeds; their seed spreads are 0.5-1.9 %) and E within 1.8 %, at 2,000-20,000 spheres, with 45-61 %
fewer steps. The rate matters only where bonds break: the fast start ends at 51-59 % of the peak strain in
compression and 56-70 % in splitting. Until 2e-3 of the bonds are broken (the presets', params.FAST_START_UNTIL,
session 15) it ends at 62-67 % / 77-85 %, fc' within 0.9 % and ft within 0.6 %, with 54-56 % / 68-74 % fewer steps.
"""
import math


def onset_count(bonds, fraction):
    """Damaged bonds (of `bonds` initial ones) that end a fast start: fraction x bonds, at least 1."""
    return max(1, int(math.ceil(fraction * bonds)))


def onset_stress(weibull_modulus, fraction, anticipated):
    """The stress (Pa) that ends a fast start where bond strengths scatter (weibull_modulus > 0): fraction x the
    anticipated strength (Pa). None where they do not: there damage ends it (onset_count)."""
    return fraction * anticipated if weibull_modulus > 0 else None


def anticipated_strength(lab, test):
    """The anticipated strength (Pa) of a test from a grade's lab results (params.LAB[grade]): fc' in compression,
    the splitting ft otherwise."""
    return 1e6 * (lab["fc_MPa"] if test == "compression" else lab["ft_MPa"])


def peak_while_fast(end_step, peak_step):
    """Whether the peak (at peak_step) came before the fast start ended (at end_step; None: it never ended), i.e. was
    loaded at the fast rate instead of the test's."""
    return peak_step is not None and (end_step is None or peak_step <= end_step)


def transit_time(length, young, density, porosity):
    """Time a bar wave takes over `length` of a bonded packing: length / sqrt(young / (density (1 - porosity))).

    young stands for the specimen's modulus (the grades' young is set so that the macroscopic chord modulus is near
    it, params.py) and density (1 - porosity) is the specimen's bulk density."""
    return length / math.sqrt(young / (density * (1.0 - porosity)))


def fast_start_rate(rate, factor, steps_since_onset, ramp_steps):
    """The strain rate of a fast start: rate x factor before damage began (steps_since_onset None), then linearly
    down to `rate` over ramp_steps steps, then `rate`. factor 1 is a constant rate."""
    if steps_since_onset is None:
        return rate * factor
    if ramp_steps <= 0 or steps_since_onset >= ramp_steps:
        return rate
    return rate + (factor - 1.0) * rate * (1.0 - steps_since_onset / ramp_steps)


def sample_period(sample_every, rate, current):
    """Steps between samples while the platens run at `current` (a fast start): sample_every x rate / current, at least 1,
    so that a sample comes every sample_every steps' worth of strain at the test's own rate."""
    return max(1, int(round(sample_every * rate / current)))


# The fast platens may close at most this much strain per bar-wave transit of the loaded length (rate x fast_start x
# transit_time). Measured (bench/tradeoff/fast_start.md): 3.1e-4 moved fc' by at most 0.5 % and E by 1.8 %; 4.9e-4
# moved ft by +1.9 %; 6.2e-4 left fc' within 0.6 % but E 44 % low: the specimen no longer follows the platens, and the
# elastic part of the curve is that of a wave.
MAX_STRAIN_PER_TRANSIT = 3.2e-4
# the same with the damping of the velocity fluctuation (Params.damping_frame "affine", session 17): at 3.1e-4 (16/s at
# n 2000) E came out 11.5 % and 7.8 % low in compression, at 1.5e-4 (8/s) within 0.8 % (bench/tradeoff/presets_affine.md
# and its runs); the kinetic energy of the fast start decays more slowly, most likely because the affine fit leaves the
# specimen's nearly affine vibration undamped
# with the running-mean damping (session 34) not measured: the affine frame's, the lower of the two
MAX_STRAIN_PER_TRANSIT_FRAME = {"absolute": MAX_STRAIN_PER_TRANSIT, "affine": 1.6e-4, "running": 1.6e-4}


def max_fast_start(rate, transit, frame="absolute"):
    """The largest fast start (1 decimal, at least 1) whose platens close at most MAX_STRAIN_PER_TRANSIT_FRAME[frame]
    per transit."""
    return max(1.0, math.floor(10 * MAX_STRAIN_PER_TRANSIT_FRAME[frame] / (rate * transit)) / 10)


def limit_fast_start(p, transit):
    """Hold p's fast start (Params) to MAX_STRAIN_PER_TRANSIT_FRAME of its damping frame for a specimen of this wave
    transit time: a ParamError naming the largest factor allowed if it was asked for (p.fast_start_source None); a
    preset's is capped in p, and the note saying so returned. None when within the limit."""
    limit = MAX_STRAIN_PER_TRANSIT_FRAME[p.damping_frame]
    if p.fast_start <= 1 or p.strain_rate * p.fast_start * transit <= limit:
        return None
    from . import params as P

    cap = max_fast_start(p.strain_rate, transit, p.damping_frame)
    if p.fast_start_source is None:
        raise P.ParamError(f"fast_start ({P.cli_flag('fast_start')}) {p.fast_start:g} at {p.strain_rate:g}/s closes the platens by "
                           f"{p.strain_rate * p.fast_start * transit:.2e} of strain per wave transit of this specimen "
                           f"({transit * 1e6:.1f} us); above {limit:.1e}" + ("" if p.damping_frame == "absolute" else f" with the {p.damping_frame} damping")
                           + f" the elastic part is a wave and E is wrong (bench/tradeoff/fast_start.md"
                           + ("" if p.damping_frame == "absolute" else f", presets_{p.damping_frame}.md") + f"): use {P.cli_flag('fast_start')} {cap:g} or less here")
    note = (f"{p.fast_start_source}'s fast start {p.fast_start:g} capped to {cap:g} at {p.strain_rate:g}/s "
            f"(at most {limit:.1e} of strain per wave transit)")
    p.fast_start_source += f", capped from {p.fast_start:g}"
    p.fast_start = cap
    return note
