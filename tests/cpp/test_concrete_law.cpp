// Unit tests of the pure law (pkg/ConcreteLaw.hpp) against hand-computed values of the paper's equations.
#include "ConcreteLaw.hpp"
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <cmath>
#include <limits>

using namespace yade_concrete;
using V = Eigen::Vector3d;

TEST(Stiffness, EqualRadiiIsEcR)
{
	// eq. (4) with Ra = Rb = R: Kn = Ec 2R^2/(2R) = Ec R; eq. (5): Ks = nu Kn
	EXPECT_DOUBLE_EQ(normalStiffness(30e9, 2e-3, 30e9, 2e-3), 30e9 * 2e-3);
	EXPECT_DOUBLE_EQ(shearStiffness(30e9, 0.2, 2e-3, 30e9, 0.2, 2e-3), 0.2 * 30e9 * 2e-3);
}

TEST(Stiffness, UnequalRadiiPaperFormula)
{
	// Ec 2 Ra Rb/(Ra+Rb) with Ra = 1 mm, Rb = 3 mm: 2*3/4 mm = 1.5 mm
	EXPECT_NEAR(normalStiffness(20e9, 1e-3, 20e9, 3e-3), 20e9 * 1.5e-3, 1e-6);
	EXPECT_NEAR(shearStiffness(20e9, 0.25, 1e-3, 20e9, 0.25, 3e-3), 0.25 * 20e9 * 1.5e-3, 1e-6);
}

TEST(Stiffness, UnequalModuliAreSpringsInSeries)
{
	// k_i = 2 E_i R_i: 2*10e9*1e-3 = 2e7 and 2*30e9*1e-3 = 6e7 in series: 2e7*6e7/8e7 = 1.5e7
	EXPECT_NEAR(normalStiffness(10e9, 1e-3, 30e9, 1e-3), 1.5e7, 1e-6);
	EXPECT_EQ(shearStiffness(10e9, 0.0, 1e-3, 30e9, 0.0, 1e-3), 0.0); // no 0/0
}

TEST(Strength, SmallerStrengthAndRadius)
{
	// T R^2 with the smaller T (2 MPa) and the smaller R (1 mm): 2e6 * 1e-6 = 2 N
	EXPECT_DOUBLE_EQ(bondLimit(3e6, 2e6, 1e-3, 2e-3), 2.0);
	EXPECT_DOUBLE_EQ(bondLimit(2e6, 3e6, 2e-3, 1e-3), 2.0);
}

TEST(Normal, MeasuredFromReference)
{
	EXPECT_DOUBLE_EQ(normalForce(1e7, 1e-6, 0.0), 10.0);
	// a bond made at a gap of 1e-5 carries no force there
	EXPECT_DOUBLE_EQ(normalForce(1e7, -1e-5, -1e-5), 0.0);
	EXPECT_NEAR(normalForce(1e7, -2e-5, -1e-5), -100.0, 1e-9);
}

TEST(Step, TensionBreaksPastLimitAndRemoves)
{
	bool b = true;
	V    fs = V::Zero();
	auto o  = step(b, -9.99, fs, 10.0, 5.0, std::tan(M_PI / 6));
	EXPECT_TRUE(o.keep);
	EXPECT_TRUE(b);
	o = step(b, -10.01, fs, 10.0, 5.0, std::tan(M_PI / 6));
	EXPECT_FALSE(o.keep);
	EXPECT_FALSE(b);
	EXPECT_EQ(o.failure, failureTension);
}

TEST(Step, ShearBreaksAtCohesionPlusFriction)
{
	const double tanMu = std::tan(M_PI / 6), fn = 100.0, c = 20.0;
	const double limit = c + fn * tanMu; // 77.735 N
	bool         b     = true;
	V            fs(limit * 0.999, 0, 0);
	auto         o = step(b, fn, fs, 10.0, c, tanMu);
	EXPECT_TRUE(b);
	EXPECT_EQ(o.failure, failureNone);
	EXPECT_DOUBLE_EQ(fs[0], limit * 0.999);
	fs = V(0, limit * 1.001, 0);
	o  = step(b, fn, fs, 10.0, c, tanMu);
	EXPECT_FALSE(b);
	EXPECT_TRUE(o.keep);
	EXPECT_EQ(o.failure, failureShear);
	EXPECT_NEAR(fs.norm(), fn * tanMu, 1e-12); // cut to the residual friction
	EXPECT_NEAR(fs[1], fn * tanMu, 1e-12);     // direction kept
	EXPECT_NEAR(o.slip, limit * 1.001 - fn * tanMu, 1e-12);
}

