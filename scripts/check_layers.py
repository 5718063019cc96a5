#!/usr/bin/env python3
"""Checks that no source file includes a header of a layer above its own.

The layers, bottom up (docs/architecture.md):
  core/                 header-only basics                     may include: core
  idl/                  message types and their machinery      core
  runtime/              the component runtime and its harness  core, idl
  libs/NAME/            a pure library (no DDS)                core, itself, the libraries LIBRARY_USES
                                                               names for it (its tests also idl)
  components/NAME/      a plugin                               core, idl, runtime, any lib, itself
  cli/, tests/, bench/  applications on top                    anything

Between the pure libraries the order is explicit (LIBRARY_USES): a library uses only those
named for it, so one that holds shared pure code is used where it is, not copied.

A header belongs to the folder whose include/ directory holds it; the generated message
headers (hubot/idl/msgs.hpp, fastddsgen's *.h) belong to idl/. An include of a hubot/ header that
no folder holds is an error too.

And one naming rule for the components: components/NAME/ holds the component's source
NAME_component.cpp (beside it, other sources of the plugin: its drivers, its loaders), and its
tests in test/ are NAME_component_test.cpp (the component through the harness) or
NAME_ASPECT_test.cpp (one aspect: allocation, progress, a driver).

Usage: check_layers.py SOURCE_DIR       prints each violation as FILE:LINE: message, exit 1 if any
       check_layers.py --self-test      checks that a violation in a scratch tree is caught
"""
import os
import re
import sys
import tempfile

SOURCE_SUFFIXES = (".cpp", ".hpp", ".h", ".cc")
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]')
APPLICATIONS = ("cli", "tests", "bench")
# Which pure libraries each may use (none if not named): the dependency order between them.
LIBRARY_USES = {
    "study": ("learning",),  # the study's scripts run over the places demonstrations are generated on
    "execution": ("haptics",),  # teleoperation and the arbiter read the masters as the haptics library does
}


def layer_of(rel):
    """The layer of a file or include directory, given its path relative to the source tree."""
    parts = rel.split("/")
    if parts[0] in ("core", "idl", "runtime"):
        return parts[0]
    if parts[0] in ("libs", "components") and len(parts) > 2:
        return parts[0][:-1] + ":" + parts[1]  # "lib:raven", "component:arbiter"
    if parts[0] in APPLICATIONS:
        return "application"
    return None


def allowed(layer, is_test):
    if layer == "core":
        return lambda owner: owner == "core"
    if layer == "idl":
        return lambda owner: owner in ("core", "idl")
    if layer == "runtime":
        return lambda owner: owner in ("core", "idl", "runtime")
    if layer.startswith("lib:"):
        extra = ("idl",) if is_test else ()
        uses = tuple("lib:" + u for u in LIBRARY_USES.get(layer[4:], ()))
        return lambda owner: owner in ("core", layer) + uses + extra
    if layer.startswith("component:"):
        return lambda owner: owner in ("core", "idl", "runtime", layer) or owner.startswith("lib:")
    return lambda owner: True


def header_owners(root):
    """Maps 'hubot/…' include names to the layer of the include/ directory holding them."""
    owners = {"hubot/idl/msgs.hpp": "idl"}
    for top in ("core", "idl", "runtime", "libs", "components"):
        for folder, dirs, files in os.walk(os.path.join(root, top)):
            dirs[:] = [d for d in dirs if d != "node_modules"]
            rel = os.path.relpath(folder, root)
            marker = "/include/"
            if marker not in rel + "/":
                continue
            base = rel[: (rel + "/").index(marker)]
            inside = os.path.relpath(folder, os.path.join(root, base, "include"))
            for f in files:
                if f.endswith(SOURCE_SUFFIXES):
                    owners[os.path.normpath(os.path.join(inside, f))] = layer_of(base + "/x")
    return owners


def include_prefix(layer):
    """The include path a header of `layer` lives under."""
    if layer in ("core", "idl", "runtime"):
        return "hubot/" + layer + "/"
    return "hubot/" + layer.split(":", 1)[1] + "/"


def check_header_paths(root):
    """Each header's include path names the layer that holds it."""
    problems = []
    for name, owner in sorted(header_owners(root).items()):
        if name == "hubot/idl/msgs.hpp":
            continue
        if not name.startswith(include_prefix(owner)):
            problems.append(f"{name}: a header of {owner} is included as {include_prefix(owner)}..., not {name}")
    return problems


def generated(name, idl_stems):
    """fastddsgen writes NAME.h and NAMEPubSubTypes.h for each idl/NAME.idl (into hubot/msg/)."""
    stem = name.removeprefix("hubot/msg/")
    return stem.endswith(".h") and "/" not in stem and stem[:-2].removesuffix("PubSubTypes") in idl_stems


