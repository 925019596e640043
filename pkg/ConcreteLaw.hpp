// yade-concrete: the pure contact law of Ma'arif, Gao & Li, "Investigation of concrete quality using DEM".
//
// No YADE include: this header is what the YADE functors (Concrete.hpp) call, and what the GoogleTest unit
// tests compile in a second. Every function is small, allocation-free and branch-light; Real is double in
// Debian's yade-double build, Vec3 is any Eigen-like 3-vector (squaredNorm(), norm(), operator*=).
//
// Conventions (YADE's ScGeom / FrictPhys): penetration u > 0 is overlap; the scalar normal force fn > 0 is
// compressive; the shear force vector is tangent to the contact plane.
#pragma once

#include <cmath>

namespace yade_concrete {

// ConcretePhys::failureMode
enum FailureMode : int { failureNone = 0, failureTension = 1, failureShear = 2 };

// Normal stiffness of a contact, eq. (4): Kn = 2 Ea Ra Eb Rb / (Ea Ra + Eb Rb).
// Two springs k_i = 2 E_i R_i in series; for equal moduli it is the paper's Kn = Ec 2 Ra Rb / (Ra + Rb),
// for equal radii too Kn = Ec R. The same rule as YADE's Ip2_FrictMat_FrictMat_FrictPhys (E_i D_i in series).
template <class Real> inline Real normalStiffness(Real Ea, Real Ra, Real Eb, Real Rb)
{
	const Real ka = Ea * Ra, kb = Eb * Rb;
	return (ka + kb > 0) ? 2 * ka * kb / (ka + kb) : Real(0);
}

// Shear stiffness, eq. (5): Ks = nu_c Kn; for unequal materials the springs 2 nu_i E_i R_i in series, which
// is nu_c Kn whenever nu_a = nu_b (and zero, not 0/0, when both are zero).
template <class Real> inline Real shearStiffness(Real Ea, Real nua, Real Ra, Real Eb, Real nub, Real Rb)
{
	return normalStiffness(Ea * nua, Ra, Eb * nub, Rb);
}

// Bond strength, eqs. (6)-(7): Fs,max = C R^2 and Fn,min = T R^2 with the smaller strength and the smaller
// radius of the two particles.
template <class Real> inline Real bondLimit(Real strengtha, Real strengthb, Real Ra, Real Rb)
{
	const Real s = strengtha < strengthb ? strengtha : strengthb;
	const Real r = Ra < Rb ? Ra : Rb;
	return s * r * r;
}

// Normal force, eq. (3): Fn = Kn U, U measured from the bond's reference penetration (the overlap, or the
// gap as a negative number, at the moment the bond was made), so that bonding creates no prestress.
// Unbonded contacts have refPenetration = 0: U is the overlap itself.
template <class Real> inline Real normalForce(Real kn, Real penetration, Real refPenetration) { return kn * (penetration - refPenetration); }

// Elastic energy of one contact.
template <class Real> inline Real elasticEnergy(Real kn, Real fn, Real ks, Real fsSquared)
{
	return (kn > 0 ? fn * fn / (2 * kn) : Real(0)) + (ks > 0 ? fsSquared / (2 * ks) : Real(0));
}

// Mohr-Coulomb limit of |Fs|, eq. (8): intact bond Fs,max + Fn tan(mu); broken or never bonded Fn tan(mu).
// The frictional term is never negative (only a compressive Fn gives friction).
template <class Real> inline Real shearLimit(bool bonded, Real cohesionLimit, Real fn, Real tanFriction)
{
	return (bonded ? cohesionLimit : Real(0)) + (fn > 0 ? fn * tanFriction : Real(0));
}

// What one step of the law did to a contact.
struct Outcome {
	bool   keep;     // false: the interaction is to be removed (a tensile break, or an unbonded contact in tension)
	int    failure;  // FailureMode of a bond that broke this step, failureNone otherwise
	double slip;     // trial |Fs| minus the admissible one (>= 0); the frictional dissipation is slip * |Fs| / ks
};

// One step of the law on an already rotated and incremented trial shear force `fs` (Fs = Fs,prev + Ks dXs).
// Updates `bonded` and cuts `fs` to its Mohr-Coulomb limit in place; `fn` is the normal force of this step.
//  - a bond whose Fn < -tensileLimit is gone (failureTension) and the interaction is removed;
//  - a bond whose |Fs| exceeds cohesionLimit + Fn tan(mu) breaks (failureShear); Fs is cut to Fn tan(mu);
//  - a contact that is not bonded (never was, or no longer) keeps no tension: Fn < 0 removes it.
template <class Real, class Vec3> inline Outcome step(bool& bonded, Real fn, Vec3& fs, Real tensileLimit, Real cohesionLimit, Real tanFriction)
{
	Outcome out { true, failureNone, 0. };
	if (bonded && fn < -tensileLimit) {
		bonded      = false;
		out.keep    = false;
		out.failure = failureTension;
		return out;
	}
	const Real fs2 = fs.squaredNorm();
	Real       lim = shearLimit(bonded, cohesionLimit, fn, tanFriction);
	if (fs2 > lim * lim) {
		if (bonded) {
			bonded      = false;
			out.failure = failureShear;
			lim         = shearLimit(false, cohesionLimit, fn, tanFriction);
		}
		if (fs2 > lim * lim) {
			const Real norm = std::sqrt(fs2);
			out.slip        = double(norm - lim);
			fs *= lim / norm;
		}
	}
	if (!bonded && fn < 0) out.keep = false;
	return out;
}

// ---- optional sub-models (each off by default; a scene that does not use one pays nothing for it) -------------

// Confinement: a bond's tensile and cohesive limits grow with the mean compressive stress of its particles,
//   F_eff = F + beta * Rmin^2 * sigma_m,   sigma_m = min(sigma_a, sigma_b), each sigma_i >= 0 (compression),
// sigma_i = sum over the particle's contacts of max(Fn, 0) * l / (3 V_i) (l the branch length, V_i = 4/3 pi R_i^3),
// the particle's mean stress from its contact forces, taken from the previous step.
// With a cap (Law2.confinementCap, +inf = none): the gain is at most cap * limit,
//   F_eff = F + min(beta * Rmin^2 * sigma_m, cap * F).
template <class Real> inline Real confinedLimit(Real limit, Real beta, Real rmin, Real sigmaA, Real sigmaB, Real cap = Real(INFINITY))
{
	Real s = sigmaA < sigmaB ? sigmaA : sigmaB;
	if (!(s > 0)) s = 0;
	Real gain = beta * rmin * rmin * s;
	if (cap < Real(INFINITY) && gain > cap * limit) gain = cap * limit;
	return limit + gain;
}

// One contact's share of a particle's mean stress: max(Fn, 0) l / (3 V) with V = 4/3 pi R^3.
template <class Real> inline Real meanStressShare(Real fn, Real branch, Real radius)
{
	const Real pi = Real(3.14159265358979323846);
	return fn > 0 ? fn * branch / (4 * pi * radius * radius * radius) : Real(0);
}

// The same share with the sign of the force kept (ConcreteConfinement.signedStress): tensile contact forces
// lower the particle's mean stress, fn l / (3 V).
template <class Real> inline Real signedMeanStressShare(Real fn, Real branch, Real radius)
{
	const Real pi = Real(3.14159265358979323846);
	return fn * branch / (4 * pi * radius * radius * radius);
}

// The mean-field estimate of ConcreteConfinement.perContact: a particle's contact sum scaled to the mean
// coordination, sum * zbar / z (0 for a particle without contacts).
template <class Real> inline Real perContactMeanStress(Real sum, int z, Real zbar) { return z > 0 ? sum * zbar / Real(z) : Real(0); }

// Rolling resistance (Law2.rollingStiffness, Law2.rollingFriction): a contact carries a moment M (tangent to the
// contact plane), incremented elastically by kr times the relative rotation increment (omega2 - omega1) dt
// (its tangent part) and limited plastically to |M| <= eta Rmin max(Fn, 0): only a compressed contact resists
// rolling (a bond in tension carries none), a lumped account of the interlock of non-spherical grains
// (Iwashita & Oda 1998). kr = alphaR ks R1 R2 (as CohFrictMat's alphaKr). Cuts `m` in place; returns the
// plastic part |M_trial| - |M| (>= 0).
template <class Real> inline Real rollingLimit(Real eta, Real rmin, Real fn) { return fn > 0 ? eta * rmin * fn : Real(0); }
template <class Real, class Vec3> inline Real rollingStep(Vec3& m, Real fn, Real eta, Real rmin)
{
	const Real lim = rollingLimit(eta, rmin, fn);
	const Real m2  = m.squaredNorm();
	if (m2 <= lim * lim) return Real(0);
	const Real norm = std::sqrt(m2);
	m *= lim / norm;
	return norm - lim;
}

// Flat-joint-like bond (Law2.jointElements > 0; after Potyondy 2012): a bond is a flat interface of radius
// a = jointRadius * Rmin in the contact plane, split into N equal sectors ("elements") at the distance
// rc = a (2/3) sin(pi/N) / (pi/N) from the centre (the sector centroid). Element e at x_e (tangent) sees the
// normal displacement u_e = (u - u0) - theta . (x_e x n), theta the accumulated relative rotation (tangent part),
// and carries F_e = (kn/N) u_e: the bond carries a bending moment M2 = sum F_e (x_e x n) on body 2 (-M2 on body 1),
// of stiffness kn rc^2 / 2 for N >= 3. While bonded an element takes tension up to tensileLimit/N, past it that
// element breaks (one at a time: the bond fails progressively); a broken element carries compression only,
// measured from the bond's reference (the interface keeps its geometry: a crack closes where it opened, the
// lumped interlock of FJM), so a broken joint still resists rolling by its compressed elements. Shear:
// |Fs| <= (n_bonded / N) cohesionLimit + tan(mu) sum max(F_e, 0); exceeding it breaks every remaining element
// (shear failure) and cuts Fs to the frictional limit. A fully broken joint is removed once it opens by more
// than openLimit (no element touches within it).
constexpr int maxJointElements = 16;
template <class Real> inline Real jointCentroidRadius(int N, Real a)
{
	const Real pi = Real(3.14159265358979323846);
	const Real h  = pi / Real(N); // half-angle of a sector
	return a * Real(2) / Real(3) * std::sin(h) / h;
}
struct JointOutcome {
	bool   keep;        // false: a fully broken joint opened beyond openLimit: remove the interaction
	int    failure;     // FailureMode when the last bonded element broke this step (the bond is gone), else failureNone
	int    brokeNow;    // elements broken this step (tension or shear)
	double slip;        // as Outcome::slip
};
// mask: bit e set = element e bonded (updated); un = u - u0; d[e] = theta . (x_e x n); Fe[e] out: element forces
// (compressive > 0, after breaks); fn out: their sum. fs: trial shear force, cut in place.
template <class Real, class Vec3>
inline JointOutcome jointStep(unsigned& mask, int N, Real un, const Real* d, Real kn, Real tensileLimit, Real cohesionLimit, Real tanFriction,
                              Real openLimit, Vec3& fs, Real* Fe, Real& fn)
{
	JointOutcome out { true, failureNone, 0, 0. };
	const bool   wasBonded = mask != 0;
	const Real   ke = kn / Real(N), te = tensileLimit / Real(N);
	fn              = 0;
	Real fcomp      = 0; // sum of compressive element forces (friction)
	bool opened     = true;
	for (int e = 0; e < N; ++e) {
		Real f = ke * (un - d[e]);
		if (mask & (1u << e)) {
			if (f < -te) { // this element breaks in tension
				mask &= ~(1u << e);
				++out.brokeNow;
				if (mask == 0) out.failure = failureTension;
				f = 0;
			}
		} else if (f < 0)
			f = 0;
		if (f > 0 || (mask & (1u << e))) opened = false;
		if (f > 0) fcomp += f;
		Fe[e] = f;
		fn += f;
	}
	int nb = 0;
	for (int e = 0; e < N; ++e)
		nb += (mask >> e) & 1u;
	const Real fs2 = fs.squaredNorm();
	Real       lim = Real(nb) / Real(N) * cohesionLimit + tanFriction * fcomp;
	if (fs2 > lim * lim) {
		if (mask) {
			out.brokeNow += nb;
			mask        = 0;
			out.failure = failureShear;
			lim         = tanFriction * fcomp;
		}
		if (fs2 > lim * lim) {
			const Real norm = std::sqrt(fs2);
			out.slip        = double(norm - lim);
			fs *= lim / norm;
		}
	}
	if (wasBonded && mask != 0) out.failure = failureNone;
	if (mask == 0 && opened) {
		// every element open: remove once the interface has opened by more than openLimit everywhere
		Real dmin = d[0];
		for (int e = 1; e < N; ++e)
			dmin = d[e] < dmin ? d[e] : dmin;
		if (un - dmin < -openLimit) out.keep = false; // the least open element's gap un - d_e is below -openLimit
	}
	return out;
}

// Strength scatter: a bond's limits times a Weibull factor of modulus m and mean 1, drawn from a hash of the
// pair's ids and a seed, so that it is the same whatever the thread, the order of creation or a reload.
inline unsigned long long splitmix64(unsigned long long x)
{
	x += 0x9E3779B97F4A7C15ULL;
	x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
	x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
	return x ^ (x >> 31);
}
// uniform in (0, 1), symmetric in the two ids
inline double pairUniform(long id1, long id2, long seed)
{
	const unsigned long long a = (unsigned long long)(id1 < id2 ? id1 : id2), b = (unsigned long long)(id1 < id2 ? id2 : id1);
	const unsigned long long h = splitmix64(splitmix64(splitmix64((unsigned long long)seed) ^ a) ^ b);
	return (double(h >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}
// Weibull variate of modulus m scaled to mean 1: (-ln(1-u))^(1/m) / Gamma(1 + 1/m)
inline double weibullFactor(double u, double m) { return std::pow(-std::log1p(-u), 1.0 / m) / std::tgamma(1.0 + 1.0 / m); }

// Cundall's non-viscous damping, eq. (9): F - alpha sgn(v) |F|, per component, in the second-order form of YADE's
// NewtonIntegrator (the sign of f (v + dt f / 2m), the velocity half a step on). Returns the change of the force
// component f: -alpha f where f pushes along that velocity, +alpha f where it pushes against it, 0 where the product
// is 0. v is the velocity the damping acts on (ConcreteAffineDamping: the fluctuation about the affine field);
// halfDtOverMass is dt / 2m (dt / 2I for a torque; 0 gives the first-order form sgn(f v)).
template <class Real> inline Real dampingIncrement(Real f, Real v, Real alpha, Real halfDtOverMass)
{
	const Real s = f * (v + halfDtOverMass * f);
	return s > 0 ? -alpha * f : (s < 0 ? alpha * f : Real(0));
}

// Checks of material values; each returns the name of the first bad attribute, or nullptr.
// young: finite and > 0; poisson (the Ks/Kn ratio): finite and >= 0; frictionAngle in [0, pi/2);
// density finite and > 0; cohesion and tensileStrength finite and >= 0 (+inf is allowed: unbreakable).
template <class Real> inline const char* badMaterialValue(Real young, Real poisson, Real frictionAngle, Real density, Real cohesion, Real tensileStrength)
{
	const Real halfPi = Real(1.57079632679489661923);
	if (!(std::isfinite(young) && young > 0)) return "young";
	if (!(std::isfinite(poisson) && poisson >= 0)) return "poisson";
	if (!(frictionAngle >= 0 && frictionAngle < halfPi)) return "frictionAngle";
	if (!(std::isfinite(density) && density > 0)) return "density";
	if (!(cohesion >= 0)) return "cohesion"; // false for NaN
	if (!(tensileStrength >= 0)) return "tensileStrength";
	return nullptr;
}

} // namespace yade_concrete
