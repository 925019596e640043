"""yade-concrete: the bonded-sphere concrete model of Ma'arif, Gao & Li as a YADE plugin, and the two lab tests.

In a yade session with the plugin loaded (build/yade-concrete, or plain yade after ``cmake --install``)::

    import yade_concrete
    yade_concrete.abi.check()          # the plugin was built for this YADE (done by the scene builders too)

From Debian's /usr/bin/python3, ``yade_concrete.boot.boot()`` starts YADE with the plugin first.
"""
from . import abi  # noqa: F401

__all__ = ["abi"]

# the lab tests (issue 4): yade_concrete.compression(grade='C25', n=2000) builds O's scene; O.run() runs it
from . import params  # noqa: E402,F401
from .scene import brazilian, build, compression, run  # noqa: E402,F401

__all__ += ["params", "compression", "brazilian", "build", "run"]
