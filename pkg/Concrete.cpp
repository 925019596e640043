// yade-concrete: YADE functors of the paper's law; the physics is in ConcreteLaw.hpp.
#include "Concrete.hpp"
#include "AbiCheck.hpp"
#include <core/Clump.hpp>
#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <pkg/common/Sphere.hpp>
#include <pkg/dem/NewtonIntegrator.hpp>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <mutex>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <utility>
#ifdef YADE_OPENMP
#include <omp.h>
#endif

namespace yade {

YADE_PLUGIN((ConcreteMat)(ConcretePhys)(Ip2_ConcreteMat_ConcreteMat_ConcretePhys)(ConcreteConfinement)(Law2_ScGeom_ConcretePhys_Concrete)(ConcreteForceFlush)(ConcreteAffineDamping)(ConcreteRunningDamping)(ConcreteInteractionOrder)(ConcreteNewtonIntegrator));
CREATE_LOGGER(Ip2_ConcreteMat_ConcreteMat_ConcretePhys);
CREATE_LOGGER(Law2_ScGeom_ConcretePhys_Concrete);
CREATE_LOGGER(ConcreteAffineDamping);
CREATE_LOGGER(ConcreteRunningDamping);
CREATE_LOGGER(ConcreteNewtonIntegrator);

namespace {
	const char* badValue(const ConcreteMat& m)
	{
		return yade_concrete::badMaterialValue<Real>(m.young, m.poisson, m.frictionAngle, m.density, m.cohesion, m.tensileStrength);
	}
	std::string badValueMessage(const ConcreteMat& m, const char* attr)
	{
		const std::string a(attr);
		const Real        v = a == "young" ? m.young
		               : a == "poisson"       ? m.poisson
		               : a == "frictionAngle" ? m.frictionAngle
		               : a == "density"       ? m.density
		               : a == "cohesion"      ? m.cohesion
		                                      : m.tensileStrength;
		const char* rule = a == "young" ? "finite and > 0"
		        : a == "poisson"        ? "finite and >= 0 (it is the ratio ks/kn)"
		        : a == "frictionAngle"  ? "in [0, pi/2) radians"
		        : a == "density"        ? "finite and > 0"
		                                : ">= 0 (inf allowed: unbreakable)";
		return "ConcreteMat." + a + " = " + boost::lexical_cast<std::string>(v) + " is invalid: it must be " + rule;
	}
}

void ConcreteMat::validate() const
{
	if (const char* bad = badValue(*this)) throw std::invalid_argument(badValueMessage(*this, bad));
}

void Ip2_ConcreteMat_ConcreteMat_ConcretePhys::go(const shared_ptr<Material>& b1, const shared_ptr<Material>& b2, const shared_ptr<Interaction>& I)
{
	if (I->phys) return;
	const ConcreteMat* m1   = static_cast<const ConcreteMat*>(b1.get());
	const ConcreteMat* m2   = static_cast<const ConcreteMat*>(b2.get());
	const ScGeom*      geom = dynamic_cast<const ScGeom*>(I->geom.get());
	auto               phys = shared_ptr<ConcretePhys>(new ConcretePhys());
	I->phys                 = phys;
	// This runs inside InteractionLoop's OpenMP loop, where an exception would terminate yade: a bad material
	// (set after construction, bypassing ConcreteMat's checks) stops the run with a message instead, and the
	// contact gets no stiffness, so that nothing non-finite reaches a force.
	static const std::string abiProblem = ConcreteAbi::nativeProblem(); // once per process (thread-safe static)
	const char*              bad1       = badValue(*m1);
	const char*              bad2       = bad1 ? nullptr : badValue(*m2);
	if (bad1 || bad2 || !geom || !abiProblem.empty()) {
		const std::string msg = !abiProblem.empty() ? abiProblem
		        : !geom                             ? std::string("Ip2_ConcreteMat_ConcreteMat_ConcretePhys needs ScGeom (Ig2_Sphere_Sphere_ScGeom)")
		                                            : badValueMessage(bad1 ? *m1 : *m2, bad1 ? bad1 : bad2);
#pragma omp critical(concreteIp2Error)
		{
			if (materialError.empty()) {
				materialError = msg;
				LOG_ERROR(msg << "; simulation stopped.");
			}
			scene->stopAtIter = scene->iter + 1;
		}
		phys->kn = phys->ks = phys->tangensOfFrictionAngle = 0;
		return;
	}
	const Real R1 = geom->radius1, R2 = geom->radius2;
	phys->kn      = yade_concrete::normalStiffness<Real>(m1->young, R1, m2->young, R2);
	phys->ks      = yade_concrete::shearStiffness<Real>(m1->young, m1->poisson, R1, m2->young, m2->poisson, R2);
	phys->tangensOfFrictionAngle = math::tan(math::min(m1->frictionAngle, m2->frictionAngle));
	phys->tensileLimit           = yade_concrete::bondLimit<Real>(m1->tensileStrength, m2->tensileStrength, R1, R2);
	phys->cohesionLimit          = yade_concrete::bondLimit<Real>(m1->cohesion, m2->cohesion, R1, R2);
	// a bond of zero strength (T = C = 0) is no bond: the contact is plain friction from the start, with no reference shift
	phys->bonded = (cohesiveThresholdIter < 0 || scene->iter < cohesiveThresholdIter) && (phys->tensileLimit > 0 || phys->cohesionLimit > 0);
	if (weibullModulus > 0) {
		const Real f = yade_concrete::weibullFactor(yade_concrete::pairUniform(I->getId1(), I->getId2(), weibullSeed), double(weibullModulus));
		phys->tensileLimit *= f;
		phys->cohesionLimit *= f;
	}
	if (phys->bonded) {
		phys->refPenetration = geom->penetrationDepth;
#pragma omp atomic
		++bondsMade;
	}
}

namespace {
	using LawImpl = bool (Law2_ScGeom_ConcretePhys_Concrete::*)(ScGeom*, ConcretePhys*, Interaction*);
	// every instantiation of goImpl, indexed by its feature bits: 1 energy, 2 events, 4 confinement, 8 rolling, 16 buffered
	template <size_t... K> std::array<LawImpl, sizeof...(K)> goImpls(std::index_sequence<K...>)
	{
		return { { &Law2_ScGeom_ConcretePhys_Concrete::goImpl<bool(K & 1), bool(K & 2), bool(K & 4), bool(K & 8), bool(K & 16)>... } };
	}
	inline int threadNum()
	{
#ifdef YADE_OPENMP
		return omp_get_thread_num();
#else
		return 0;
#endif
	}
	inline int maxThreads()
	{
#ifdef YADE_OPENMP
		return omp_get_max_threads();
#else
		return 1;
#endif
	}
} // namespace

bool Law2_ScGeom_ConcretePhys_Concrete::go(shared_ptr<IGeom>& ig, shared_ptr<IPhys>& ip, Interaction* I)
{
	// Optional features are chosen here once per call by one well-predicted switch; each instantiation of goImpl
	// contains only the code its features need.
	ScGeom*       geom = static_cast<ScGeom*>(ig.get());
	ConcretePhys* phys = static_cast<ConcretePhys*>(ip.get());
	if (prefetchDistance > 0) prefetchAhead(I);
	const int flags = (scene->trackEnergy ? 1 : 0) | (recordEvents ? 2 : 0) | (confinementFactor > 0 && confinement ? 4 : 0) | (rollingFriction > 0 ? 8 : 0);
	if (jointElements > 0) {
		switch (flags & 3) {
			case 0: return goJoint<false, false>(geom, phys, I);
			case 1: return goJoint<true, false>(geom, phys, I);
			case 2: return goJoint<false, true>(geom, phys, I);
			default: return goJoint<true, true>(geom, phys, I);
		}
	}
	const bool buffered = buffersLive() && size_t(std::max(I->getId1(), I->getId2())) < bufferSize;
	if (flags == 0) // the paper's law: a direct call
		return buffered ? goImpl<false, false, false, false, true>(geom, phys, I) : goImpl<false, false, false, false, false>(geom, phys, I);
	static const auto impl = goImpls(std::make_index_sequence<32> {});
	return (this->*impl[flags | (buffered ? 16 : 0)])(geom, phys, I);
}

namespace {
	template <class T> inline void prefetchObject(const T* p, size_t bytes = sizeof(T))
	{
		const char* c = reinterpret_cast<const char*>(p);
		for (size_t b = 0; b < bytes; b += 64)
			__builtin_prefetch(c + b, 1, 3);
	}
} // namespace

// Three stages, each a pointer further down YADE's objects (the Interaction objects at 2d entries ahead, then at d
// their geometry, physics and Body objects, then at d/2 the bodies' State and shape), so that each stage reads only
// pointers whose memory an earlier stage already requested. Entries that are not real (the collider's potential
// pairs) are prefetched too: InteractionLoop reads their bodies as well. The entries ahead may belong to another
// thread's chunk: their pointers are only read (an aligned word) and prefetched, which never faults; in the sorted
// container (InteractionLoop.loopOnSortedInteractions) linIx is not the loop's index and the prefetch only misses.
void Law2_ScGeom_ConcretePhys_Concrete::prefetchAhead(const Interaction* I)
{
	const long k   = I->linIx;
	const int  tid = threadNum();
	if (k < 0 || tid >= maxPrefetchThreads) return;
	PrefetchCursor& c = prefetchCursors[tid];
	if (k <= c.last || k > c.far) c.far = c.near = c.nearest = k; // a new step, or this thread moved on to another chunk
	c.last = k;
	InteractionContainer& ic  = *scene->interactions;
	const long            end = long(ic.size()) - 1, d = prefetchDistance;
	for (const long e = std::min(end, k + 2 * d); c.far < e;)
		prefetchObject(ic[++c.far].get());
	const auto& bodies = *scene->bodies;
	const long  nb     = long(bodies.size());
	for (const long e = std::min(end, k + d); c.near < e;) {
		const Interaction* J = ic[++c.near].get();
		if (const IGeom* g = J->geom.get()) prefetchObject(g, sizeof(ScGeom));
		if (const IPhys* p = J->phys.get()) prefetchObject(p, sizeof(ConcretePhys));
		for (const long id : { long(J->getId1()), long(J->getId2()) })
			if (id >= 0 && id < nb) prefetchObject(bodies[id].get());
	}
	for (const long e = std::min(end, k + d / 2); c.nearest < e;) {
		const Interaction* J = ic[++c.nearest].get();
		for (const long id : { long(J->getId1()), long(J->getId2()) }) {
			if (id < 0 || id >= nb) continue;
			const Body* b = bodies[id].get();
			if (!b) continue;
			if (const State* s = b->state.get()) prefetchObject(s);
			if (const Shape* h = b->shape.get()) prefetchObject(h, sizeof(Sphere));
		}
	}
}

template <bool TrackEnergy, bool RecordEvents> bool Law2_ScGeom_ConcretePhys_Concrete::goJoint(ScGeom* geom, ConcretePhys* phys, Interaction* I)
{
	const Vector3r& n = geom->normal;
	const int       N = math::min(jointElements, yade_concrete::maxJointElements);
	if (phys->jointMask == -1) { // the law's first step on this contact
		if (phys->bonded) {
			phys->jointMask = int((1u << N) - 1u);
			phys->jointAxis = n.cross(math::abs(n[0]) < 0.9 ? Vector3r::UnitX() : Vector3r::UnitY()).normalized();
		} else
			phys->jointMask = -2;
	}
	if (phys->jointMask == -2) return goImpl<TrackEnergy, RecordEvents, false, false, false>(geom, phys, I); // never bonded: the plain law
	Vector3r& fs = geom->rotate(phys->shearForce);
	fs -= phys->ks * geom->shearIncrement();
	Vector3r& t1 = geom->rotate(phys->jointAxis);
	t1 -= n.dot(t1) * n;
	t1.normalize();
	Vector3r& th = geom->rotate(phys->jointRotation);
	Vector3r  dr = (Body::byId(I->getId2(), scene)->state->angVel - Body::byId(I->getId1(), scene)->state->angVel) * scene->dt;
	th += dr;
	th -= n.dot(th) * n;
	const Vector3r t2   = n.cross(t1);
	const Real     rmin = math::min(geom->radius1, geom->radius2);
	const Real     rc   = yade_concrete::jointCentroidRadius(N, Real(jointRadius * rmin));
	Real           d[yade_concrete::maxJointElements], fe[yade_concrete::maxJointElements];
	Vector3r       xn[yade_concrete::maxJointElements];
	const Real     twoPi = Real(2 * 3.14159265358979323846);
	for (int e = 0; e < N; ++e) {
		const Real phi = (e + Real(0.5)) * twoPi / N;
		xn[e]          = (rc * (math::cos(phi) * t1 + math::sin(phi) * t2)).cross(n);
		d[e]           = th.dot(xn[e]);
	}
	unsigned   mask = unsigned(phys->jointMask);
	Real       fn   = 0;
	const auto out  = yade_concrete::jointStep(mask, N, Real(geom->penetrationDepth - phys->refPenetration), d, phys->kn, phys->tensileLimit,
                                                 phys->cohesionLimit, phys->tangensOfFrictionAngle, Real(jointOpenLimit * rmin), fs, fe, fn);
	phys->jointMask = int(mask);
	phys->bonded    = mask != 0;
	if (!(math::isfinite(fn) && math::isfinite(fs[0] + fs[1] + fs[2]) && math::isfinite(th[0] + th[1] + th[2]))) return stopOnNonFinite(phys, I);
	if (out.failure != yade_concrete::failureNone) // the last bonded element broke: the bond is gone
		bondBroke<RecordEvents>(phys, geom, I, out.failure, fn, fs.norm());
	if (TrackEnergy) {
		if (out.slip > 0 && phys->ks > 0) scene->energy->add(Real(out.slip) * fs.norm() / phys->ks, "plastDissip", plastDissipIx, /*reset*/ false);
	}
	if (!out.keep) return false;
	phys->normalForce = fn * n;
	Vector3r m2       = Vector3r::Zero(); // bending moment of the interface on body 2
	for (int e = 0; e < N; ++e)
		m2 += fe[e] * xn[e];
	if (TrackEnergy) {
		Real eb = 0; // elastic energy of the elements: sum F_e^2 / (2 kn/N), plus the shear spring
		for (int e = 0; e < N; ++e)
			eb += fe[e] * fe[e];
		eb = phys->kn > 0 ? eb * N / (2 * phys->kn) : Real(0);
		scene->energy->add(eb + (phys->ks > 0 ? fs.squaredNorm() / (2 * phys->ks) : Real(0)), "elastPotential", elastPotentialIx, /*reset*/ true);
	}
	const Vector3r force = -phys->normalForce - fs;
	const int      id1 = I->getId1(), id2 = I->getId2();
	scene->forces.addForce(id1, force);
	scene->forces.addForce(id2, -force);
	scene->forces.addTorque(id1, (geom->radius1 - 0.5 * geom->penetrationDepth) * geom->normal.cross(force) - m2);
	scene->forces.addTorque(id2, (geom->radius2 - 0.5 * geom->penetrationDepth) * geom->normal.cross(force) + m2);
	return true;
}

bool Law2_ScGeom_ConcretePhys_Concrete::stopOnNonFinite(ConcretePhys* phys, const Interaction* I)
{
#pragma omp critical(concreteLaw2Error)
	{
		if (numericError.empty()) {
			numericError = "non-finite contact force between bodies " + boost::lexical_cast<std::string>(I->getId1()) + " and "
			        + boost::lexical_cast<std::string>(I->getId2()) + " at iteration " + boost::lexical_cast<std::string>(scene->iter)
			        + " (time step above the critical one?)";
			LOG_ERROR(numericError << "; simulation stopped.");
		}
		scene->stopAtIter = scene->iter + 1;
	}
	phys->normalForce = phys->shearForce = Vector3r::Zero();
	return true; // the interaction stays; the run stops at the next iteration
}

template <bool RecordEvents>
void Law2_ScGeom_ConcretePhys_Concrete::bondBroke(ConcretePhys* phys, const ScGeom* geom, const Interaction* I, int failure, Real fn, Real fs)
{
	phys->failureMode = failure;
	if (failure == yade_concrete::failureTension) {
#pragma omp atomic
		++bondsBrokenTension;
	} else {
#pragma omp atomic
		++bondsBrokenShear;
	}
	if (RecordEvents) {
		const Vector3r& p             = geom->contactPoint;
		const Real      e[eventWidth] = { Real(scene->iter), scene->time, Real(I->getId1()), Real(I->getId2()), p[0], p[1], p[2], Real(failure), fn, fs };
#pragma omp critical(concreteLaw2Events)
		breakEventData.insert(breakEventData.end(), e, e + eventWidth);
	}
}

void ConcreteConfinement::action()
{
	const size_t n = scene->bodies->size();
	meanStress.assign(n, 0);
	if (perContact) contacts.assign(n, 0);
	const auto share = [this](Real fn, Real branch, Real radius) {
		return signedStress ? yade_concrete::signedMeanStressShare(fn, branch, radius) : yade_concrete::meanStressShare(fn, branch, radius);
	};
	for (const auto& I : *scene->interactions) {
		if (!I->isReal()) continue;
		if (const ConcretePhys* p = dynamic_cast<const ConcretePhys*>(I->phys.get())) { // sphere-sphere: each side carries half the overlap
			const ScGeom* g  = static_cast<const ScGeom*>(I->geom.get()); // ConcretePhys is made on ScGeom only (Ip2)
			const Real    fn = p->normalForce.dot(g->normal);
			const Real    h  = 0.5 * g->penetrationDepth;
			meanStress[I->getId1()] += share(fn, Real(g->radius1 - h), Real(g->radius1));
			meanStress[I->getId2()] += share(fn, Real(g->radius2 - h), Real(g->radius2));
			if (perContact) {
				++contacts[I->getId1()];
				++contacts[I->getId2()];
			}
		} else if (allContacts) { // another contact (a platen): only its sphere side, which carries the whole overlap
			const NormPhys* np = dynamic_cast<const NormPhys*>(I->phys.get());
			const ScGeom*   g  = dynamic_cast<const ScGeom*>(I->geom.get());
			if (!np || !g) continue;
			const Real fn = np->normalForce.dot(g->normal);
			for (const Body::id_t id : { I->getId1(), I->getId2() }) {
				const Body* b = Body::byId(id, scene).get();
				if (!b || !dynamic_cast<const Sphere*>(b->shape.get())) continue;
				const Real r = (id == I->getId1()) ? g->radius1 : g->radius2;
				meanStress[id] += share(fn, Real(r - g->penetrationDepth), r);
				if (perContact) ++contacts[id];
			}
		}
	}
	if (!perContact) return;
	long   zsum = 0;
	size_t np   = 0;
	for (const int z : contacts)
		if (z > 0) {
			zsum += z;
			++np;
		}
	meanCoordination = np ? Real(zsum) / Real(np) : Real(0);
	for (size_t i = 0; i < n; ++i)
		meanStress[i] = yade_concrete::perContactMeanStress(meanStress[i], contacts[i], meanCoordination);
}

template <bool TrackEnergy, bool RecordEvents, bool Confinement, bool Rolling, bool Buffered>
bool Law2_ScGeom_ConcretePhys_Concrete::goImpl(ScGeom* geom, ConcretePhys* phys, Interaction* I)
{
	const Real fn = yade_concrete::normalForce(phys->kn, geom->penetrationDepth, phys->refPenetration);
	Vector3r&  fs = geom->rotate(phys->shearForce);
	fs -= phys->ks * geom->shearIncrement();
	Real tensileLimit = phys->tensileLimit, cohesionLimit = phys->cohesionLimit;
	if (Confinement && phys->bonded) {
		const std::vector<Real>& ms = confinement->meanStress;
		const size_t             i1 = I->getId1(), i2 = I->getId2();
		if (i1 < ms.size() && i2 < ms.size()) {
			const Real rmin = math::min(geom->radius1, geom->radius2);
			tensileLimit    = yade_concrete::confinedLimit(tensileLimit, confinementFactor, rmin, ms[i1], ms[i2], confinementCap);
			cohesionLimit   = yade_concrete::confinedLimit(cohesionLimit, confinementFactor, rmin, ms[i1], ms[i2], confinementCap);
		}
	}
	const bool                   wasBonded = phys->bonded;
	const yade_concrete::Outcome out       = yade_concrete::step(phys->bonded, fn, fs, tensileLimit, cohesionLimit, phys->tangensOfFrictionAngle);
	if (!(math::isfinite(fn) && math::isfinite(fs[0] + fs[1] + fs[2]))) return stopOnNonFinite(phys, I);
	if (wasBonded && out.failure != yade_concrete::failureNone) bondBroke<RecordEvents>(phys, geom, I, out.failure, fn, fs.norm());
	if (TrackEnergy) {
		if (out.slip > 0 && phys->ks > 0)
			scene->energy->add(Real(out.slip) * fs.norm() / phys->ks, "plastDissip", plastDissipIx, /*reset*/ false);
	}
	if (!out.keep) return false;
	phys->normalForce = fn * geom->normal;
	if (Rolling) {
		// relative rotation increment, tangent part; moment rotated with the contact frame like Fs
		const Vector3r& n  = geom->normal;
		Vector3r&       m  = geom->rotate(phys->rollingMoment);
		Vector3r        dr = (Body::byId(I->getId2(), scene)->state->angVel - Body::byId(I->getId1(), scene)->state->angVel) * scene->dt;
		dr -= n.dot(dr) * n;
		m += (rollingStiffness * phys->ks * geom->radius1 * geom->radius2) * dr;
		m -= n.dot(m) * n;
		const Real mslip = yade_concrete::rollingStep(m, fn, rollingFriction, math::min(geom->radius1, geom->radius2));
		if (TrackEnergy && mslip > 0 && rollingStiffness > 0 && phys->ks > 0)
			scene->energy->add(mslip * m.norm() / (rollingStiffness * phys->ks * geom->radius1 * geom->radius2), "plastDissip", plastDissipIx, false);
		if (Buffered) {
			std::vector<Vector3r>& tb = torqueBuffer[threadNum()];
			tb[I->getId1()] += m;
			tb[I->getId2()] -= m;
		} else {
			scene->forces.addTorque(I->getId1(), m);
			scene->forces.addTorque(I->getId2(), -m);
		}
	}
	if (TrackEnergy)
		scene->energy->add(yade_concrete::elasticEnergy(phys->kn, fn, phys->ks, fs.squaredNorm()), "elastPotential", elastPotentialIx, /*reset*/ true);
	const Vector3r force = -phys->normalForce - fs;
	const int      id1 = I->getId1(), id2 = I->getId2();
	const Vector3r t1 = (geom->radius1 - 0.5 * geom->penetrationDepth) * geom->normal.cross(force);
	const Vector3r t2 = (geom->radius2 - 0.5 * geom->penetrationDepth) * geom->normal.cross(force);
	if (Buffered) { // this thread's arrays (ConcreteForceFlush adds them to O.forces after the loop)
		const int              th = threadNum();
		std::vector<Vector3r>& fb = forceBuffer[th];
		std::vector<Vector3r>& tb = torqueBuffer[th];
		fb[id1] += force;
		fb[id2] -= force;
		tb[id1] += t1;
		tb[id2] += t2;
	} else {
		scene->forces.addForce(id1, force);
		scene->forces.addForce(id2, -force);
		scene->forces.addTorque(id1, t1);
		scene->forces.addTorque(id2, t2);
	}
	return true;
}

bool Law2_ScGeom_ConcretePhys_Concrete::buffersLive()
{
	const long it = scene->iter;
	if (bufferIter != it) return false;
	if (bufferCheckedIter.load(std::memory_order_acquire) == it) return bufferLive;
#pragma omp critical(concreteForceFlushCheck)
	{
		if (bufferCheckedIter.load(std::memory_order_relaxed) != it) {
			bool found = false;
			for (const auto& e : scene->engines) {
				const ConcreteForceFlush* f = dynamic_cast<const ConcreteForceFlush*>(e.get());
				if (f && !f->dead && f->law.get() == this) found = true;
			}
			// an armed law whose flush engine was taken away (or made dead) adds to O.forces directly, and so does a
			// step run with more OpenMP threads than the buffers were made for
			bufferLive = found && forceBuffer.size() >= size_t(maxThreads());
			bufferCheckedIter.store(it, std::memory_order_release);
		}
	}
	return bufferLive;
}

void ConcreteInteractionOrder::action()
{
	InteractionContainer&                ic = *scene->interactions;
	const std::lock_guard<std::mutex>    lock(ic.drawloopmutex); // the OpenGL view walks the container too
	std::vector<shared_ptr<Interaction>> all(ic.begin(), ic.end());
	const size_t                         n = all.size();
	std::sort(all.begin(), all.end(), [](const shared_ptr<Interaction>& a, const shared_ptr<Interaction>& b) {
		return std::less<const Interaction*>()(a.get(), b.get());
	});
	moved = 0;
	for (size_t i = 0; i < n; i++) {
		if (ic[i] != all[i]) moved++;
		ic[i]         = all[i];
		ic[i]->linIx = int(i);
	}
}

void ConcreteForceFlush::action()
{
	if (!law) throw std::invalid_argument("ConcreteForceFlush.law is not set: give it the Law2_ScGeom_ConcretePhys_Concrete of the InteractionLoop");
	Law2_ScGeom_ConcretePhys_Concrete& L = *law;
	const size_t                       threads = L.forceBuffer.size();
	// one body's sums over the threads' buffers, which it zeroes
	const auto take = [&L, threads](size_t id, Vector3r& f, Vector3r& t) {
		f = t = Vector3r::Zero();
		for (size_t th = 0; th < threads; th++) {
			f += L.forceBuffer[th][id];
			t += L.torqueBuffer[th][id];
			L.forceBuffer[th][id] = L.torqueBuffer[th][id] = Vector3r::Zero();
		}
	};
	if (L.bufferIter == scene->iter && parallel) { // armed: every thread sums its share of the bodies into the synced array
		ForceContainer& fc = scene->forces;
		// the summed array as long as the buffers (sync resizes it when a thread's largest id grows), then the other
		// laws' per-thread forces into it (sync adds and zeroes them); addForceUnsynced writes only the body's own entry
		if (L.bufferSize > 0) fc.addMaxId(Body::id_t(L.bufferSize - 1));
		fc.sync();
		const long nb = long(L.bufferSize);
#pragma omp parallel for schedule(static)
		for (long id = 0; id < nb; id++) {
			Vector3r f, t;
			take(size_t(id), f, t);
			if (f != Vector3r::Zero()) fc.addForceUnsynced(Body::id_t(id), f);
			if (t != Vector3r::Zero()) fc.addTorqueUnsynced(Body::id_t(id), t);
		}
	} else if (L.bufferIter == scene->iter) { // armed, on one thread: one add per body
		for (size_t id = 0; id < L.bufferSize; id++) {
			Vector3r f, t;
			take(id, f, t);
			if (f != Vector3r::Zero()) scene->forces.addForce(Body::id_t(id), f);
			if (t != Vector3r::Zero()) scene->forces.addTorque(Body::id_t(id), t);
		}
	} else { // not armed (first step, or the engine was away): nothing was buffered, start from zero
		for (size_t th = 0; th < threads; th++) {
			std::fill(L.forceBuffer[th].begin(), L.forceBuffer[th].end(), Vector3r::Zero());
			std::fill(L.torqueBuffer[th].begin(), L.torqueBuffer[th].end(), Vector3r::Zero());
		}
	}
	// arm for the next step: one zeroed array per OpenMP thread, as long as the body container
	const size_t n = scene->bodies->size(), want = size_t(maxThreads());
	if (threads != want || L.bufferSize != n) {
		L.forceBuffer.resize(want);
		L.torqueBuffer.resize(want);
		for (size_t th = 0; th < want; th++) {
			L.forceBuffer[th].assign(n, Vector3r::Zero());
			L.torqueBuffer[th].assign(n, Vector3r::Zero());
		}
		L.bufferSize = n;
	}
	L.bufferIter = scene->iter + 1;
}

namespace {
	// the bodies the damping engines damp (and ConcreteAffineDamping fits): those NewtonIntegrator moves and damps, a clump as one body
	inline bool dampedBody(const shared_ptr<Body>& b) { return b && b->isDynamic() && !b->isClumpMember() && b->state->isDamped && b->state->mass > 0; }