TEST(Step, UnbondedSlidesAtFrictionAndNeverRebonds)
{
	const double tanMu = std::tan(M_PI / 6);
	bool         b     = false;
	V            fs(1000, 0, 0);
	auto         o = step(b, 50.0, fs, 1e9, 1e9, tanMu); // huge strengths do not matter once unbonded
	EXPECT_FALSE(b);
	EXPECT_NEAR(fs.norm(), 50 * tanMu, 1e-12);
	EXPECT_EQ(o.failure, failureNone);
}

TEST(Step, UnbondedTensionRemoved)
{
	bool b  = false;
	V    fs = V::Zero();
	EXPECT_FALSE(step(b, -1e-9, fs, 10.0, 5.0, 0.5).keep);
	EXPECT_TRUE(step(b, 0.0, fs, 10.0, 5.0, 0.5).keep);
}

TEST(Step, ShearBreakUnderTensionRemoves)
{
	// bonded in tension (fn = -5 > -tensileLimit) and over its cohesion: breaks in shear, then an unbonded
	// contact in tension: removed
	bool b = true;
	V    fs(30, 0, 0);
	auto o = step(b, -5.0, fs, 10.0, 20.0, 0.5);
	EXPECT_EQ(o.failure, failureShear);
	EXPECT_FALSE(o.keep);
	EXPECT_NEAR(fs.norm(), 0.0, 1e-15); // no friction without compression
}

TEST(Step, FrictionTermNeverNegative)
{
	EXPECT_DOUBLE_EQ(shearLimit(true, 7.0, -3.0, 0.5), 7.0);
	EXPECT_DOUBLE_EQ(shearLimit(true, 7.0, 4.0, 0.5), 9.0);
	EXPECT_DOUBLE_EQ(shearLimit(false, 7.0, 4.0, 0.5), 2.0);
}

TEST(Energy, SpringEnergy)
{
	// 1/2 F^2/k: 100^2/(2*1e4) + 30^2/(2*2e3) = 0.5 + 0.225
	EXPECT_DOUBLE_EQ(elasticEnergy(1e4, 100.0, 2e3, 900.0), 0.725);
}

TEST(Validation, NamesTheBadAttribute)
{
	const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
	EXPECT_EQ(badMaterialValue(30e9, 0.2, 0.5, 2340., 1e6, 1e6), nullptr);
	EXPECT_EQ(badMaterialValue(30e9, 0.2, 0.5, 2340., inf, inf), nullptr);
	EXPECT_STREQ(badMaterialValue(-1., 0.2, 0.5, 2340., 1e6, 1e6), "young");
	EXPECT_STREQ(badMaterialValue(nan, 0.2, 0.5, 2340., 1e6, 1e6), "young");
	EXPECT_STREQ(badMaterialValue(30e9, -0.1, 0.5, 2340., 1e6, 1e6), "poisson");
	EXPECT_STREQ(badMaterialValue(30e9, 0.2, M_PI / 2, 2340., 1e6, 1e6), "frictionAngle");
	EXPECT_STREQ(badMaterialValue(30e9, 0.2, -0.1, 2340., 1e6, 1e6), "frictionAngle");
	EXPECT_STREQ(badMaterialValue(30e9, 0.2, 0.5, 0., 1e6, 1e6), "density");
	EXPECT_STREQ(badMaterialValue(30e9, 0.2, 0.5, 2340., nan, 1e6), "cohesion");
	EXPECT_STREQ(badMaterialValue(30e9, 0.2, 0.5, 2340., 1e6, -1.), "tensileStrength");
}

TEST(Confinement, LimitGrowsWithSmallerMeanStress)
{
	// 10 N + 0.5 * (1e-3)^2 * min(4 MPa, 6 MPa) = 10 + 2 = 12 N
	EXPECT_DOUBLE_EQ(confinedLimit(10.0, 0.5, 1e-3, 6e6, 4e6), 12.0);
	EXPECT_DOUBLE_EQ(confinedLimit(10.0, 0.5, 1e-3, -6e6, 4e6), 10.0); // tension gives nothing
	EXPECT_DOUBLE_EQ(confinedLimit(10.0, 0.0, 1e-3, 6e6, 4e6), 10.0);
}

