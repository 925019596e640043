"""What the installed YADE is, and the compile defines a plugin needs to share its ABI.

Run with Debian's /usr/bin/python3:  yade_config.py [--cmake | --json] [--yade EXECUTABLE]
Prints version, libDir, pyDir, features and the defines derived from yade.config by the rules of YADE's own
CMakeLists.txt at 2023.02a (each rule names the CMake lines it mirrors). Imported by the tests too.
"""
import contextlib
import json
import os
import re
import shutil
import subprocess
import sys


class YadeNotFound(RuntimeError):
    pass


def find_py_dir(executable="yade-double"):
    """YADE's py/ folder, read from the launcher script (Debian's python3-yade link to it is broken)."""
    if os.environ.get("YADE_PY_DIR"):
        return os.environ["YADE_PY_DIR"]
    exe = shutil.which(executable)
    if not exe:
        raise YadeNotFound(f"'{executable}' is not on PATH: install Debian's yade package (apt-get install yade python3-yade)")
    with open(exe, encoding="utf-8", errors="replace") as f:
        m = re.search(r"sys\.path\.insert\(1,\s*'([^']+)'\)", f.read())
    if not m:
        raise YadeNotFound(f"{exe} does not look like a YADE launcher (no sys.path.insert of its py/ folder)")
    return m.group(1)


def load_config(py_dir):
    if not os.path.isfile(os.path.join(py_dir, "yade", "config.py")):
        raise YadeNotFound(f"{py_dir}/yade/config.py missing: is python3-yade installed?")
    sys.path.insert(0, py_dir)
    import yade.config as c  # plain module: no YADE boot
    return c


# feature of yade.config.features -> defines (YADE 2023.02a CMakeLists.txt)
FEATURE_DEFINES = [
    ("LOGGER", ["YADE_BOOST_LOG", "BOOST_LOG_DYN_LINK"]),  # l. 272-274
    ("COMPLEX_MP", ["YADE_COMPLEX_MP"]),  # l. 651-652
    ("MPFR", ["YADE_MPFR"]),  # l. 695-698
    ("VTK", ["YADE_VTK"]),  # l. 834
    ("OPENMP", ["YADE_OPENMP"]),  # l. 855
    ("GTS", ["YADE_GTS"]),  # l. 871
    ("QT5", ["YADE_OPENGL", "YADE_QT5", "QT_NO_KEYWORDS"]),  # l. 900-907
    ("CGAL", ["YADE_CGAL", "CGAL_DISABLE_ROUNDING_MATH_CHECK"]),  # l. 932-941 (and -frounding-math)
    ("PFVFLOW", ["FLOW_ENGINE"]),  # l. 944, 967
    ("LINSOLV", ["LINSOLV"]),  # l. 991
    ("CHOLMOD_GPU", ["PFV_GPU"]),  # l. 1004
    ("MPI", ["YADE_MPI"]),  # l. 1042
    ("TWOPHASEFLOW", ["TWOPHASEFLOW"]),  # l. 1076
    ("SPH", ["YADE_SPH"]),  # l. 1087
    ("LS_DEM", ["YADE_LS_DEM"]),  # l. 1094
    ("DEFORM", ["YADE_DEFORM"]),  # l. 1101
    ("FEMLIKE", ["YADE_FEM"]),  # l. 1108
    ("LIQMIGRATION", ["YADE_LIQMIGRATION"]),  # l. 1115
    ("GL2PS", ["YADE_GL2PS"]),  # l. 1125
    ("LBMFLOW", ["LBM_ENGINE"]),  # l. 1142
    ("MASK_ARBITRARY", ["YADE_MASK_ARBITRARY"]),  # l. 1150 (size: MASK_ARBITRARY_SIZE, not recorded in config)
    ("THERMAL", ["THERMAL"]),  # l. 1169
    ("PARTIALSAT", ["PARTIALSAT"]),  # l. 1176
    ("PROFILING", ["USE_TIMING_DELTAS", "ISC_TIMING"]),  # l. 1183-1184
    ("POTENTIAL_PARTICLES", ["YADE_POTENTIAL_PARTICLES"]),  # l. 1194
    ("POTENTIAL_BLOCKS", ["YADE_POTENTIAL_BLOCKS"]),  # l. 1217
]


def defines_from(features, bits, decimals, mpmath, max_log_level=5, boost_ge_153=True):
    """Compile defines of a YADE build with these yade.config values, in the order of YADE's CMakeLists.txt."""
    feats = set(features)
    out = []

    def add(*names):
        for n in names:
            if n not in out:
                out.append(n)

    if "LOGGER" in feats:
        add(*dict(FEATURE_DEFINES)["LOGGER"])
    add(f"MAX_LOG_LEVEL={max_log_level}")  # l. 294, always; yade.log.getMaxLevel() at run time
    if "COMPLEX_MP" in feats:
        add("YADE_COMPLEX_MP")
    if not mpmath:  # l. 633-640: RealHP<N> needs mpmath; config records MPMATH_IS_USED
        add("YADE_DISABLE_REAL_MULTI_HP")
    add(f"YADE_REAL_BIT={bits}", f"YADE_REAL_DEC={decimals}")  # l. 687-688
    if "MPFR" in feats:
        add("YADE_MPFR")
    if "VECTORIZE" not in feats:  # l. 783-785
        add("EIGEN_DONT_VECTORIZE", "EIGEN_DONT_ALIGN", "EIGEN_DISABLE_UNALIGNED_ARRAY_ASSERT")
    if boost_ge_153:  # l. 801-802
        add("YADE_ODEINT")
    for feat, defs in FEATURE_DEFINES[3:]:  # the rest, in CMakeLists.txt order
        if feat in feats:
            add(*defs)
    return out


def describe(executable="yade-double"):
    py_dir = find_py_dir(executable)
    with contextlib.redirect_stdout(sys.stderr):  # yade's modules print banners on import
        c = load_config(py_dir)
        max_log = 5
        try:  # yade.log is compiled (needs libyade); where it cannot load, YADE's default 5 stands
            from yade import log

            max_log = int(log.getMaxLevel())
        except Exception:
            pass
    defs = defines_from(c.features, c.highPrecisionBits, c.highPrecisionDecimalPlaces, c.highPrecisionMpmath, max_log)
    flags = ["-frounding-math"] if "CGAL" in c.features else []
    return {
        "executable": shutil.which(executable),
        "version": c.version,
        "revision": c.revision,
        "libDir": c.libDir,
        "pyDir": py_dir,
        "features": sorted(set(c.features)),
        "defines": defs,
        "flags": flags,
        "realBits": c.highPrecisionBits,
    }


def main(argv):
    exe = "yade-double"
    if "--yade" in argv:
        exe = argv[argv.index("--yade") + 1]
    try:
        d = describe(exe)
    except YadeNotFound as e:
        print(f"yade_config: {e}", file=sys.stderr)
        return 2
    if "--cmake" in argv:  # KEY=VALUE lines, lists ,-separated (CMake splits its own lists on ;)
        for k, v in d.items():
            print(f"{k}={','.join(map(str, v)) if isinstance(v, list) else v}")
    else:
        print(json.dumps(d, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
