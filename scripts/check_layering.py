#!/usr/bin/env python3
"""Checks tvsim's layering over the include graph (a ctest test, `layering`).

The build already keeps a module from including another engine module it does not link
(each module's headers are reachable only through its own include tree). This script
checks the same rules from the sources, and adds what include paths cannot enforce:
third-party headers that live in the compiler's default paths (tinyxml2.h, nlohmann/,
fmt/, ...) may be included only by the module that owns that library.

Usage: check_layering.py [REPO_ROOT]      exit 0 when clean, 1 with one line per violation
"""
import os
import re
import sys

# Engine modules and the modules each may include (the layers, bottom up). Keep in step
# with engine/CMakeLists.txt and docs/architecture.md.
MODULES = {
    "api": set(),
    "core": {"api"},
    "spec": {"api", "core"},
    "xml": {"api", "core"},
    "scene": {"api", "core", "spec", "xml"},
    "import": {"api", "core", "spec", "xml"},
    "analytic": {"api", "core", "spec"},
    "physics": {"api", "core", "spec"},
    "io": {"api", "core"},
    "render": {"api", "core", "spec", "io"},
    "sim": {"api", "core", "spec", "io", "analytic", "physics"},
    "campaign": {"api", "core", "spec", "xml", "scene", "io", "sim"},
    "testing": {"api", "core", "spec", "xml", "scene", "import", "io", "analytic", "physics", "sim", "controllers"},
    "app": {"api", "core", "spec", "xml", "scene", "import", "analytic", "physics", "io", "render",
            "sim", "campaign", "testing", "controllers"},
    "controllers": {"api"},
    # The Python package's binding (pybind11): above the command, over the same engine.
    "python": {"api", "core", "spec", "xml", "scene", "import", "analytic", "physics", "io", "render",
               "sim", "campaign", "testing", "app", "controllers"},
}

# Third-party headers by owner: (pattern on the included path, modules allowed to include it).
# Eigen and the C/C++ standard library are open to every module.
THIRD_PARTY = [
    (r"^(btBulletDynamicsCommon|btBulletCollisionCommon)\.h$|^(BulletDynamics|BulletCollision|LinearMath|Bullet3Common)/",
     {"physics"}),
    (r"^tinyxml2?\.h$", {"xml"}),  # engine/xml parses all XML: scenes, sweeps, URDF and MJCF line finding
    (r"^expat(_external)?\.h$", set()),  # not used: one XML library
    (r"^(GL|EGL|GLES\d?)/|^osmesa\.h$", {"render"}),
    (r"^assimp/", {"render"}),
    (r"^png\.h$|^zlib\.h$", {"render"}),
    (r"^plplot/|^plplot\.h$", {"render"}),
    (r"^ft2build\.h$|^freetype/|^fontconfig/", {"render"}),
    (r"^hdf5(_hl)?\.h$|^H5[A-Za-z]*\.h$", {"io"}),
    (r"^nlohmann/", {"io", "render", "sim", "campaign", "testing", "app", "python"}),
    (r"^fmt/", {"core", "spec", "xml", "scene", "import", "analytic", "physics", "io", "render", "sim",
                "campaign", "testing", "app", "python"}),
    (r"^CLI/", {"app"}),
    (r"^urdf_model/|^urdf_parser/|^urdf_world/|^console_bridge/", {"import"}),
    (r"^mujoco/|^mujoco\.h$", {"import"}),
    (r"^dlfcn\.h$", {"core", "sim"}),  # core/shared_library; sim's plugin loader until it uses it
    (r"^gtest/|^gmock/|^benchmark/", {"testing"}),
    (r"^pybind11/|^Python\.h$", {"python"}),  # the Python package's binding only
    (r"^boost/", {"campaign"}),  # Boost.Math's distributions: the study statistics
]

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def module_of(rel):
    parts = rel.split("/")
    if parts[0] == "engine" and len(parts) > 2:
        return parts[1]
    if parts[0] == "controllers":
        return "controllers"
    return None


def included_module(path):
    m = re.match(r"^engine/([a-z_]+)/", path)
    if m:
        return m.group(1)
    if path.startswith("tvsim/"):
        return "api"
    if path.startswith("controllers/"):
        return "controllers"
    return None


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
    problems = []
    edges = {}
    for top in ("engine", "controllers"):
        for dirpath, _, files in os.walk(os.path.join(root, top)):
            for f in sorted(files):
                if not f.endswith((".h", ".hpp", ".cc", ".cpp")):
                    continue
                full = os.path.join(dirpath, f)
                rel = os.path.relpath(full, root)
                mod = module_of(rel)
                if mod is None:
                    continue
                if mod not in MODULES:
                    problems.append(f"{rel}: module '{mod}' is not in the layering table (scripts/check_layering.py)")
                    continue
                with open(full, encoding="utf-8", errors="replace") as fh:
                    for lineno, line in enumerate(fh, 1):
                        m = INCLUDE.match(line)
                        if not m:
                            continue
                        inc = m.group(2)
                        if inc.startswith(".") or "/../" in inc:
                            problems.append(f"{rel}:{lineno}: relative include '{inc}': name the module")
                            continue
                        target = included_module(inc)
                        if target is not None:
                            if target != mod:
                                edges.setdefault(mod, set()).add(target)
                                if target not in MODULES[mod]:
                                    problems.append(f"{rel}:{lineno}: module '{mod}' may not include '{inc}' (module '{target}')")
                            if mod == "api" and not inc.startswith("tvsim/"):
                                problems.append(f"{rel}:{lineno}: the plugin API includes only tvsim/, Eigen and the standard library")
                            continue
                        for pattern, owners in THIRD_PARTY:
                            if re.search(pattern, inc):
                                if mod not in owners:
                                    owner = f"owned by {', '.join(sorted(owners))}" if owners else "tvsim does not use it"
                                    problems.append(f"{rel}:{lineno}: module '{mod}' may not include '{inc}' ({owner})")
                                break
                        else:
                            if m.group(1) == '"':
                                problems.append(f"{rel}:{lineno}: quoted include '{inc}' is not a module path")
                            elif mod in ("api", "controllers") and not re.match(r"^(Eigen|unsupported/Eigen)/|^[a-z_0-9]+(\.h)?$", inc):
                                problems.append(f"{rel}:{lineno}: '{inc}': {mod} sees Eigen and the standard library only")
    # The table is a DAG by construction only if nobody edits it into a cycle: check.
    seen, stack = set(), set()

    def visit(n, path):
        if n in stack:
            problems.append("cycle in the layering table: " + " -> ".join(path + [n]))
            return
        if n in seen:
            return
        seen.add(n)
        stack.add(n)
        for d in sorted(MODULES.get(n, ())):
            visit(d, path + [n])
        stack.discard(n)

    for n in sorted(MODULES):
        visit(n, [])
    for p in problems:
        print(p)
    if problems:
        print(f"{len(problems)} layering violation(s)")
        return 1
    print("layering: ok (" + ", ".join(f"{m} -> {{{', '.join(sorted(d))}}}" for m, d in sorted(edges.items())) + ")")
    return 0


if __name__ == "__main__":
    sys.exit(main())