TEST(Confinement, MeanStressOfIsotropicallyLoadedSphere)
{
	// 6 contacts of force F at branch R on a sphere: sigma = 6 F R / (3 * 4/3 pi R^3) = 6F / (4 pi R^2)
	const double F = 3.0, R = 2e-3;
	double       s = 0;
	for (int k = 0; k < 6; ++k)
		s += meanStressShare(F, R, R);
	EXPECT_NEAR(s, 6 * F / (4 * M_PI * R * R), 1e-9);
	EXPECT_EQ(meanStressShare(-F, R, R), 0.0);
}

TEST(Scatter, PairUniformIsSymmetricDeterministicAndUniform)
{
	EXPECT_EQ(pairUniform(3, 7, 1), pairUniform(7, 3, 1));
	EXPECT_NE(pairUniform(3, 7, 1), pairUniform(3, 7, 2));
	double sum = 0, sum2 = 0;
	const int n = 100000;
	for (int i = 0; i < n; ++i) {
		const double u = pairUniform(i, i + 1, 5);
		ASSERT_GT(u, 0.0);
		ASSERT_LT(u, 1.0);
		sum += u;
		sum2 += u * u;
	}
	EXPECT_NEAR(sum / n, 0.5, 0.005);               // uniform: mean 1/2
	EXPECT_NEAR(sum2 / n - 0.25, 1.0 / 12, 0.002);  // variance 1/12
}

TEST(Scatter, WeibullFactorHasMeanOne)
{
	// inverse CDF at the median: (ln 2)^(1/m) / Gamma(1 + 1/m); mean over a fine grid of u is 1
	EXPECT_NEAR(weibullFactor(0.5, 1.0), std::log(2.0), 1e-12); // m = 1: exponential of mean 1
	double    mean = 0;
	const int n    = 200000;
	for (int i = 0; i < n; ++i)
		mean += weibullFactor((i + 0.5) / n, 6.0);
	EXPECT_NEAR(mean / n, 1.0, 1e-3);
}

TEST(Confinement, CapLimitsTheGain)
{
	// gain 0.5 * (1e-3)^2 * 4 MPa = 2 N; cap 0.1 * 10 N = 1 N -> 11 N; a cap above the gain changes nothing
	EXPECT_DOUBLE_EQ(confinedLimit(10.0, 0.5, 1e-3, 6e6, 4e6, 0.1), 11.0);
	EXPECT_DOUBLE_EQ(confinedLimit(10.0, 0.5, 1e-3, 6e6, 4e6, 1.0), 12.0);
	EXPECT_DOUBLE_EQ(confinedLimit(0.0, 0.5, 1e-3, 6e6, 4e6), 2.0); // no cap: 0 * inf never computed
	EXPECT_DOUBLE_EQ(confinedLimit(0.0, 0.5, 1e-3, 6e6, 4e6, 3.0), 0.0);
}

TEST(Confinement, SignedShareKeepsTension)
{
	// a sphere with 4 compressive contacts of 3 N and 2 tensile of 3 N, branch R: sigma = (4 - 2) 3 R / (4 pi R^3)
	const double F = 3.0, R = 2e-3;
	double       s = 0, u = 0;
	for (int k = 0; k < 6; ++k) {
		s += signedMeanStressShare(k < 4 ? F : -F, R, R);
		u += meanStressShare(k < 4 ? F : -F, R, R);
	}
	EXPECT_NEAR(s, 2 * F / (4 * M_PI * R * R), 1e-9);
	EXPECT_NEAR(u, 4 * F / (4 * M_PI * R * R), 1e-9);
}

TEST(Confinement, PerContactScalesToTheMeanCoordination)
{
	// a surface particle with 6 contacts in a packing of mean coordination 12: its sum counts double
	EXPECT_DOUBLE_EQ(perContactMeanStress(3.0, 6, 12.0), 6.0);
	EXPECT_DOUBLE_EQ(perContactMeanStress(3.0, 12, 12.0), 3.0);
	EXPECT_DOUBLE_EQ(perContactMeanStress(3.0, 0, 12.0), 0.0); // no contacts: no stress, not a division by zero
}

TEST(Rolling, MomentCutToEtaRFn)
{
	// limit 0.5 * 1e-3 m * 100 N = 0.05 N m; trial (0.03, 0.04, 0) has |M| = 0.05: kept
	V m(0.03, 0.04, 0);
	EXPECT_DOUBLE_EQ(rollingStep(m, 100.0, 0.5, 1e-3), 0.0);
	EXPECT_DOUBLE_EQ(m.x(), 0.03);
	// trial (0.06, 0.08, 0), |M| = 0.1: cut to 0.05 along the same direction, plastic part 0.05
	m = V(0.06, 0.08, 0);
	EXPECT_NEAR(rollingStep(m, 100.0, 0.5, 1e-3), 0.05, 1e-15);
	EXPECT_NEAR(m.x(), 0.03, 1e-15);
	EXPECT_NEAR(m.y(), 0.04, 1e-15);
	// tension: no moment at all
	m = V(0.06, 0.08, 0);
	rollingStep(m, -5.0, 0.5, 1e-3);
	EXPECT_EQ(m.squaredNorm(), 0.0);
	EXPECT_EQ(rollingLimit(0.5, 1e-3, -5.0), 0.0);
}

