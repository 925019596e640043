// yade-concrete: the contact law of Ma'arif, Gao & Li ("Investigation of concrete quality using DEM") as YADE
// classes: ConcreteMat + ConcretePhys + Ip2_ConcreteMat_ConcreteMat_ConcretePhys + Law2_ScGeom_ConcretePhys_Concrete.
// The physics is in ConcreteLaw.hpp (pure functions, no YADE); this file only wires it into YADE.
#pragma once

#include "ConcreteLaw.hpp"
#include <atomic>
#include <core/Dispatching.hpp>
#include <core/GlobalEngine.hpp>
#include <pkg/common/ElastMat.hpp>
#include <pkg/dem/FrictPhys.hpp>
#include <pkg/dem/NewtonIntegrator.hpp>
#include <pkg/dem/ScGeom.hpp>

namespace yade {

// clang-format off
class ConcreteMat : public FrictMat {
public:
	virtual ~ConcreteMat() = default;
	// throws std::invalid_argument (Python ValueError) naming the first bad attribute
	void validate() const;
	void postLoad(ConcreteMat&) { validate(); } // YADE calls it after construction, on set of a triggerPostLoad attribute and on load
	YADE_CLASS_BASE_DOC_ATTRS_CTOR(ConcreteMat, FrictMat,
		"Material of the bonded-sphere concrete model of [MaarifGaoLi]_ (yade-concrete plugin). Contact stiffnesses "
		"(see :yref:`Ip2_ConcreteMat_ConcreteMat_ConcretePhys`):\n\n"
		"$K_n = E_c\\,\\frac{2R_aR_b}{R_a+R_b}$, $K_s=\\nu_c K_n$,\n\n"
		"bond strengths $F_{s,max}=C R^2$, $F_{n,min}=T R^2$ (smaller $C$, $T$, $R$ of the pair), Mohr-Coulomb shear limit "
		"$|F_s|\\le F_{s,max}+F_n\\tan\\mu$ while bonded and $|F_s|\\le F_n\\tan\\mu$ once broken "
		"(see :yref:`Law2_ScGeom_ConcretePhys_Concrete`).\n\n"
		":yref:`young<ElastMat.young>` is $E_c$ [Pa]; :yref:`poisson<ElastMat.poisson>` is $\\nu_c$, used as the ratio $K_s/K_n$ "
		"(as the paper does, not as a continuum Poisson ratio); :yref:`frictionAngle<FrictMat.frictionAngle>` is $\\mu$ [rad]. "
		"Bad values (negative or NaN modulus or strengths, negative poisson, friction angle outside $[0,\\pi/2)$) raise "
		"ValueError at construction, when :yref:`cohesion<ConcreteMat.cohesion>` or :yref:`tensileStrength<ConcreteMat.tensileStrength>` "
		"is set, and at the latest when the Ip2 functor first meets the material.",
		((Real, cohesion, 0, Attr::triggerPostLoad, "Bond shear strength $C$ [Pa]; $F_{s,max}=C R_{min}^2$. ``inf`` makes bonds unbreakable in shear."))
		((Real, tensileStrength, 0, Attr::triggerPostLoad, "Bond tensile strength $T$ [Pa]; $F_{n,min}=T R_{min}^2$. ``inf`` makes bonds unbreakable in tension."))
		,
		createIndex();
	);
	// clang-format on
	REGISTER_CLASS_INDEX(ConcreteMat, FrictMat);
};
REGISTER_SERIALIZABLE(ConcreteMat);

// clang-format off
class ConcretePhys : public FrictPhys {
public:
	virtual ~ConcretePhys() = default;
	YADE_CLASS_BASE_DOC_ATTRS_CTOR(ConcretePhys, FrictPhys,
		"Physics of a :yref:`ConcreteMat` contact (yade-concrete plugin), made by :yref:`Ip2_ConcreteMat_ConcreteMat_ConcretePhys` "
		"and used by :yref:`Law2_ScGeom_ConcretePhys_Concrete`. Derives :yref:`FrictPhys`, so that "
		":yref:`GlobalStiffnessTimeStepper` and other tools working on :yref:`NormShearPhys` see "
		":yref:`kn<NormShearPhys.kn>`, :yref:`ks<NormShearPhys.ks>`, :yref:`normalForce<NormShearPhys.normalForce>` and "
		":yref:`shearForce<NormShearPhys.shearForce>`.",
		((bool, bonded, false, , "Whether the contact carries an intact bond (tension up to :yref:`tensileLimit<ConcretePhys.tensileLimit>`, shear cohesion). A broken bond never returns."))
		((Real, tensileLimit, 0, , "$F_{n,min}=T R_{min}^2$ [N]: tensile force at which the bond breaks."))
		((Real, cohesionLimit, 0, , "$F_{s,max}=C R_{min}^2$ [N]: cohesive part of the shear strength of an intact bond."))
		((Real, refPenetration, 0, , "Penetration depth (negative: gap) at which the normal force is zero. For a bond, the one at bonding, so that bonding creates no prestress; 0 for contacts that were never bonded."))
		((int, failureMode, 0, , "0: no failure; 1: bond broken in tension (the interaction is then removed); 2: bond broken in shear (the contact goes on, frictional)."))
		((Vector3r, rollingMoment, Vector3r::Zero(), , "Rolling-resistance option: the moment the contact applies to body 1 (body 2 gets its opposite) [N m]; zero unless :yref:`rollingFriction<Law2_ScGeom_ConcretePhys_Concrete.rollingFriction>` > 0."))
		((int, jointMask, -1, , "Flat-joint option (:yref:`jointElements<Law2_ScGeom_ConcretePhys_Concrete.jointElements>` > 0): bit e set = interface element e still bonded; -1 before the law's first step, -2 for a contact that was never bonded (the plain law)."))
		((Vector3r, jointAxis, Vector3r::Zero(), , "Flat-joint option: the tangent unit vector from which the interface elements are placed (rotated with the contact frame)."))
		((Vector3r, jointRotation, Vector3r::Zero(), , "Flat-joint option: accumulated relative rotation of body 2 to body 1, tangent part (rotated with the contact frame) [rad]."))
		,
		createIndex();
	);
	// clang-format on
	REGISTER_CLASS_INDEX(ConcretePhys, FrictPhys);
};
REGISTER_SERIALIZABLE(ConcretePhys);

// clang-format off
class Ip2_ConcreteMat_ConcreteMat_ConcretePhys : public IPhysFunctor {
public:
	void go(const shared_ptr<Material>& m1, const shared_ptr<Material>& m2, const shared_ptr<Interaction>& I) override;
	FUNCTOR2D(ConcreteMat, ConcreteMat);
	DECLARE_LOGGER;
	YADE_CLASS_BASE_DOC_ATTRS(Ip2_ConcreteMat_ConcreteMat_ConcretePhys, IPhysFunctor,
		"Make a :yref:`ConcretePhys` from two :yref:`ConcreteMat` (yade-concrete plugin), eqs. (4)-(7) of [MaarifGaoLi]_:\n\n"
		"$K_n=\\frac{2E_aR_aE_bR_b}{E_aR_a+E_bR_b}$ (springs $2E_iR_i$ in series; $E_c\\frac{2R_aR_b}{R_a+R_b}$ for equal moduli, $E_cR$ for equal radii too), "
		"$K_s$ the same with $\\nu_iE_i$ ($\\nu_cK_n$ for equal $\\nu_c$), "
		"$F_{n,min}=\\min(T_a,T_b)\\min(R_a,R_b)^2$, $F_{s,max}=\\min(C_a,C_b)\\min(R_a,R_b)^2$, $\\tan\\mu$ of the smaller friction angle.\n\n"
		"Only interactions created before iteration :yref:`cohesiveThresholdIter<Ip2_ConcreteMat_ConcreteMat_ConcretePhys.cohesiveThresholdIter>` "
		"are bonded (when $T$ or $C$ is not zero); contacts that form later are frictional and never bond. A bond's reference is the configuration where it is "
		"made (:yref:`refPenetration<ConcretePhys.refPenetration>`), so a bond across a small gap or overlap starts at zero force. "
		"To bond beyond touching, set :yref:`Bo1_Sphere_Aabb.aabbEnlargeFactor` and "
		":yref:`Ig2_Sphere_Sphere_ScGeom.interactionDetectionFactor` > 1 for the first step, then back to 1.",
		((long, cohesiveThresholdIter, 10, , "Contacts created before this iteration are bonded, later ones never. Negative: always bond; 0: never."))
		((long, bondsMade, 0, , "Number of bonds this functor has made (atomic counter)."))
		((Real, weibullModulus, 0, , "Strength scatter (off when 0): each bond's :yref:`tensileLimit<ConcretePhys.tensileLimit>` and :yref:`cohesionLimit<ConcretePhys.cohesionLimit>` are multiplied by one Weibull variate of this modulus, scaled to mean 1, drawn from a hash of the two ids and :yref:`weibullSeed<Ip2_ConcreteMat_ConcreteMat_ConcretePhys.weibullSeed>` (the same for any thread, order or reload)."))
		((long, weibullSeed, 0, , "Seed of the strength scatter."))
		((string, materialError, "", Attr::readonly, "Set (and the simulation stopped) when the functor met an invalid :yref:`ConcreteMat`; empty otherwise."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(Ip2_ConcreteMat_ConcreteMat_ConcretePhys);

// clang-format off
class ConcreteConfinement : public GlobalEngine {
public:
	void action() override;
	std::vector<int> contacts; // per body, for perContact (scratch, reused every step)
	YADE_CLASS_BASE_DOC_ATTRS(ConcreteConfinement, GlobalEngine,
		"Mean compressive stress of every particle from its :yref:`ConcretePhys` contacts (yade-concrete plugin), for the "
		"confinement option of :yref:`Law2_ScGeom_ConcretePhys_Concrete` (its :yref:`confinement<Law2_ScGeom_ConcretePhys_Concrete.confinement>`). "
		"Place it before :yref:`InteractionLoop`: it reads the forces of the previous step, "
		"$\\sigma_i=\\sum_c \\max(F_n,0)\\,l_c/(3V_i)$ with $l_c$ the branch length and $V_i=\\frac{4}{3}\\pi R_i^3$.",
		((std::vector<Real>, meanStress, , (Attr::readonly | Attr::noSave), "Mean compressive stress of each body [Pa], indexed by id (recomputed every step from the saved forces)."))
		((bool, signedStress, false, , "Keep the sign of the contact forces: tensile forces (bonds in tension) lower the mean stress, $\\sigma_i=\\sum_c F_n l_c/(3V_i)$, instead of counting only compressive ones."))
		((bool, allContacts, false, , "Count every contact of a sphere, not only its :yref:`ConcretePhys` ones: also the platens' (:yref:`FrictPhys` on a :yref:`Wall`, branch length $R-u_N$). Off, a sphere of an end layer misses its platen force and looks less confined than its neighbours."))
		((bool, perContact, false, , "Mean-field estimate (Rothenburg & Bathurst): the particle's mean contact term times the mean coordination, $\\sigma_i=\\frac{\\bar z}{z_i}\\sum_c F_n l_c/(3V_i)$ with $z_i$ the contacts counted for particle $i$ and $\\bar z$ their mean over the particles that have any. Off, a particle of a free surface or a cut end, with fewer contacts, looks less confined than the material around it (by 20-30 % in a cylinder under uniaxial compression, docs/strength_ratio.md)."))
		((Real, meanCoordination, 0, (Attr::readonly | Attr::noSave), "$\\bar z$ of the last step (computed with :yref:`perContact<ConcreteConfinement.perContact>` only)."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(ConcreteConfinement);

// clang-format off
class Law2_ScGeom_ConcretePhys_Concrete : public LawFunctor {
public:
	bool go(shared_ptr<IGeom>& ig, shared_ptr<IPhys>& ip, Interaction* I) override;
	template <bool TrackEnergy, bool RecordEvents, bool Confinement, bool Rolling, bool Buffered>
	bool goImpl(ScGeom* geom, ConcretePhys* phys, Interaction* I);
	template <bool TrackEnergy, bool RecordEvents> bool goJoint(ScGeom* geom, ConcretePhys* phys, Interaction* I);
	// a non-finite force: record the first one, stop the run at the next iteration, zero this contact's forces
	bool stopOnNonFinite(ConcretePhys* phys, const Interaction* I);
	// a bond broke this step: its mode, the counters, and (RecordEvents) the event
	template <bool RecordEvents> void bondBroke(ConcretePhys* phys, const ScGeom* geom, const Interaction* I, int failure, Real fn, Real fs);
	Real                            elasticEnergy() const;
	long                            countBonds() const;
	boost::python::dict             pyBreakEvents() const;
	void                            clearBreakEvents() { breakEventData.clear(); }
	static constexpr int            eventWidth = 10; // iter, time, id1, id2, x, y, z, mode, fn, |fs|
	// Per-thread force and torque sums of this step (ConcreteForceFlush): used in a step only when that engine armed
	// them for it (bufferIter == scene->iter) and both ids are below bufferSize; otherwise forces go to O.forces directly.
	std::vector<std::vector<Vector3r>> forceBuffer, torqueBuffer;
	size_t                             bufferSize = 0;
	long                               bufferIter = -1;
	// once per step: are the buffers armed for it and is their ConcreteForceFlush still among the engines?
	bool              buffersLive();
	std::atomic<long> bufferCheckedIter { -1 };
	bool              bufferLive = false;
	// Prefetch of the interactions ahead of this one in the loop (prefetchDistance): per-thread cursors, one cache
	// line each (the last entry this thread computed, and up to where each of the three stages has prefetched);
	// a thread beyond maxPrefetchThreads does not prefetch.
	struct alignas(64) PrefetchCursor {
		long last = -1, far = -1, near = -1, nearest = -1;
	};
	static constexpr int maxPrefetchThreads = 64;
	PrefetchCursor       prefetchCursors[maxPrefetchThreads];
	void                 prefetchAhead(const Interaction* I);
	DECLARE_LOGGER;
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(Law2_ScGeom_ConcretePhys_Concrete, LawFunctor,
		"Contact law of [MaarifGaoLi]_ on plain :yref:`ScGeom` (yade-concrete plugin), eqs. (3), (8):\n\n"
		"$F_n=K_n U$ with $U$ the overlap measured from the bond's :yref:`refPenetration<ConcretePhys.refPenetration>`; "
		"tension only while bonded, up to :yref:`tensileLimit<ConcretePhys.tensileLimit>`; past it the bond breaks "
		"(:yref:`failureMode<ConcretePhys.failureMode>` 1) and the interaction is removed.\n\n"
		"$F_s=F_{s,prev}+K_s\\Delta X_s$ (incremental, rotated with the contact frame). While bonded "
		"$|F_s|\\le F_{s,max}+F_n\\tan\\mu$ ($F_n$ compressive; the frictional term is never negative); exceeding it breaks the bond "
		"(failureMode 2) and $F_s$ is cut to $F_n\\tan\\mu$, the limit of every unbonded contact. An unbonded contact in tension is removed. "
		"A broken bond never returns.\n\n"
		"Counters of broken bonds are always on (updated only when a bond breaks); break events are recorded when "
		":yref:`recordEvents<Law2_ScGeom_ConcretePhys_Concrete.recordEvents>` is set, at no cost otherwise. With ``O.trackEnergy`` "
		"the law adds ``elastPotential`` and ``plastDissip`` to ``O.energy``.\n\n"
		"Platens: a :yref:`ConcreteMat` sphere against a :yref:`FrictMat` wall, box or facet is handled by the stock "
		":yref:`Ip2_FrictMat_FrictMat_FrictPhys` and :yref:`Law2_ScGeom_FrictPhys_CundallStrack`.",
		((int, prefetchDistance, 8, , "Software prefetch, a speed option that changes no result: while a contact is computed, the law asks the CPU to load the memory of the interactions this many entries ahead in :yref:`InteractionLoop`'s container (their geometry, physics and :yref:`Body` objects; twice as far ahead their :yref:`Interaction` objects, half as far their bodies' :yref:`State` and shape), which YADE keeps as separate objects spread over the heap. 0 or less: off. 8 made the loop 10-13 % faster at 20,000 spheres (-j2, -j1) and 8 % at 10,000 (-j2); at 2,000 spheres, and at 10,000 at -j1 in a quiet spell of the host, it changed nothing beyond the noise (scripts/bench_prefetch.py, bench/README.md)."))
		((bool, recordEvents, false, , "Record every bond break in :yref:`breakEventData<Law2_ScGeom_ConcretePhys_Concrete.breakEventData>` (read it with ``breakEvents()``)."))
		((long, bondsBrokenTension, 0, , "Bonds broken in tension so far (atomic counter, -j safe)."))
		((long, bondsBrokenShear, 0, , "Bonds broken in shear so far (atomic counter, -j safe)."))
		((std::vector<Real>, breakEventData, , , "Break events, 10 numbers each: iter, time, id1, id2, contact point x, y, z, failureMode, normal force (positive compressive), shear force norm at break. Read it as arrays with ``breakEvents()``."))
		((Real, confinementFactor, 0, , "Confinement option (off when 0): a bond's tensile and cohesive limits grow by $\\beta R_{min}^2\\sigma_m$, $\\sigma_m$ the smaller mean compressive stress of its two particles from :yref:`confinement<Law2_ScGeom_ConcretePhys_Concrete.confinement>`; $\\beta$ is this factor."))
		((Real, confinementCap, INFINITY, , "Confinement option: the gain of a limit is at most this multiple of the limit itself, $F_{eff}=F+\\min(\\beta R_{min}^2\\sigma_m,\\ \\mathrm{cap}\\,F)$; ``inf``: no cap."))
		((Real, rollingStiffness, 0, , "Rolling-resistance option (on when :yref:`rollingFriction<Law2_ScGeom_ConcretePhys_Concrete.rollingFriction>` > 0): $\\alpha_r$ of the rolling stiffness $k_r=\\alpha_r k_s R_1R_2$; the moment grows by $k_r$ times the tangent part of $(\\omega_2-\\omega_1)\\Delta t$."))
		((Real, rollingFriction, 0, , "Rolling-resistance option (off when 0): $\\eta_r$ of the plastic limit $|M|\\le\\eta_r R_{min}\\max(F_n,0)$; only compressed contacts (bonded or not) resist rolling, a bond in tension carries no moment. A surrogate of the interlock of angular grains (Iwashita & Oda 1998)."))
		((int, jointElements, 0, , "Flat-joint option (off when 0): every bond is a flat interface of radius :yref:`jointRadius<Law2_ScGeom_ConcretePhys_Concrete.jointRadius>` x Rmin split into this many sectors (at most 16); it carries a bending moment from the relative rotation, breaks element by element in tension (each takes tensileLimit/N), and after breaking keeps compression and friction on its elements, measured from the bond's reference (after Potyondy 2012). Replaces the rolling and confinement options (ignored with it). See ConcreteLaw.hpp jointStep."))
		((Real, jointRadius, 1.0, , "Flat-joint option: interface radius / Rmin."))
		((Real, jointOpenLimit, 0.5, , "Flat-joint option: a fully broken joint is removed once every element has opened by more than this x Rmin."))
		((shared_ptr<ConcreteConfinement>, confinement, , , "The :yref:`ConcreteConfinement` engine (also in O.engines, before InteractionLoop) whose particle stresses the confinement option uses."))
		((string, numericError, "", Attr::readonly, "Set (and the simulation stopped) when a non-finite force appeared: usually a time step above the critical one."))
		((int, elastPotentialIx, -1, (Attr::hidden | Attr::noSave), "Index in O.energy"))
		((int, plastDissipIx, -1, (Attr::hidden | Attr::noSave), "Index in O.energy"))
		,
		/*ctor*/,
		.def("elasticEnergy", &Law2_ScGeom_ConcretePhys_Concrete::elasticEnergy, "Elastic energy stored in all :yref:`ConcretePhys` contacts [J].")
		.def("countBonds", &Law2_ScGeom_ConcretePhys_Concrete::countBonds, "Number of intact bonds now (loops over the interactions).")
		.def("breakEvents", &Law2_ScGeom_ConcretePhys_Concrete::pyBreakEvents, "Break events as a dict of lists: iter, time, id1, id2, x, y, z, mode, fn, fs; sorted by (iter, id1, id2) so that -j runs compare.")
		.def("clearBreakEvents", &Law2_ScGeom_ConcretePhys_Concrete::clearBreakEvents, "Forget the recorded break events.")
	);
	// clang-format on
	FUNCTOR2D(ScGeom, ConcretePhys);
};
REGISTER_SERIALIZABLE(Law2_ScGeom_ConcretePhys_Concrete);

// clang-format off
class ConcreteForceFlush : public GlobalEngine {
public:
	void action() override;
	YADE_CLASS_BASE_DOC_ATTRS(ConcreteForceFlush, GlobalEngine,
		"Per-thread force buffers for :yref:`Law2_ScGeom_ConcretePhys_Concrete` (yade-concrete plugin). Place it right after "
		":yref:`InteractionLoop`: it adds the step's buffered contact forces and torques to ``O.forces`` (one call per body) "
		"and arms the buffers for the next step. With it the law writes its forces to arrays of its own thread instead of "
		"calling ``O.forces.addForce`` four times per contact, which in YADE 2023.02a's OpenMP ForceContainer writes a "
		"counter and a flag that all threads share (false sharing: at -j2 every contact pays for a cache line moving between "
		"the cores; bench/README.md). Without this engine (never added, removed, or ``dead``) the law adds to ``O.forces`` "
		"directly; the forces are the same up to the order of summation.",
		((shared_ptr<Law2_ScGeom_ConcretePhys_Concrete>, law, , , "The law whose buffers this engine flushes (the one in InteractionLoop)."))
		((bool, parallel, true, , "Sum the threads' buffers on every OpenMP thread, each body once, straight into ``O.forces``' summed array after "
		"syncing it (``ForceContainer::sync``, which adds the other laws' per-thread forces first; no shared flag is written per body). "
		"False: on one thread, through ``O.forces.addForce`` (before session 37). The same sums at -j1, bit for bit; at -j2 the "
		"platen contacts' forces are added in another order."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(ConcreteForceFlush);

// one OpenMP thread's scalar, off the other threads' cache lines (an array of them is scratch the engines reuse every step)
struct ThreadReal {
	Real value = 0;
	char pad[64];
};

// clang-format off
class ConcreteAffineDamping : public GlobalEngine {
public:
	void action() override;
	// per-thread sums of the affine fit (scratch, reused every step: the step allocates nothing)
	struct FitSums {
		Real     mass = 0;
		Vector3r mx = Vector3r::Zero(), mv = Vector3r::Zero();
		Matrix3r mxx = Matrix3r::Zero(), mvx = Matrix3r::Zero();
		Real     dissipated = 0;
		char     pad[64]; // keeps two threads' sums off one cache line
	};
	std::vector<FitSums> sums;
	// the step's fit, handed to a ConcreteNewtonIntegrator that applies the damping in its own pass over the bodies
	// (ConcreteNewtonIntegrator.affineDamping): the fluctuation is v - meanVel - velGrad (x - center), w - spin
	Vector3r center = Vector3r::Zero(), spin = Vector3r::Zero();
	// the fit of the bodies' velocities (velGrad, meanVel, center, spin); false if no body is damped
	bool fit();
	DECLARE_LOGGER;
	YADE_CLASS_BASE_DOC_ATTRS(ConcreteAffineDamping, GlobalEngine,
		"Cundall's non-viscous damping, eq. (9) of [MaarifGaoLi]_ ($F-\\alpha\\,\\mathrm{sgn}(v)|F|$ per component), applied to "
		"each body's velocity *fluctuation* about the affine velocity field that fits all dynamic bodies best (yade-concrete "
		"plugin), instead of to its absolute velocity as :yref:`NewtonIntegrator.damping` does in an aperiodic scene. "
		"A specimen between moving platens deforms with a velocity field $v\\approx v_0+G(x-x_c)$ whose sign, not the "
		"vibrations', then sets the sign of the damping: the damping pushes every body back against its steady motion, "
		"which loads the specimen like a rate-dependent resistance (bench/README.md, session 16). Damping the fluctuation "
		"$v-v_0-G(x-x_c)$ (and $\\omega$ minus the field's spin) removes vibrations only, as :yref:`NewtonIntegrator` does "
		"with the cell's velocity gradient in periodic scenes.\n\n"
		"Every step: $v_0$, $x_c$ and $G$ by mass-weighted least squares over the dynamic, damped (:yref:`State.isDamped`) "
		"bodies that are not clump members (a clump counts as one body, with its members' forces), then the damping's "
		"change of each such body's force and torque is added to ``O.forces``, in the second-order form of "
		":yref:`NewtonIntegrator` (first order for the torque of an aspherical body). Place it right before "
		":yref:`NewtonIntegrator`, whose own :yref:`damping<NewtonIntegrator.damping>` must then be 0 (the engine stops the "
		"run otherwise: the two would damp twice). Gravity is not damped. With ``O.trackEnergy`` it adds ``nonviscDamp`` to "
		"``O.energy``, as NewtonIntegrator does. When a :yref:`ConcreteNewtonIntegrator` names this engine as its "
		":yref:`affineDamping<ConcreteNewtonIntegrator.affineDamping>`, this engine only fits the field and the integrator "
		"applies the damping in its own pass over the bodies (the same forces, bit for bit; ``O.forces`` then holds the "
		"undamped forces, as with NewtonIntegrator's own damping).",
		((Real, damping, 0.4, , "$\\alpha$ of eq. (9), in [0, 1)."))
		((Matrix3r, velGrad, Matrix3r::Zero(), Attr::readonly, "$G$ of the last step's fit [1/s]."))
		((Vector3r, meanVel, Vector3r::Zero(), Attr::readonly, "$v_0$ of the last step's fit: the damped bodies' centre-of-mass velocity [m/s]."))
		((long, handedOver, -1, (Attr::readonly | Attr::noSave), "The last step whose damping a :yref:`ConcreteNewtonIntegrator` applied (this engine only fitted the field); -1 when this engine applied the last step's itself."))
		((int, nonviscDampIx, -1, (Attr::hidden | Attr::noSave), "Index in O.energy"))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(ConcreteAffineDamping);

// clang-format off
class ConcreteNewtonIntegrator : public NewtonIntegrator {
public:
	void action() override;
	std::vector<ThreadReal> threadMax; // per-thread maxima of the bodies' displacement flags (scratch, reused every step)
	// the moving, integrating pass (Absolute: NewtonIntegrator.damping != 0; affine: the handed-over damping, or null)
	template <bool Absolute, bool Affine> void integrate(const ConcreteAffineDamping* affine);
	// whether a step of scene s goes through the own pass (else through NewtonIntegrator::action)
	static bool ownPass(const Scene* s);
	DECLARE_LOGGER;
	YADE_CLASS_BASE_DOC_ATTRS(ConcreteNewtonIntegrator, NewtonIntegrator,
		":yref:`NewtonIntegrator`'s step, bit for bit, with a :yref:`ConcreteAffineDamping` applied in the same pass over the "
		"bodies (yade-concrete plugin). With :yref:`affineDamping<ConcreteNewtonIntegrator.affineDamping>` set to the "
		"ConcreteAffineDamping right before it, that engine only fits the velocity field and this one damps each body's "
		"fluctuation as it integrates it, instead of that engine's own second pass over the bodies and ``O.forces``: the "
		"damping and the integration took 0.66x their time at 50,000 spheres and 0.74-0.79x at 10,000-20,000, the step "
		"0.90-0.97x (yade-concrete's bench/README.md, session 38). The same leap-frog, damping, :yref:`blockedDOFs<State.blockedDOFs>`, "
		"clumps, :yref:`mask<NewtonIntegrator.mask>`, gravity, density scaling and collider flags as NewtonIntegrator, "
		"in aperiodic scenes without ``O.trackEnergy``; periodic cells, energy tracking and MPI's redirected bodies go "
		"through NewtonIntegrator's own step. Each thread keeps its collider maximum on a cache line of its own (YADE "
		"2023.02a's threads write theirs to one line, once per body); without the affine damping that alone measured "
		"0.99-1.07x NewtonIntegrator's time, no gain. The collider finds it as its NewtonIntegrator.",
		((shared_ptr<ConcreteAffineDamping>, affineDamping, , , "The :yref:`ConcreteAffineDamping` right before this engine, whose damping this engine applies in its pass over the bodies (that engine then only fits the velocity field); None: that engine, if any, applies it itself."))
		((long, ownSteps, 0, Attr::readonly, "Steps integrated by this engine's own pass."))
		((long, yadeSteps, 0, Attr::readonly, "Steps handed to NewtonIntegrator's own (periodic cells, ``O.trackEnergy``)."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(ConcreteNewtonIntegrator);

// clang-format off
class ConcreteRunningDamping : public GlobalEngine {
public:
	void action() override;
	std::vector<ThreadReal> dissipated; // per-thread sums of the dissipated energy (scratch, reused every step)
	DECLARE_LOGGER;
	YADE_CLASS_BASE_DOC_ATTRS(ConcreteRunningDamping, GlobalEngine,
		"Cundall's non-viscous damping, eq. (9) of [MaarifGaoLi]_ ($F-\\alpha\\,\\mathrm{sgn}(v)|F|$ per component), applied to "
		"each body's velocity *fluctuation* about its own running-mean velocity (yade-concrete plugin). "
		":yref:`ConcreteAffineDamping` takes out the steady motion that an affine field describes (a cylinder shortening "
		"between platens); the steady motion of a disc split between two platens, of a barrel or of a crack opening is not "
		"affine. Here each body's reference is the exponential running mean of its own velocity, $\\bar v \\leftarrow \\bar v + "
		"(1-e^{-\\Delta t/\\tau})(v-\\bar v)$ every step (the same for $\\omega$): any motion that changes slowly against "
		":yref:`timeScale<ConcreteRunningDamping.timeScale>` $\\tau$ is not damped, vibrations faster than $\\tau$ are, as "
		"NewtonIntegrator damps them; with $\\tau$ below the specimen's own slowest periods those are left undamped too. "
		"Measured against ConcreteAffineDamping in the lab tests (yade-concrete's bench/README.md, session 34): no smaller "
		"rate effect in splitting, and more scatter between rates in compression.\n\n"
		"Every step, for the dynamic, damped (:yref:`State.isDamped`) bodies that are not clump members (a clump counts as one "
		"body, with its members' forces): the damping's change of the force and torque of $v-\\bar v$ and $\\omega-\\bar\\omega$ "
		"is added to ``O.forces`` (the second-order form of :yref:`NewtonIntegrator`, first order for the torque of an "
		"aspherical body), then the means move towards $v$ and $\\omega$. A body first seen starts from its velocity. Place it "
		"right before :yref:`NewtonIntegrator`, whose own :yref:`damping<NewtonIntegrator.damping>` must then be 0 (the "
		"engine stops the run otherwise). Gravity is not damped. With ``O.trackEnergy`` it adds ``nonviscDamp`` to "
		"``O.energy``.",
		((Real, damping, 0.4, , "$\\alpha$ of eq. (9), in [0, 1)."))
		((Real, timeScale, 0, , "$\\tau$ of the running mean [s], finite and > 0: the slowest vibration period that is still damped is about this."))
		((std::vector<Vector3r>, meanVel, , Attr::readonly, "Each body's running-mean velocity $\\bar v$, by body id [m/s] (saved with the scene)."))
		((std::vector<Vector3r>, meanAngVel, , Attr::readonly, "Each body's running-mean angular velocity $\\bar\\omega$, by body id [rad/s]."))
		((std::vector<int>, seen, , (Attr::readonly | Attr::hidden), "1 where a body's means have started (by id)."))
		((int, nonviscDampIx, -1, (Attr::hidden | Attr::noSave), "Index in O.energy"))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(ConcreteRunningDamping);

// clang-format off
class ConcreteInteractionOrder : public GlobalEngine {
public:
	void action() override;
	YADE_CLASS_BASE_DOC_ATTRS(ConcreteInteractionOrder, GlobalEngine,
		"Puts the interaction container in the order of its :yref:`Interaction` objects' addresses, i.e. mostly the order in "
		"which the collider made them (yade-concrete plugin). Run it once, ``ConcreteInteractionOrder()()``, after a collider "
		"run that erased many interactions: YADE 2023.02a's InteractionContainer.erase moves the container's last entry into "
		"each freed slot, so that InteractionLoop then walks the heap in a scrambled order that the hardware prefetcher "
		"cannot follow. The interactions themselves stay the same; only the loop's order changes, and with it the order "
		"in which the contact forces are summed (round-off). Holds the container's draw-loop lock while it works, as "
		"YADE's own erase does.",
		((long, moved, 0, Attr::readonly, "How many entries the last run moved."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(ConcreteInteractionOrder);

} // namespace yade