	// a damping engine's alpha in [0, 1), and NewtonIntegrator's own damping off (the bodies would be damped twice)
	void checkDampingEngine(Scene* scene, const char* name, Real damping)
	{
		if (!(damping >= 0 && damping < 1)) {
			std::ostringstream msg;
			msg << name << ".damping = " << damping << " is invalid: it must be in [0, 1)";
			throw std::invalid_argument(msg.str());
		}
		for (const auto& e : scene->engines) {
			const NewtonIntegrator* newton = dynamic_cast<const NewtonIntegrator*>(e.get());
			if (newton && !newton->dead && newton->damping != 0) {
				scene->stopAtIter = scene->iter + 1;
				std::ostringstream msg;
				msg << name << ": NewtonIntegrator.damping is " << newton->damping
				    << ", so every body would be damped twice; set it to 0 (this engine does the damping)";
				throw std::invalid_argument(msg.str());
			}
		}
	}

	// eq. (9)'s change (df, dm) of the force and torque (f, m) acting on one body with velocity and spin fluctuation (vf, wf)
	inline void dampingChange(const Body& b, Real dt, Real damping, const Vector3r& f, const Vector3r& m, const Vector3r& vf, const Vector3r& wf, Vector3r& df, Vector3r& dm)
	{
		const State& st = *b.state;
		for (int k = 0; k < 3; k++) {
			df[k] = yade_concrete::dampingIncrement(f[k], vf[k], damping, Real(0.5) * dt / st.mass);
			dm[k] = yade_concrete::dampingIncrement(m[k], wf[k], damping, b.isAspherical() || st.inertia[k] <= 0 ? Real(0) : Real(0.5) * dt / st.inertia[k]);
		}
	}