// ---- flat-joint-like bond (jointStep) ------------------------------------------------------------------------
namespace {
// elements of a joint of N sectors, radius a, frame t1 = x, t2 = y, n = z: d_e = theta . (x_e x n)
void jointD(int N, double a, const V& theta, double* d, V* xn)
{
	const double rc = jointCentroidRadius(N, a);
	for (int e = 0; e < N; ++e) {
		const double phi = (e + 0.5) * 2 * M_PI / N;
		xn[e]            = V(rc * std::cos(phi), rc * std::sin(phi), 0).cross(V(0, 0, 1));
		d[e]             = theta.dot(xn[e]);
	}
}
}

TEST(Joint, SectorCentroid)
{
	// centroid of a quarter disc: (4a/3pi, 4a/3pi) from the centre: 4 sqrt(2) a / (3 pi)
	EXPECT_NEAR(jointCentroidRadius(4, 1.0), 4 * std::sqrt(2.0) / (3 * M_PI), 1e-14);
	// a half disc: 4a/(3 pi)
	EXPECT_NEAR(jointCentroidRadius(2, 1.0), 4 / (3 * M_PI), 1e-14);
}

TEST(Joint, UniformCompressionIsTheLinearContact)
{
	// no rotation: every element the same, the total kn (u - u0) as the plain law; no moment
	double d[8], fe[8], fn;
	V      xn[8];
	jointD(8, 1e-3, V::Zero(), d, xn);
	unsigned mask = 0xFF;
	V        fs(0, 0, 0);
	auto     out = jointStep(mask, 8, 1e-6, d, 5e7, 10.0, 10.0, 0.5, 1e-3, fs, fe, fn);
	EXPECT_NEAR(fn, 5e7 * 1e-6, 1e-12);
	V m = V::Zero();
	for (int e = 0; e < 8; ++e)
		m += fe[e] * xn[e];
	EXPECT_NEAR(m.norm(), 0.0, 1e-15);
	EXPECT_EQ(mask, 0xFFu);
	EXPECT_TRUE(out.keep);
	EXPECT_EQ(out.failure, failureNone);
}

TEST(Joint, BendingStiffnessIsKnRc2Over2)
{
	// a small rotation theta about t1 (x): M = -kn rc^2 / 2 theta (N >= 3), restoring; no net normal force
	const int    N = 4;
	const double a = 1e-3, kn = 5e7, th = 1e-5, rc = jointCentroidRadius(N, a);
	double       d[4], fe[4], fn;
	V            xn[4];
	jointD(N, a, V(th, 0, 0), d, xn);
	unsigned mask = 0xF;
	V        fs(0, 0, 0);
	jointStep(mask, N, 0.0, d, kn, 1e3, 1e3, 0.5, 1e-3, fs, fe, fn);
	V m = V::Zero();
	for (int e = 0; e < N; ++e)
		m += fe[e] * xn[e];
	EXPECT_NEAR(fn, 0.0, 1e-12);
	EXPECT_NEAR(m[0], -kn * rc * rc / 2 * th, 1e-12 * kn * rc * rc * th);
	EXPECT_NEAR(m[1], 0.0, 1e-18);
}

