// yade-concrete: ABI self-check. The plugin reads and writes YADE's structures through the layout it was
// compiled with; yade_concrete/abi.py compares that with YADE's own binary (its Python wrappers).
#include "AbiCheck.hpp"
#include <core/Body.hpp>
#include <core/Interaction.hpp>
#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <core/State.hpp>
#include <lib/factory/ClassFactory.hpp>
#include <stdexcept>

namespace yade {

YADE_PLUGIN((ConcreteAbi));

namespace {
	template <class T, class F> long offset(const T& obj, const F& field) { return long(reinterpret_cast<const char*>(&field) - reinterpret_cast<const char*>(&obj)); }
	const shared_ptr<Scene>& theScene()
	{
		const shared_ptr<Scene>& s = Omega::instance().getScene();
		if (!s) throw std::runtime_error("ConcreteAbi: no scene");
		return s;
	}
	const shared_ptr<Body>& theBody(long id)
	{
		const shared_ptr<Scene>& s = theScene();
		if (id < 0 || id >= long(s->bodies->size()) || !(*s->bodies)[id]) throw std::invalid_argument("ConcreteAbi: no body #" + std::to_string(id));
		return (*s->bodies)[id];
	}
}

std::string ConcreteAbi::nativeProblem()
{
	// Objects made by YADE's own factory (YADE's layout) hold known defaults; read them through ours.
	static const std::string problem = []() -> std::string {
		auto scene = boost::dynamic_pointer_cast<Scene>(ClassFactory::instance().createShared("Scene"));
		auto state = boost::dynamic_pointer_cast<State>(ClassFactory::instance().createShared("State"));
		if (!scene || !state) return "YADE's class factory made no Scene/State";
		const std::string fix = ": the plugin was compiled with defines that differ from this YADE's build; reconfigure from scratch "
		                        "(rm -rf build; cmake -S . -B build) against the installed YADE";
		if (!(scene->dt == 1e-8 && scene->stopAtIter == 0 && scene->selectedBody == -1))
			return "yade-concrete ABI mismatch in Scene (defaults of dt/stopAtIter/selectedBody read wrong; likely YADE_OPENGL or YADE_MPI)" + fix;
		if (!(scene->engines.empty() && !scene->tags.empty() && scene->tags.size() < 100))
			return "yade-concrete ABI mismatch in Scene (tags/engines behind the MPI members read wrong; likely YADE_MPI)" + fix;
		if (!(state->densityScaling == -1 && state->mass == 0 && state->isDamped))
			return "yade-concrete ABI mismatch in State (defaults read wrong; likely EIGEN_DONT_ALIGN / EIGEN_DONT_VECTORIZE)" + fix;
		return "";
	}();
	return problem;
}

boost::python::dict ConcreteAbi::layout()
{
	Scene       scene;
	Body        body;
	State       state;
	Interaction interaction;
	boost::python::dict d;
	d["headersTag"]               = std::string(YADE_CONCRETE_HEADERS_TAG);
	d["nativeProblem"]            = nativeProblem();
	d["sizeof_Real"]              = long(sizeof(Real));
	d["sizeof_Vector3r"]          = long(sizeof(Vector3r));
	d["sizeof_Quaternionr"]       = long(sizeof(Quaternionr));
	d["sizeof_Se3r"]              = long(sizeof(Se3r));
	d["sizeof_Scene"]             = long(sizeof(Scene));
	d["sizeof_Body"]              = long(sizeof(Body));
	d["sizeof_State"]             = long(sizeof(State));
	d["sizeof_Interaction"]       = long(sizeof(Interaction));
	d["sizeof_ForceContainer"]    = long(sizeof(ForceContainer));
	d["offset_Scene_dt"]          = offset(scene, scene.dt);
	d["offset_Scene_iter"]        = offset(scene, scene.iter);
	d["offset_Scene_time"]        = offset(scene, scene.time);
	d["offset_Scene_forces"]      = offset(scene, scene.forces);
	d["offset_Scene_bodies"]      = offset(scene, scene.bodies);
	d["offset_Scene_interactions"] = offset(scene, scene.interactions);
	d["offset_State_pos"]         = offset(state, state.se3.position);
	d["offset_State_vel"]         = offset(state, state.vel);
	d["offset_State_mass"]        = offset(state, state.mass);
	d["offset_State_angVel"]      = offset(state, state.angVel);
	d["offset_Body_state"]        = offset(body, body.state);
	d["offset_Body_material"]     = offset(body, body.material);
	d["offset_Interaction_geom"]  = offset(interaction, interaction.geom);
	d["offset_Interaction_phys"]  = offset(interaction, interaction.phys);
	return d;
}

boost::python::dict ConcreteAbi::readScene()
{
	const shared_ptr<Scene>& s = theScene();
	boost::python::dict      d;
	d["dt"]      = s->dt;
	d["iter"]    = s->iter;
	d["time"]    = s->time;
	// sizes of vectors are pointer arithmetic only: safe to read even through a wrong layout
	d["nTags"]    = long(s->tags.size());
	d["nEngines"] = long(s->engines.size());
	return d;
}

long ConcreteAbi::countBodies() { return long(theScene()->bodies->size()); }

boost::python::dict ConcreteAbi::readBody(long id)
{
	const shared_ptr<Body>& b = theBody(id);
	boost::python::dict     d;
	d["pos"]  = b->state->pos;
	d["vel"]  = b->state->vel;
	d["mass"] = b->state->mass;
	return d;
}

void ConcreteAbi::writeBody(long id, Vector3r pos, Vector3r vel, Real mass)
{
	const shared_ptr<Body>& b = theBody(id);
	b->state->pos             = pos;
	b->state->vel             = vel;
	b->state->mass            = mass;
}

void ConcreteAbi::writeDt(Real dt) { theScene()->dt = dt; }

void ConcreteAbi::addForce(long id, Vector3r f)
{
	theBody(id);
	theScene()->forces.addForce(Body::id_t(id), f);
}

} // namespace yade