	// a body's velocity and spin fluctuation about ConcreteAffineDamping's fitted field
	inline Vector3r affineVelFluct(const ConcreteAffineDamping& d, const State& st) { return st.vel - d.meanVel - d.velGrad * (st.pos - d.center); }
	inline Vector3r affineSpinFluct(const ConcreteAffineDamping& d, const State& st) { return st.angVel - d.spin; }

	// eq. (9) on one body's velocity and spin fluctuation (vf, wf): adds the damping's change of its force and torque
	// to the synced container, one body per call (race-free across bodies); returns the step's dissipated energy
	// (0 without trackEnergy)
	inline Real dampFluctuation(Scene* scene, const shared_ptr<Body>& b, const Vector3r& vf, const Vector3r& wf, Real damping)
	{
		const State&     st = *b->state;
		const Body::id_t id = b->getId();
		const Real       dt = scene->dt;
		Vector3r         f = scene->forces.getForce(id), m = scene->forces.getTorque(id);
		if (b->isClump()) b->shape->cast<Clump>().addForceTorqueFromMembers(&st, scene, f, m);
		Vector3r df, dm;
		dampingChange(*b, dt, damping, f, m, vf, wf, df, dm);
		scene->forces.addForceUnsynced(id, df);
		scene->forces.addTorqueUnsynced(id, dm);
		return scene->trackEnergy ? (vf.cwiseAbs().dot(f.cwiseAbs()) + wf.cwiseAbs().dot(m.cwiseAbs())) * damping * dt : Real(0);
	}
}

bool ConcreteAffineDamping::fit()
{
	const BodyContainer& bodies  = *scene->bodies;
	const long           n       = long(bodies.size());
	const int            threads = maxThreads();
	if (sums.size() != size_t(threads)) sums.resize(threads);
	for (auto& s : sums)
		s = FitSums();
	// the fit's sums about a reference point (the first damped body), so that nothing cancels far from the origin
	Vector3r ref = Vector3r::Zero();
	for (long i = 0; i < n; i++)
		if (dampedBody(bodies[i])) {
			ref = bodies[i]->state->pos;
			break;
		}
#pragma omp parallel for schedule(static)
	for (long i = 0; i < n; i++) {
		const shared_ptr<Body>& b = bodies[i];
		if (!dampedBody(b)) continue;
		const State& st = *b->state;
		FitSums&     s  = sums[threadNum()];
		const Real   m  = st.mass;
		const Vector3r d = st.pos - ref;
		s.mass += m;
		s.mx += m * d;
		s.mv += m * st.vel;
		s.mxx += m * d * d.transpose();
		s.mvx += m * st.vel * d.transpose();
	}
	FitSums t;
	for (const auto& s : sums) {
		t.mass += s.mass;
		t.mx += s.mx;
		t.mv += s.mv;
		t.mxx += s.mxx;
		t.mvx += s.mvx;
	}
	if (t.mass <= 0) return false; // nothing to damp
	const Vector3r xc = t.mx / t.mass, v0 = t.mv / t.mass;
	const Matrix3r S = t.mxx - t.mass * xc * xc.transpose(), B = t.mvx - t.mass * v0 * xc.transpose();
	// G = B S^-1 in the least-squares sense: S is singular for bodies on a plane or a line (G is then the
	// minimum-norm fit), and for one body (G = 0)
	const Real tol = 1e-12 * S.trace();
	Matrix3r   G   = Matrix3r::Zero();
	if (S.trace() > 0) {
		Eigen::JacobiSVD<Matrix3r> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
		Vector3r                   inv = Vector3r::Zero();
		for (int k = 0; k < 3; k++)
			if (svd.singularValues()[k] > tol) inv[k] = 1 / svd.singularValues()[k];
		G = B * svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
	}
	velGrad = G;
	meanVel = v0;
	spin    = Vector3r(0.5 * (G(2, 1) - G(1, 2)), 0.5 * (G(0, 2) - G(2, 0)), 0.5 * (G(1, 0) - G(0, 1))); // the field's rotation
	center  = ref + xc;
	return true;
}

void ConcreteAffineDamping::action()
{
	checkDampingEngine(scene, "ConcreteAffineDamping", damping);
	scene->forces.sync();
	handedOver = -1;
	if (!fit()) return; // nothing to damp
	// a live ConcreteNewtonIntegrator after this engine that names it, and takes this step through its own pass, applies
	// the damping (one before it would integrate before the fit: this engine applies it then)
	bool after = false;
	for (const auto& e : scene->engines) {
		if (e.get() == this) after = true;
		const ConcreteNewtonIntegrator* newton = dynamic_cast<const ConcreteNewtonIntegrator*>(e.get());
		if (after && newton && !newton->dead && newton->affineDamping.get() == this && ConcreteNewtonIntegrator::ownPass(scene)) {
			handedOver = scene->iter;
			return;
		}
	}
	const BodyContainer& bodies = *scene->bodies;
	const long           n      = long(bodies.size());
	const bool           energy = scene->trackEnergy;
#pragma omp parallel for schedule(static)
	for (long i = 0; i < n; i++) {
		const shared_ptr<Body>& b = bodies[i];
		if (!dampedBody(b)) continue;
		const State&   st = *b->state;
		const Real     e  = dampFluctuation(scene, b, affineVelFluct(*this, st), affineSpinFluct(*this, st), damping);
		if (energy) sums[threadNum()].dissipated += e;
	}
	if (energy) {
		Real e = 0;
		for (const auto& s : sums)
			e += s.dissipated;
		scene->energy->add(e, "nonviscDamp", nonviscDampIx, false);
	}
}

// NewtonIntegrator's step for aperiodic scenes without energy tracking, its per-body arithmetic unchanged
// (pkg/dem/NewtonIntegrator.cpp of YADE 2023.02a), with the displacement flags' maxima kept per thread
namespace {
	// the collider's flag of one body (NewtonIntegrator::saveMaximaDisplacement): 0 without a bound (not counted), 0.5
	// inside its sweep length, 2 beyond it
	inline Real displacementFlag(const Body& b)
	{
		if (!b.bound) return 0;
		const Vector3r disp    = b.state->pos - b.bound->refPos;
		const Real     maxDisp = math::max(math::abs(disp[0]), math::max(math::abs(disp[1]), math::abs(disp[2])));
		return (!maxDisp || maxDisp < b.bound->sweepLength) ? Real(0.5) : Real(2);
	}
	// what Clump::moveMembers calls for each member: its flag into this thread's maximum
	struct FlagMax {
		Real value = 0;
		void saveMaximaDisplacement(const shared_ptr<Body>& b) { value = math::max(value, displacementFlag(*b)); }
	};
	inline Vector3r accelWithGravity(const Vector3r& f, Real mass, int blocked, const Vector3r& g)
	{
		if (blocked == 0) return (f / mass + g);
		Vector3r ret(Vector3r::Zero());
		for (int i = 0; i < 3; i++)
			if (!(blocked & State::axisDOF(i, false))) ret[i] += f[i] / mass + g[i];
		return ret;
	}
	inline Vector3r accelWithoutGravity(const Vector3r& f, Real mass, int blocked)
	{
		if (blocked == 0) return (f / mass);
		Vector3r ret(Vector3r::Zero());
		for (int i = 0; i < 3; i++)
			if (!(blocked & State::axisDOF(i, false))) ret[i] += f[i] / mass;
		return ret;
	}
	inline Vector3r unblockedGravity(int blocked, const Vector3r& g)
	{
		if (blocked == 0) return (g);
		Vector3r ret(Vector3r::Zero());
		for (int i = 0; i < 3; i++)
			if (!(blocked & State::axisDOF(i, false))) ret[i] = g[i];
		return ret;
	}
	inline Vector3r angAccel(const Vector3r& torque, const Vector3r& inertia, int blocked)
	{
		if (blocked == 0) return torque.cwiseQuotient(inertia);
		Vector3r ret(Vector3r::Zero());
		for (int i = 0; i < 3; i++)
			if (!(blocked & State::axisDOF(i, true))) ret[i] += torque[i] / inertia[i];
		return ret;
	}
	// NewtonIntegrator's damping of the absolute velocity: second order on accelerations, first order on a torque
	inline void damp2nd(Real damping, Real dt, const Vector3r& vel, Vector3r& accel)
	{
		for (int i = 0; i < 3; i++)
			accel[i] *= 1 - damping * math::sign(accel[i] * (vel[i] + 0.5 * dt * accel[i]));
	}
	inline void damp1st(Real damping, Vector3r& force, const Vector3r& vel)
	{
		for (int i = 0; i < 3; i++)
			force[i] *= 1 - damping * math::sign(force[i] * vel[i]);
	}
	inline void sphericalRotate(State* state, Real dt)
	{
		const Real angle2 = state->angVel.squaredNorm();
		if (angle2 != 0) {
			const Real  angle = sqrt(angle2);
			Quaternionr q(AngleAxisr(angle * dt, state->angVel / angle));
			state->ori = q * state->ori;
		}
		state->ori.normalize();
	}
	inline Quaternionr dotQ(const Vector3r& angVel, const Quaternionr& Q)
	{
		Quaternionr d;
		d.w() = (-Q.x() * angVel[0] - Q.y() * angVel[1] - Q.z() * angVel[2]) / 2;
		d.x() = (Q.w() * angVel[0] - Q.z() * angVel[1] + Q.y() * angVel[2]) / 2;
		d.y() = (Q.z() * angVel[0] + Q.w() * angVel[1] - Q.x() * angVel[2]) / 2;
		d.z() = (-Q.y() * angVel[0] + Q.x() * angVel[1] + Q.w() * angVel[2]) / 2;
		return d;
	}
	// [Allen1989]'s integrator of an aspherical body's rotation (NewtonIntegrator::leapfrogAsphericalRotate)
	inline void asphericalRotate(State* state, Real dt, const Vector3r& M, bool densityScaling)
	{
		const Matrix3r A     = state->ori.conjugate().toRotationMatrix();
		const Vector3r l_n   = state->angMom + dt / 2. * M;
		const Vector3r l_b_n = A * l_n;
		Vector3r       angVel_b_n = l_b_n.cwiseQuotient(state->inertia);
		if (densityScaling) angVel_b_n *= state->densityScaling;
		const Quaternionr dotQ_n = dotQ(angVel_b_n, state->ori);
		const Quaternionr Q_half = Quaternionr(state->ori.coeffs() + dt / 2. * dotQ_n.coeffs());
		state->angMom += dt * M;
		const Vector3r l_b_half      = A * state->angMom;
		Vector3r       angVel_b_half = l_b_half.cwiseQuotient(state->inertia);
		if (densityScaling) angVel_b_half *= state->densityScaling;
		const Quaternionr dotQ_half = dotQ(angVel_b_half, Q_half);
		state->ori                  = Quaternionr(state->ori.coeffs() + dt * dotQ_half.coeffs());
		state->angVel               = state->ori * angVel_b_half;
		state->ori.normalize();
	}
}

bool ConcreteNewtonIntegrator::ownPass(const Scene* s) { return !s->isPeriodic && !s->trackEnergy && !s->bodies->useRedirection; }

template <bool Absolute, bool Affine> void ConcreteNewtonIntegrator::integrate(const ConcreteAffineDamping* affine)
{
	const Real           dt     = scene->dt;
	const BodyContainer& bodies = *scene->bodies;
	const long           n      = long(bodies.size());
	const int            threads = maxThreads();
	if (threadMax.size() != size_t(threads)) threadMax.resize(threads);
	for (auto& t : threadMax)
		t.value = 0; // a thread that gets no body keeps 0
	ForceContainer& forces = scene->forces;
#pragma omp parallel
	{
		FlagMax flags; // this thread's, in a register
#pragma omp for schedule(static)
		for (long i = 0; i < n; i++) {
			const shared_ptr<Body>& b = bodies[i];
			if (!b || b->isClumpMember()) continue;
			if ((mask > 0) and not b->maskCompatible(mask)) continue;
#ifdef YADE_MPI
			if (scene->subdomain != b->subdomain or (b->getIsSubdomain() or b->getIsFluidDomainBbox())) continue;
#endif
			State*           state = b->state.get();
			const Body::id_t id    = b->getId();
			Vector3r         f, m;
			if (b->isClump()) { // as ConcreteAffineDamping then NewtonIntegrator do it, through the container
				if (Affine && dampedBody(b)) dampFluctuation(scene, b, affineVelFluct(*affine, *state), affineSpinFluct(*affine, *state), affine->damping);
				f = m = Vector3r::Zero();
				b->shape->cast<Clump>().addForceTorqueFromMembers(state, scene, f, m);
				forces.addTorqueUnsynced(id, m);
				forces.addForceUnsynced(id, f);
				f = forces.getForce(id);
				m = forces.getTorque(id);
			} else {
				f = forces.getForce(id);
				m = forces.getTorque(id);
				if (Affine && dampedBody(b)) { // the change ConcreteAffineDamping would have added to O.forces
					Vector3r df, dm;
					dampingChange(*b, dt, affine->damping, f, m, affineVelFluct(*affine, *state), affineSpinFluct(*affine, *state), df, dm);
					f += df;
					m += dm;
				}
			}
			const Vector3r& fluctVel = state->vel; // aperiodic: the absolute velocity
			const bool useAspherical = (exactAsphericalRot && b->isAspherical() && ((state->blockedDOFs & State::DOF_RXRYRZ) == State::DOF_NONE));
			if (state->blockedDOFs != State::DOF_ALL) {
				Vector3r linAccel;
				if (dampGravity) {
					linAccel = accelWithGravity(f, state->mass, state->blockedDOFs, gravity);
					if (densityScaling) linAccel *= state->densityScaling;
					if (Absolute && state->isDamped) damp2nd(damping, dt, fluctVel, linAccel);
				} else {
					linAccel = accelWithoutGravity(f, state->mass, state->blockedDOFs);
					if (Absolute && state->isDamped) damp2nd(damping, dt, fluctVel, linAccel);
					linAccel += unblockedGravity(state->blockedDOFs, gravity);
					if (densityScaling) linAccel *= state->densityScaling;
				}
				state->vel += dt * linAccel;
				if (!useAspherical) {
					Vector3r a = angAccel(m, state->inertia, state->blockedDOFs);
					if (densityScaling) a *= state->densityScaling;
					if (Absolute && state->isDamped) damp2nd(damping, dt, state->angVel, a);
					state->angVel += dt * a;
				} else {
					for (int k = 0; k < 3; k++)
						if (state->blockedDOFs & State::axisDOF(k, true)) m[k] = 0;
					if (Absolute && state->isDamped) damp1st(damping, m, state->angVel);
				}
			}
			state->pos += state->vel * dt;
			if (!useAspherical) sphericalRotate(state, dt);
			else
				asphericalRotate(state, dt, m, densityScaling);
			flags.value = math::max(flags.value, displacementFlag(*b));
			if (b->isClump()) Clump::moveMembers(b, scene, &flags);
		}
		threadMax[threadNum()].value = flags.value;
	}
	maxVelocitySq = 0;
	for (const auto& t : threadMax)
		maxVelocitySq = math::max(maxVelocitySq, t.value);
}

void ConcreteNewtonIntegrator::action()
{
	if (!ownPass(scene)) { // periodic cells, energy tracking, MPI's redirected bodies: NewtonIntegrator's own step
		yadeSteps++;
		NewtonIntegrator::action();
		return;
	}
	ownSteps++;
	scene->forces.sync();
	if (warnNoForceReset && scene->forces.lastReset < scene->iter)
		LOG_WARN("O.forces last reset in step " << scene->forces.lastReset << ", while the current step is " << scene->iter
		                                        << ". Did you forget to include ForceResetter in O.engines?");
	// a user's change of the cell's velocity gradient takes effect here, as in NewtonIntegrator
	if (scene->cell->velGradChanged || scene->cell->nextVelGrad != Matrix3r::Zero()) {
		scene->cell->velGrad        = scene->cell->nextVelGrad;
		scene->cell->velGradChanged = 0;
		scene->cell->nextVelGrad    = Matrix3r::Zero();
	}
	const ConcreteAffineDamping* affine = affineDamping && affineDamping->handedOver == scene->iter ? affineDamping.get() : nullptr;
	const bool                   absolute = damping != 0;
	if (affine && absolute) integrate<true, true>(affine);
	else if (affine)
		integrate<false, true>(affine);
	else if (absolute)
		integrate<true, false>(nullptr);
	else
		integrate<false, false>(nullptr);
}

void ConcreteRunningDamping::action()
{
	checkDampingEngine(scene, "ConcreteRunningDamping", damping);
	if (!(std::isfinite(timeScale) && timeScale > 0)) {
		std::ostringstream msg;
		msg << "ConcreteRunningDamping.timeScale = " << timeScale << " is invalid: it must be finite and > 0 (the running mean's time scale, s)";
		throw std::invalid_argument(msg.str());
	}
	scene->forces.sync();
	const BodyContainer& bodies = *scene->bodies;
	const long           n      = long(bodies.size());
	if (long(meanVel.size()) != n || long(meanAngVel.size()) != n || long(seen.size()) != n) { // bodies added (or a loaded scene)
		meanVel.resize(n, Vector3r::Zero());
		meanAngVel.resize(n, Vector3r::Zero());
		seen.resize(n, 0);
	}
	const int threads = maxThreads();
	if (dissipated.size() != size_t(threads)) dissipated.resize(threads);
	for (auto& d : dissipated)
		d.value = 0;
	const Real dt     = scene->dt;
	const Real w      = -std::expm1(-dt / timeScale); // 1 - exp(-dt / tau): the running mean's weight of this step
	const bool energy = scene->trackEnergy;
#pragma omp parallel for schedule(static)
	for (long i = 0; i < n; i++) {
		const shared_ptr<Body>& b = bodies[i];
		if (!dampedBody(b)) continue;
		const State& st = *b->state;
		if (!seen[i]) { // a body's means start from its velocity
			meanVel[i]    = st.vel;
			meanAngVel[i] = st.angVel;
			seen[i]       = 1;
		}
		const Vector3r vf = st.vel - meanVel[i], wf = st.angVel - meanAngVel[i];
		const Real     e  = dampFluctuation(scene, b, vf, wf, damping);
		meanVel[i] += w * vf;
		meanAngVel[i] += w * wf;
		if (energy) dissipated[threadNum()].value += e;
	}
	if (energy) {
		Real e = 0;
		for (const auto& d : dissipated)
			e += d.value;
		scene->energy->add(e, "nonviscDamp", nonviscDampIx, false);
	}
}

Real Law2_ScGeom_ConcretePhys_Concrete::elasticEnergy() const
{
	Real e = 0;
	for (const auto& I : *scene->interactions) {
		if (!I->isReal()) continue;
		const ConcretePhys* p = dynamic_cast<const ConcretePhys*>(I->phys.get());
		const ScGeom*       g = dynamic_cast<const ScGeom*>(I->geom.get());
		if (!p || !g) continue;
		e += yade_concrete::elasticEnergy(p->kn, Real(p->normalForce.dot(g->normal)), p->ks, Real(p->shearForce.squaredNorm()));
	}
	return e;
}

long Law2_ScGeom_ConcretePhys_Concrete::countBonds() const
{
	long n = 0;
	for (const auto& I : *scene->interactions) {
		if (!I->isReal()) continue;
		const ConcretePhys* p = dynamic_cast<const ConcretePhys*>(I->phys.get());
		if (p && p->bonded) ++n;
	}
	return n;
}

boost::python::dict Law2_ScGeom_ConcretePhys_Concrete::pyBreakEvents() const
{
	const size_t        n = breakEventData.size() / eventWidth;
	std::vector<size_t> order(n);
	std::iota(order.begin(), order.end(), 0);
	const Real* d = breakEventData.data();
	std::sort(order.begin(), order.end(), [d](size_t a, size_t b) {
		const Real* x = d + a * eventWidth;
		const Real* y = d + b * eventWidth;
		return std::lexicographical_compare(x, x + 4, y, y + 4);
	});
	static const char*  names[eventWidth] = { "iter", "time", "id1", "id2", "x", "y", "z", "mode", "fn", "fs" };
	boost::python::dict ret;
	for (int k = 0; k < eventWidth; ++k) {
		boost::python::list col;
		for (size_t i : order) {
			const Real v = d[i * eventWidth + k];
			if (k == 0 || k == 2 || k == 3 || k == 7) col.append(long(v));
			else
				col.append(v);
		}
		ret[names[k]] = col;
	}
	return ret;
}

} // namespace yade
