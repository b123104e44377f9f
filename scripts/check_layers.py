#!/usr/bin/env python3
"""Checks that every #include obeys the layer order of docs/architecture.md.

The layers and what each may use are read from the build itself: each
src/<folder>/CMakeLists.txt declares kdes_add_layer(<name> ... DEPENDS kdes_<layer> ...).
A file of layer L (include/kdes/<folder>/..., src/<folder>/...) may include
"kdes/<M>/..." (or, from src/, "../<M>/...") only if M is L or a layer L depends on,
directly or through others.
The features folder holds two layers: its covariance* files are the covariance layer.
Public headers (include/) may not include private ones (src/). The Layers table of
docs/architecture.md must list the same layers in the same order as src/CMakeLists.txt.

Usage: scripts/check_layers.py [SOURCE_DIR]; exit 0 when clean, 1 with one line per
violation (file:line: what) otherwise.
"""
import pathlib
import re
import sys

ROOT = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parent.parent)
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def read_layers():
    """name -> set of direct layer dependencies, from kdes_add_layer calls."""
    deps = {}
    for cmake in sorted((ROOT / "src").glob("*/CMakeLists.txt")):
        text = re.sub(r"#[^\n]*", "", cmake.read_text())
        for call in re.finditer(r"kdes_add_layer\(\s*(\w+)(.*?)\)", text, re.S):
            name, body = call.group(1), call.group(2)
            after = body.split("DEPENDS", 1)[1] if "DEPENDS" in body else ""
            deps[name] = set(re.findall(r"\bkdes_([a-z]+)\b", after))
    return deps


def closure(deps):
    allowed = {}

    def visit(name, stack=()):
        if name in allowed:
            return allowed[name]
        if name in stack:
            raise SystemExit(f"layer cycle: {' -> '.join(stack + (name,))}")
        below = set()
        for d in deps.get(name, ()):
            below |= {d} | visit(d, stack + (name,))
        allowed[name] = below
        return below

    for name in deps:
        visit(name)
    return allowed


def layer_of(rel):
    """The layer a path under include/kdes or src belongs to (None outside layers)."""
    parts = rel.parts
    if parts[0] == "include" and len(parts) >= 4 and parts[1] == "kdes":
        folder = parts[2]
    elif parts[0] == "src" and len(parts) >= 3:
        folder = parts[1]
    else:
        return None
    if folder == "features" and rel.name.startswith("covariance"):
        return "covariance"
    return folder


def included_layer(path):
    """The layer of an include "kdes/<folder>/<file>" (None for kdes/version.h, others)."""
    m = re.match(r"kdes/([a-z_]+)/(.+)$", path)
    if not m:
        return None
    folder, name = m.group(1), pathlib.PurePath(m.group(2)).name
    if folder == "features" and name.startswith("covariance"):
        return "covariance"
    return folder


def table_layers():
    text = (ROOT / "docs" / "architecture.md").read_text()
    section = text.split("## Layers", 1)[1]
    return [m.group(1) for m in re.finditer(r"^\| (\w+) \|", section, re.M)
            if m.group(1) not in ("layer",)]


def main():
    deps = read_layers()
    allowed = closure(deps)
    errors = []
    for path in sorted(list((ROOT / "include" / "kdes").rglob("*")) + list((ROOT / "src").rglob("*"))):
        if path.suffix not in (".h", ".hpp", ".cpp"):
            continue
        rel = path.relative_to(ROOT)
        layer = layer_of(rel)
        if layer not in deps:
            continue
        for number, line in enumerate(path.read_text().splitlines(), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            target = m.group(1)
            if rel.parts[0] == "include" and not target.startswith("kdes/"):
                errors.append(f"{rel}:{number}: public header includes private \"{target}\"")
                continue
            used = included_layer(target)
            if target.startswith("../"):  # another folder's private header: src/<layer>/...
                resolved = (path.parent / target).resolve()
                try:
                    used = layer_of(resolved.relative_to(ROOT.resolve()))
                except ValueError:
                    used = None
            if used is None or used == layer:
                continue
            if used not in deps:
                errors.append(f"{rel}:{number}: includes \"{target}\" of unknown layer {used}")
            elif used not in allowed[layer]:
                errors.append(f"{rel}:{number}: layer {layer} includes \"{target}\" of layer {used}, "
                              f"which it does not depend on (src/.../CMakeLists.txt DEPENDS)")
    order = re.search(r"foreach\(layer ([a-z ]+)\)", (ROOT / "src" / "CMakeLists.txt").read_text())
    folders = order.group(1).split() if order else []
    table = table_layers()
    expected = [f for f in folders if f in deps or f == "features"]
    documented = [t for t in table if t in deps or t == "features"]
    # The features folder's second layer (covariance) shares the features row.
    if documented != expected:
        errors.append(f"docs/architecture.md: Layers table lists {documented}, "
                      f"src/CMakeLists.txt builds {expected}")
    for e in errors:
        print(e)
    if errors:
        print(f"{len(errors)} layer violation(s)")
        return 1
    print(f"layers: {len(deps)} layers, every include obeys their order")
    return 0


if __name__ == "__main__":
    sys.exit(main())