def check(root):
    owners = header_owners(root)
    idl_stems = {f[:-4] for f in os.listdir(os.path.join(root, "idl")) if f.endswith(".idl")} \
        if os.path.isdir(os.path.join(root, "idl")) else set()
    problems = []
    for top in ("core", "idl", "runtime", "libs", "components") + APPLICATIONS:
        for folder, dirs, files in os.walk(os.path.join(root, top)):
            dirs[:] = [d for d in dirs if d != "node_modules"]
            for f in sorted(files):
                if not f.endswith(SOURCE_SUFFIXES):
                    continue
                path = os.path.join(folder, f)
                rel = os.path.relpath(path, root)
                layer = layer_of(rel)
                if layer is None:
                    continue
                is_test = "/test/" in rel or "/fuzz/" in rel
                ok = allowed(layer, is_test)
                with open(path, encoding="utf-8") as text:
                    for number, line in enumerate(text, 1):
                        m = INCLUDE.match(line)
                        if not m:
                            continue
                        name = m.group(1)
                        if name in owners:
                            owner = owners[name]
                        elif generated(name, idl_stems):
                            owner = "idl"
                        elif name.startswith("hubot/"):
                            problems.append(f"{rel}:{number}: includes {name}, which no layer holds")
                            continue
                        else:
                            continue  # a system header or a file of the same folder
                        if not ok(owner):
                            problems.append(f"{rel}:{number}: {layer} includes {name} of {owner}, "
                                            f"a layer it may not use")
    return problems


def check_names(root):
    """Each component's source and tests named by the rule (see the module's description)."""
    problems = []
    top = os.path.join(root, "components")
    if not os.path.isdir(top):
        return problems
    for name in sorted(os.listdir(top)):
        folder = os.path.join(top, name)
        if not os.path.isfile(os.path.join(folder, "CMakeLists.txt")):
            continue
        if not os.path.isfile(os.path.join(folder, name + "_component.cpp")):
            problems.append(f"components/{name}: no {name}_component.cpp (a component's source is NAME_component.cpp)")
        tests = os.path.join(folder, "test")
        if os.path.isdir(tests):
            for f in sorted(os.listdir(tests)):
                if f.endswith("_test.cpp") and not f.startswith(name + "_"):
                    problems.append(f"components/{name}/test/{f}: a component's test is {name}_component_test.cpp "
                                    f"or {name}_ASPECT_test.cpp")
    return problems


def self_test():
    with tempfile.TemporaryDirectory() as root:
        def write(rel, text):
            os.makedirs(os.path.dirname(os.path.join(root, rel)), exist_ok=True)
            with open(os.path.join(root, rel), "w", encoding="utf-8") as f:
                f.write(text)
        write("core/include/hubot/core/files.hpp", "#pragma once\n")
        write("runtime/include/hubot/runtime/process.hpp", '#include "hubot/core/files.hpp"\n')
        write("libs/raven/include/hubot/raven/itp.hpp", '#include "hubot/core/files.hpp"\n')
        write("libs/raven/src/itp.cpp", '#include "hubot/raven/itp.hpp"\n#include <vector>\n')
        write("components/arbiter/arbiter_component.cpp", '#include "hubot/runtime/process.hpp"\n')
        write("components/arbiter/CMakeLists.txt", "")
        write("components/arbiter/test/arbiter_component_test.cpp", "")
        write("libs/learning/include/hubot/learning/generator.hpp", '#include "hubot/core/files.hpp"\n')
        write("libs/study/src/scripts.cpp", '#include "hubot/learning/generator.hpp"\n')  # named in LIBRARY_USES
        if check(root) or check_names(root) or check_header_paths(root):
            print("self-test: a clean tree was reported:", check(root) + check_names(root) + check_header_paths(root))
            return 1
        write("libs/raven/src/bridge.cpp", '#include <cmath>\n#include "hubot/runtime/process.hpp"\n')
        write("runtime/src/graph.cpp", '#include "hubot/raven/itp.hpp"\n')
        write("core/include/hubot/core/rig.hpp", '#include "hubot/nowhere.hpp"\n')
        write("runtime/include/hubot/qos.hpp", "#pragma once\n")  # a runtime header not under hubot/runtime/
        write("libs/raven/src/sim.cpp", '#include "hubot/learning/generator.hpp"\n')  # a library not named for it
        write("components/arbiter/test/progress_test.cpp", "")  # not named by the rule
        write("components/scene/CMakeLists.txt", "")
        write("components/scene/scene.cpp", "")  # not NAME_component.cpp
        found = check(root) + check_names(root) + check_header_paths(root)
        expected = ["libs/raven/src/bridge.cpp:2:", "runtime/src/graph.cpp:1:",
                    "core/include/hubot/core/rig.hpp:1:", "libs/raven/src/sim.cpp:1:",
                    "components/arbiter/test/progress_test.cpp:", "components/scene: no scene_component.cpp",
                    "hubot/qos.hpp: a header of runtime"]
        missing = [e for e in expected if not any(p.startswith(e) for p in found)]
        if missing or len(found) != len(expected):
            print("self-test: expected violations at", expected, "found", found)
            return 1
        print("self-test: the seven planted violations were each reported")
        return 0


def main(argv):
    if argv[1:] == ["--self-test"]:
        return self_test()
    if len(argv) != 2:
        print(__doc__.strip().splitlines()[-2], file=sys.stderr)
        return 2
    problems = check(argv[1]) + check_names(argv[1]) + check_header_paths(argv[1])
    for p in problems:
        print(p)
    if problems:
        print(f"{len(problems)} include(s) or name(s) against the layer order or the naming rules", file=sys.stderr)
        return 1
    print("every include follows the layer order and names its layer, every component the naming rule")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
