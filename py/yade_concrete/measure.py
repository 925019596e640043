"""Measures of a run, as plain functions of plain data (numpy arrays, floats); no YADE here.

Sign convention: compressive stress and strain positive.

* stress  = platen force / area (compression: A = pi D^2/4; splitting: the series' "stress" is the splitting
  tensile stress 2P/(pi L D) of the current force P).
* strain  = platen displacement / initial length (H, or D for splitting) and, second estimate, the "gauge"
  strain from mean particle positions in two bands away from the platens (compression: 0.2-0.3 H and 0.7-0.8 H,
  i.e. a gauge length ~0.5 H centred, like the compressometer of ASTM C469). The gauge strain excludes the
  platen-contact compliance.
* fc' = the largest stress among the samples where both platen forces agree within agree_tol (at collapse one
  platen's force spikes for 2-3 samples, MEASURED.md); eps_peak the platen strain there.
* E   = chord between 10 % and 40 % of the peak on the rising branch (strains interpolated linearly).
  ASTM C469 uses the chord from the stress at 50 microstrain to 40 % of the peak: the same 40 % end, and a start
  that depends on E (50e-6 * 25 GPa = 1.25 MPa = 4 % of a C25 fc'). On a linear pre-peak curve they coincide;
  the 10 % start is independent of the modulus and skips platen seating. Both are reported (E_c469_GPa).
* ft  = 2 P_max / (pi L D) (the paper's eq. (2) has lost its pi; ASTM C496 has it).
* per-particle damage = 1 - (intact bonds now)/(bonds at the start), 0 for a particle that had none.
"""
import math

import numpy as np

STOP_DROP = "stress fell below"  # how a run's stop reason starts when its stress dropped past the peak (a failure, not a limit)


def dropped(stop_reason):
    """Whether a run with this stop reason failed: its stress fell past the peak (not a strain limit, an error or no reason)."""
    return bool(stop_reason) and stop_reason.startswith(STOP_DROP)


def splitting_stress(P, L, D):
    """Brazilian splitting tensile stress [Pa] for a line load P [N] on a cylinder of length L and diameter D [m]."""
    return 2.0 * P / (math.pi * L * D)


def peak(stress, f1, f2, agree_tol=0.1):
    """(index, value) of the peak stress among samples whose two platen forces agree; (None, 0) if none."""
    s = np.asarray(stress, float)
    f1, f2 = np.abs(np.asarray(f1, float)), np.abs(np.asarray(f2, float))
    ok = np.abs(f1 - f2) <= agree_tol * np.maximum(np.maximum(f1, f2), 1e-300)
    if not ok.any():
        return None, 0.0
    i = int(np.argmax(np.where(ok, s, -np.inf)))
    return i, float(s[i])


def _strain_at(strain, stress, level, upto):
    """Strain where the rising branch (samples 0..upto) first reaches `level`, interpolated linearly."""
    e, s = np.asarray(strain[: upto + 1], float), np.asarray(stress[: upto + 1], float)
    k = np.nonzero(s >= level)[0]
    if len(k) == 0:
        return math.nan
    k = int(k[0])
    if k == 0:
        return float(e[0])
    s0, s1 = s[k - 1], s[k]
    return float(e[k - 1] + (level - s0) * (e[k] - e[k - 1]) / (s1 - s0))


def chord_modulus(strain, stress, i_peak, lo=0.1, hi=0.4):
    """E [Pa] as the chord between lo and hi of the peak stress on the branch up to the peak."""
    if i_peak is None:
        return math.nan
    fc = stress[i_peak]
    e1, e2 = _strain_at(strain, stress, lo * fc, i_peak), _strain_at(strain, stress, hi * fc, i_peak)
    if not (e2 > e1):
        return math.nan
    return (hi - lo) * fc / (e2 - e1)


def c469_modulus(strain, stress, i_peak, eps1=50e-6):
    """ASTM C469 chord: from the stress at eps1 = 50 microstrain to 40 % of the peak."""
    if i_peak is None:
        return math.nan
    e, s = np.asarray(strain[: i_peak + 1], float), np.asarray(stress[: i_peak + 1], float)
    if e[-1] <= eps1:
        return math.nan
    s1 = float(np.interp(eps1, e, s))
    s2 = 0.4 * stress[i_peak]
    e2 = _strain_at(strain, stress, s2, i_peak)
    return (s2 - s1) / (e2 - eps1) if e2 > eps1 else math.nan


def voigt_modulus(kn, l2, volume, alpha):
    """Affine (Voigt) Young's modulus of a random isotropic bond network, the classical micromechanical estimate
    (e.g. Chang & Misra 1990; Liao et al. 1997): with bonds of normal stiffness kn_c, length l_c, ks = alpha kn,

        lambda = S (1 - alpha) / 15,  mu = S (2 + 3 alpha) / 30,  S = sum_c kn_c l_c^2 / V
        E = S (2 + 3 alpha) / (3 (4 + alpha)),  nu = (1 - alpha) / (4 + alpha).

    For touching equal spheres (l = 2R, kn = E_c R) this is E = E_c Z (1-n) (2+3a) / (2 pi (4+a)) with Z the
    bonds per sphere and n the porosity. The affine field is kinematically admissible, so for springs without
    prestress this is an upper bound of the stiffness; the measured E is below it by the non-affine relaxation."""
    S = float(np.sum(np.asarray(kn) * np.asarray(l2))) / volume
    return S * (2 + 3 * alpha) / (3 * (4 + alpha))