TEST(Joint, BreaksElementByElementAndKeepsCompression)
{
	// bending with a little tension: the elements on the opened side break first (each takes T/N), the
	// others stay bonded; the bond is not gone until the last one breaks
	const int    N = 4;
	const double a = 1e-3, kn = 4e7, T = 4.0; // element limit 1 N
	double       d[4], fe[4], fn;
	V            xn[4];
	// rotation about y: x_e x n = (y_e, -x_e, 0), d_e = -theta x_e, u_e = theta x_e: the elements at x < 0 open
	const double rc = jointCentroidRadius(N, a), xe = rc / std::sqrt(2.0);
	const double th = 1.5 / (kn / N) / xe; // the elements at x = -xe see u_e = -1.5 N / ke: beyond their limit of 1 N
	jointD(N, a, V(0, th, 0), d, xn);
	unsigned mask = 0xF;
	V        fs(0, 0, 0);
	auto     out = jointStep(mask, N, 0.0, d, kn, T, 10.0, 0.5, 1e-3, fs, fe, fn);
	int      nb  = __builtin_popcount(mask);
	EXPECT_EQ(nb, 2);
	EXPECT_EQ(out.brokeNow, 2);
	EXPECT_EQ(out.failure, failureNone); // partially broken: still a bond
	for (int e = 0; e < N; ++e) {
		if (!(mask & (1u << e))) EXPECT_EQ(fe[e], 0.0); // broken elements: no tension
		else
			EXPECT_NEAR(fe[e], 1.5, 1e-9); // the compressed side
	}
	EXPECT_NEAR(fn, 3.0, 1e-9);
	// a pull now breaks the remaining two (tension 1.5 N > 1 N each): the bond is gone, in tension
	jointD(N, a, V::Zero(), d, xn);
	out = jointStep(mask, N, -1.5 / (kn / N), d, kn, T, 10.0, 0.5, 1e-3, fs, fe, fn);
	EXPECT_EQ(mask, 0u);
	EXPECT_EQ(out.failure, failureTension);
	EXPECT_EQ(fn, 0.0);
	EXPECT_TRUE(out.keep); // open by less than openLimit: the interface stays
	// closing again: compression from the bond's reference, no tension
	out = jointStep(mask, N, 2e-8, d, kn, T, 10.0, 0.5, 1e-3, fs, fe, fn);
	EXPECT_NEAR(fn, kn * 2e-8, 1e-12);
	EXPECT_EQ(out.failure, failureNone);
	// opened beyond openLimit: removed
	out = jointStep(mask, N, -2e-3, d, kn, T, 10.0, 0.5, 1e-3, fs, fe, fn);
	EXPECT_FALSE(out.keep);
}

TEST(Joint, ShearLimitScalesWithBondedShareThenFriction)
{
	// 2 of 4 elements bonded: cohesion share C/2; over it every element breaks (shear), Fs cut to tan(mu) Fn
	const int N = 4;
	double    d[4] = { 0, 0, 0, 0 }, fe[4], fn;
	unsigned  mask = 0x3;
	V         fs(4.9, 0, 0); // C = 8: limit 4 + 0.5 * Fn(2 N) = 5
	auto      out = jointStep(mask, N, 2.0 / 1e6, d, 1e6, 100.0, 8.0, 0.5, 1e-3, fs, fe, fn);
	EXPECT_EQ(mask, 0x3u);
	EXPECT_NEAR(fs[0], 4.9, 1e-12);
	fs  = V(5.2, 0, 0);
	out = jointStep(mask, N, 2.0 / 1e6, d, 1e6, 100.0, 8.0, 0.5, 1e-3, fs, fe, fn);
	EXPECT_EQ(mask, 0u);
	EXPECT_EQ(out.failure, failureShear);
	EXPECT_EQ(out.brokeNow, 2);
	EXPECT_NEAR(fs.norm(), 0.5 * 2.0, 1e-9);
}

TEST(Damping, CundallSecondOrderSigns)
{
	// eq. (9) F - alpha sgn(v)|F| with alpha 0.4: a force along the velocity loses 40 %, one against it gains 40 %
	EXPECT_DOUBLE_EQ(dampingIncrement(10.0, 2.0, 0.4, 0.0), -4.0);
	EXPECT_DOUBLE_EQ(dampingIncrement(-10.0, 2.0, 0.4, 0.0), -4.0);  // -10 against +v: -10 - 4 = -14
	EXPECT_DOUBLE_EQ(dampingIncrement(-10.0, -2.0, 0.4, 0.0), 4.0); // along -v: -10 + 4 = -6
	EXPECT_DOUBLE_EQ(dampingIncrement(10.0, 0.0, 0.4, 0.0), 0.0);   // no velocity, first order: undamped
	EXPECT_DOUBLE_EQ(dampingIncrement(0.0, 3.0, 0.4, 0.5), 0.0);
	// second order: the velocity half a step on, v + dt f / 2m = -1 + 0.5 * 10 = 4 > 0, so f is along it
	EXPECT_DOUBLE_EQ(dampingIncrement(10.0, -1.0, 0.4, 0.5), -4.0);
	EXPECT_DOUBLE_EQ(dampingIncrement(10.0, -1.0, 0.4, 0.05), 4.0); // -1 + 0.5 = -0.5 < 0: against it
}
