// yade-concrete: ABI self-check (its own translation unit, so that a probe build with one define changed is quick).
#pragma once

#include <lib/serialization/Serializable.hpp>
#include <lib/base/Math.hpp>

namespace yade {

// ABI self-check: the sizes and offsets this plugin was compiled with, and reads/writes of YADE's structures
// through them, compared in Python (yade_concrete.abi) with what YADE's own binary reports.
// clang-format off
class ConcreteAbi : public Serializable {
public:
	static boost::python::dict layout();
	// empty when objects made by YADE's own code read right through the plugin's layout; else what is wrong.
	// Needs no Python: the Ip2 functor runs it at first use.
	static std::string         nativeProblem();
	static boost::python::dict readScene();
	static long                countBodies();
	static boost::python::dict readBody(long id);
	static void                writeBody(long id, Vector3r pos, Vector3r vel, Real mass);
	static void                writeDt(Real dt);
	static void                addForce(long id, Vector3r f);
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(ConcreteAbi, Serializable,
		"ABI self-check of the yade-concrete plugin: what it was compiled with, and direct reads and writes of YADE's structures "
		"through that layout. ``yade_concrete.abi.check()`` compares them with YADE's own Python view and names the likely wrong define.",
		/*attrs*/, /*ctor*/,
		.def("layout", &ConcreteAbi::layout, "Sizes and field offsets of Scene, Body, State, Interaction, ForceContainer as compiled into the plugin.").staticmethod("layout")
		.def("readScene", &ConcreteAbi::readScene, "dt, iter, time and the lengths of O.tags and O.engines, read by the plugin.").staticmethod("readScene")
		.def("countBodies", &ConcreteAbi::countBodies, "len(O.bodies), read by the plugin through Scene::bodies.").staticmethod("countBodies")
		.def("readBody", &ConcreteAbi::readBody, (boost::python::arg("id")), "pos, vel, mass of a body's state, read by the plugin.").staticmethod("readBody")
		.def("writeBody", &ConcreteAbi::writeBody, (boost::python::arg("id"), boost::python::arg("pos"), boost::python::arg("vel"), boost::python::arg("mass")), "Write pos, vel, mass of a body's state from the plugin.").staticmethod("writeBody")
		.def("writeDt", &ConcreteAbi::writeDt, (boost::python::arg("dt")), "Write O.dt from the plugin.").staticmethod("writeDt")
		.def("addForce", &ConcreteAbi::addForce, (boost::python::arg("id"), boost::python::arg("f")), "Add a force to a body from the plugin (read it back with O.forces.f(id, sync=True)).").staticmethod("addForce")
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(ConcreteAbi);

} // namespace yade