def voigt_modulus_from_packing(young, Z, porosity, alpha):
    """The same estimate for contact bonds (l = 2R, kn = E_c R) from coordination and porosity only."""
    return young * Z * (1 - porosity) * (2 + 3 * alpha) / (2 * math.pi * (4 + alpha))


def damage(initial_counts, current_counts):
    ini = np.asarray(initial_counts, float)
    cur = np.asarray(current_counts, float)
    with np.errstate(invalid="ignore", divide="ignore"):
        d = np.where(ini > 0, 1.0 - cur / np.maximum(ini, 1), 0.0)
    return np.clip(d, 0.0, 1.0)


def summarize(series, p, extra):
    """The figures of a run from its series (dict of lists)."""
    s = {k: np.asarray(v, float) for k, v in series.items()}
    i, val = peak(s["stress"], s["force_1"], s["force_2"], p.agree_tol)
    out = dict(i_peak=i)
    if p.test == "compression":
        out["fc_MPa"] = val / 1e6
        out["E_GPa"] = chord_modulus(s["strain_gauge"], s["stress"], i) / 1e9
        out["E_platen_GPa"] = chord_modulus(s["strain"], s["stress"], i) / 1e9
        out["E_c469_GPa"] = c469_modulus(s["strain_gauge"], s["stress"], i) / 1e9
    else:
        out["ft_MPa"] = val / 1e6
        out["P_max_N"] = float(0.5 * (abs(s["force_1"][i]) + abs(s["force_2"][i]))) if i is not None else math.nan
    out["eps_peak"] = float(s["strain"][i]) if i is not None else math.nan
    out["eps_peak_gauge"] = float(s["strain_gauge"][i]) if i is not None else math.nan
    out.update(extra)
    return out


def affine_fit(pos, vel, mass):
    """The affine velocity field v0 + G (x - xc) that fits the bodies' velocities best (mass-weighted least squares;
    the same fit as ConcreteAffineDamping's, here in numpy): (v0, G, xc), v0 the centre-of-mass velocity.
    pos, vel: (n, 3); mass: (n,)."""
    pos, vel, mass = np.asarray(pos, float), np.asarray(vel, float), np.asarray(mass, float)
    if pos.ndim != 2 or pos.shape[1] != 3 or vel.shape != pos.shape or mass.shape != (len(pos),):
        raise ValueError(f"affine_fit: pos and vel must be (n, 3) and mass (n,), got {pos.shape}, {vel.shape}, {mass.shape}")
    M = mass.sum()
    xc, v0 = mass @ pos / M, mass @ vel / M
    d = pos - xc
    S, B = (d * mass[:, None]).T @ d, ((vel - v0) * mass[:, None]).T @ d
    return v0, B @ np.linalg.pinv(S), xc


def damping_bias(pos, vel, force, mass, axis=2):
    """How far Cundall's damping of the absolute velocity (NewtonIntegrator in an aperiodic scene) is from damping the
    fluctuation about the affine field (affine_fit): rms speed of the field and of the fluctuation, the share of bodies
    whose velocity along `axis` has the field's sign there, and the share of force components whose damping sign,
    sgn(f v), differs from sgn(f v_fluctuation) (0: the two dampings agree; 0.5: no relation)."""
    v0, G, xc = affine_fit(pos, vel, mass)
    field = v0 + (np.asarray(pos, float) - xc) @ G.T
    fluct = np.asarray(vel, float) - field
    f = np.asarray(force, float)
    return {"field_rms": float(np.sqrt((field**2).sum(1).mean())), "fluct_rms": float(np.sqrt((fluct**2).sum(1).mean())),
            "field_sign_share": float(np.mean(np.sign(vel[:, axis]) == np.sign(field[:, axis]))),
            "damping_sign_differs": float(np.mean(np.sign(f * vel) != np.sign(f * fluct))), "G": G.tolist()}


def crack_timing(series, events, centre, D, transit, zone=0.25, k=10):
    """How a splitting test's peak arrives, from its series (dict of lists: time, stress, force_1, force_2) and its
    break events (dict of lists: time, x, y; the disc's axis along z, the load along y): the k-th break within
    zone x D of the disc's centre (x, y) in the x-y plane starts the central crack; its time, the nominal stress then
    as a share of the peak, and the time from it to the peak in wave transits (`transit` seconds); the breaks up to the
    peak and their share in that zone."""
    s = {key: np.asarray(series[key], float) for key in ("time", "stress", "force_1", "force_2")}
    i, ft = peak(s["stress"], s["force_1"], s["force_2"])
    if i is None:
        raise ValueError("crack_timing: the series has no peak (no sample whose two platen forces agree)")
    t_peak = float(s["time"][i])
    t, x, y = (np.asarray(events[key], float) for key in ("time", "x", "y"))
    dx, dy = x - centre[0], y - centre[1]
    central = np.sort(t[np.hypot(dx, dy) < zone * D])
    out = dict(t_peak=t_peak, ft_MPa=ft / 1e6, transit_s=transit, breaks_at_peak=int(np.sum(t <= t_peak)))
    out["central_share_at_peak"] = float(np.sum(central <= t_peak) / max(out["breaks_at_peak"], 1))
    if len(central) >= k and central[k - 1] <= t_peak:
        tc = float(central[k - 1])
        sc = float(np.interp(tc, s["time"], s["stress"]))
        out.update(t_centre=tc, stress_at_centre_MPa=sc / 1e6, stress_at_centre_share=sc / ft, centre_to_peak_transits=(t_peak - tc) / transit)
    else:
        out.update(t_centre=None, stress_at_centre_MPa=None, stress_at_centre_share=None, centre_to_peak_transits=None)
    return out
