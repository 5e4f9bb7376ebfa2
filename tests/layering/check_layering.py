#!/usr/bin/env python3
"""Fails when an include or a link runs up the layer order (docs/architecture.md).

The allowed dependencies of each layer are read from cmake/LincovMcLayers.cmake under ROOT, the
same table lincov_mc_add_layer() checks at configure time. For each layer folder ROOT/<layer>:
- every `#include <lincov_mc/X/...>` or `"lincov_mc/X/..."` in its sources and headers must name
  the layer itself or one it may depend on, and no `#include "../..."` may leave the folder;
- every `lincov_mc::X` in its CMakeLists.txt (DEPS, target_link_libraries) must be allowed; a
  library `lincov_mc::X_part` (a layer's second library) counts as layer X.
Prints one line per violation (file:line: what) and exits 1 if there is any, else 0.

Usage: check_layering.py ROOT [--table FILE]   (FILE: the table to use instead of ROOT's)
"""
import pathlib
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]')
PROJECT_HEADER = re.compile(r"^lincov_mc/([a-z_]+)/")
TABLE = re.compile(r'set\(LINCOV_MC_LAYER_DEPS_([a-z_]+)\s+"([^"]*)"\)')
LINK = re.compile(r"lincov_mc::([a-z_]+)")
SOURCE_SUFFIXES = {".hpp", ".cpp", ".h", ".cc", ".ipp"}


def layer_table(path):
    table = {name: set(filter(None, deps.split(";"))) for name, deps in
             TABLE.findall(path.read_text())}
    if not table:
        sys.exit(f"{path}: no LINCOV_MC_LAYER_DEPS_* entries")
    return table


def check_sources(root, layer, allowed, problems):
    folder = root / layer
    for path in sorted(folder.rglob("*")):
        if path.suffix not in SOURCE_SUFFIXES or not path.is_file():
            continue
        for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            header = m.group(1)
            where = f"{path.relative_to(root)}:{number}"
            used = PROJECT_HEADER.match(header)
            if used and used.group(1) != layer and used.group(1) not in allowed:
                problems.append(f"{where}: layer '{layer}' includes <{header}> of layer "
                                f"'{used.group(1)}'; it may use only {sorted(allowed)}")
            if header.startswith(".."):
                target = (path.parent / header).resolve()
                if folder.resolve() not in target.parents:
                    problems.append(f"{where}: layer '{layer}' includes \"{header}\", outside "
                                    f"its folder")


def check_links(root, layer, allowed, problems):
    cmake = root / layer / "CMakeLists.txt"
    if not cmake.is_file():
        return
    for number, line in enumerate(cmake.read_text().splitlines(), 1):
        code = line.split("#", 1)[0]
        for dep in LINK.findall(code):
            # A layer's own second library (lincov_mc::systems_schemas) is part of that layer.
            dep = dep.split("_", 1)[0]
            if dep not in allowed and dep not in (layer, "options"):
                problems.append(f"{cmake.relative_to(root)}:{number}: layer '{layer}' links "
                                f"lincov_mc::{dep}; it may link only {sorted(allowed)}")


def main():
    args = sys.argv[1:]
    if len(args) not in (1, 3) or (len(args) == 3 and args[1] != "--table"):
        sys.exit(__doc__)
    root = pathlib.Path(args[0])
    table = layer_table(pathlib.Path(args[2]) if len(args) == 3 else
                        root / "cmake" / "LincovMcLayers.cmake")
    problems = []
    for layer, allowed in table.items():
        if (root / layer).is_dir():
            check_sources(root, layer, allowed, problems)
            check_links(root, layer, allowed, problems)
    for p in problems:
        print(p)
    print(f"check_layering: {len(table)} layers, {len(problems)} violation(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
