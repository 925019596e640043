"""ABI self-check: does the loaded plugin see YADE's structures where YADE's own binary puts them?

The plugin (class ConcreteAbi) reads and writes Scene, State and the force container through the layout it
was compiled with; YADE's Python wrappers, compiled into YADE itself, give the truth. A value written on one
side and read on the other must come back equal. A mismatch names the structure and the defines that move
it: a plugin compiled without the exact defines of Debian's build loads, runs and reads garbage otherwise.
"""

# which compile defines shift which structure (YADE 2023.02a headers)
LIKELY = {
    "Real": "YADE_REAL_BIT / YADE_REAL_DEC (the precision of Real)",
    "State": "EIGEN_DONT_ALIGN / EIGEN_DONT_VECTORIZE (aligned Quaternionr shifts State), or THERMAL / YADE_LS_DEM",
    "Scene": "YADE_MPI (MPI members of Scene), or YADE_OPENGL / THERMAL / PARTIALSAT",
    "ForceContainer": "YADE_OPENMP (per-thread force buffers) or EIGEN_DONT_ALIGN",
}


class AbiMismatch(RuntimeError):
    pass


def _fail(struct, what, plugin_value, yade_value):
    raise AbiMismatch(
        f"yade-concrete ABI mismatch in {struct}: {what}: the plugin sees {plugin_value!r}, YADE has {yade_value!r}. "
        f"The plugin was compiled with defines that differ from this YADE's build; likely: {LIKELY[struct]}. "
        "Fix: reconfigure from scratch (rm -rf build; cmake -S . -B build) so that the defines are derived from "
        "yade.config again, against the installed YADE version."
    )


def _wrapper():
    import yade.wrapper as w

    if not hasattr(w, "ConcreteAbi"):
        import yade.config

        raise RuntimeError(
            "the yade-concrete plugin is not loaded in this YADE (no class ConcreteAbi under "
            f"{yade.config.libDir}): run through build/yade-concrete, or `cmake --install build` into YADE"
        )
    return w


def check():
    """Round-trip values between YADE and the plugin on a scratch scene; raise AbiMismatch on any difference.
    The user's scene is left untouched (the check runs in O's alternative scene). Returns the plugin's layout."""
    w = _wrapper()
    import yade.config
    from yade import O, utils

    lay = w.ConcreteAbi.layout()
    if lay["headersTag"] != yade.config.version:
        raise AbiMismatch(
            f"yade-concrete was compiled against YADE {lay['headersTag']} headers but runs in YADE {yade.config.version}: "
            "rebuild it against the installed YADE (rm -rf build; cmake -S . -B build && cmake --build build)"
        )
    if lay["nativeProblem"]:
        raise AbiMismatch(lay["nativeProblem"])
    if lay["sizeof_Real"] * 8 != yade.config.highPrecisionBits:
        _fail("Real", "sizeof(Real) in bits", lay["sizeof_Real"] * 8, yade.config.highPrecisionBits)
    if getattr(check, "_done", False):
        return lay
    O.switchScene()
    try:
        O.resetThisScene()
        O.dt = 1.234567e-5
        seen = w.ConcreteAbi.readScene()
        if seen["dt"] != O.dt:
            _fail("Scene", "Scene::dt written by YADE", seen["dt"], O.dt)
        if seen["iter"] != O.iter or seen["time"] != O.time:
            _fail("Scene", "Scene::iter/time", (seen["iter"], seen["time"]), (O.iter, O.time))
        # members behind the optional ones (YADE_MPI's subdomain): compared before any pointer is followed
        O.engines = [w.ForceResetter(), w.NewtonIntegrator()]
        if (seen := w.ConcreteAbi.readScene())["nTags"] != len(O.tags.keys()) or seen["nEngines"] != len(O.engines):
            _fail("Scene", "lengths of Scene::tags and Scene::engines", (seen["nTags"], seen["nEngines"]), (len(O.tags.keys()), len(O.engines)))
        i = O.bodies.append(utils.sphere((1.5, -2.25, 3.125), 0.5))
        b = O.bodies[i]
        b.state.vel, b.state.mass = (4.5, 5.5, -6.5), 7.25
        n = w.ConcreteAbi.countBodies()
        if n != len(O.bodies):
            _fail("Scene", "number of bodies", n, len(O.bodies))
        sb = w.ConcreteAbi.readBody(i)
        for k, v in (("pos", b.state.pos), ("vel", b.state.vel), ("mass", b.state.mass)):
            if sb[k] != v:
                _fail("State", f"State::{k} written by YADE", sb[k], v)
        w.ConcreteAbi.writeDt(2.5e-6)
        if O.dt != 2.5e-6:
            _fail("Scene", "Scene::dt written by the plugin", 2.5e-6, O.dt)
        w.ConcreteAbi.writeBody(i, (-1.0, 2.0, -3.0), (0.25, 0.5, 0.75), 3.5)
        for k, v in (("pos", (-1.0, 2.0, -3.0)), ("vel", (0.25, 0.5, 0.75)), ("mass", 3.5)):
            got = getattr(b.state, k)
            if (got if k == "mass" else tuple(got)) != v:
                _fail("State", f"State::{k} written by the plugin", v, got)
        w.ConcreteAbi.addForce(i, (1.0, -2.0, 4.0))
        f = O.forces.f(i, sync=True)
        if tuple(f) != (1.0, -2.0, 4.0):
            _fail("ForceContainer", "force added by the plugin", (1.0, -2.0, 4.0), tuple(f))
    finally:
        O.resetThisScene()
        O.switchScene()
    check._done = True
    return lay
