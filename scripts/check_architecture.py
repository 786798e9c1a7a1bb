#!/usr/bin/env python3
"""Checks the workspace's layering against ARCHITECTURE.md and every crate's Cargo.toml:

- every crate is listed, and its tracksuit dependencies (dev-dependencies too) are in lower layers;
- the test-support crate (tracksuit-testkit) is a dev-dependency only, of crates above every crate
  it depends on itself;
- the outside crates that carry a concern stay in the crate of that concern: ONNX Runtime only in
  the inference crate, the GUI stack only in the viewer, OSC and HID only in live I/O;
- the crates table lists the crates in layer order."""
import pathlib
import re
import sys
import tomllib

TESTKIT = "tracksuit-testkit"
# outside crate -> the only crate that may depend on it (any kind of dependency)
CONFINED = {
    "ort": "tracksuit-infer",
    "egui": "tracksuit-viewer",
    "eframe": "tracksuit-viewer",
    "egui-wgpu": "tracksuit-viewer",
    "egui_plot": "tracksuit-viewer",
    "egui_kittest": "tracksuit-viewer",
    "wgpu": "tracksuit-viewer",
    "winit": "tracksuit-viewer",
    "rosc": "tracksuit-live",
    "hidapi": "tracksuit-live",
}
DEP_TABLES = ("dependencies", "dev-dependencies", "build-dependencies")

ROOT = pathlib.Path(__file__).resolve().parent.parent


def read_layers(root: pathlib.Path) -> list[tuple[str, int]]:
    """The (crate, layer) rows of ARCHITECTURE.md's crates table, in the order written."""
    rows = []
    for line in (root / "ARCHITECTURE.md").read_text().splitlines():
        m = re.match(r"\|\s*`(tracksuit-[a-z-]+)`\s*\|\s*(\d+)\s*\|", line)
        if m:
            rows.append((m.group(1), int(m.group(2))))
    return rows


def all_deps(package: dict) -> dict[str, str]:
    """Every dependency name (target-specific tables included) -> the table it is in."""
    found = {}
    tables = [package] + list(package.get("target", {}).values())
    for table in tables:
        for kind in DEP_TABLES:
            for dep in table.get(kind, {}):
                found.setdefault(dep, kind)
    return found


def testkit_floor(root: pathlib.Path, layers: dict[str, int]) -> int:
    """The highest layer among the crates the test-support crate depends on (-1 for none)."""
    manifest = root / "crates" / TESTKIT / "Cargo.toml"
    if not manifest.is_file():
        return -1
    deps = all_deps(tomllib.loads(manifest.read_text()))
    return max((layers.get(dep, -1) for dep in deps if dep.startswith("tracksuit-")), default=-1)


def check_crate(name: str, package: dict, layers: dict[str, int], floor: int) -> list[str]:
    problems = []
    deps = all_deps(package)
    for dep, kind in deps.items():
        owner = CONFINED.get(dep)
        if owner is not None and owner != name:
            problems.append(f"{name} depends on {dep}: only {owner} may")
        if not dep.startswith("tracksuit-"):
            continue
        if dep not in layers:
            problems.append(f"{name} depends on unlisted {dep}")
        elif dep == TESTKIT:
            if kind != "dev-dependencies":
                problems.append(f"{name} depends on {TESTKIT}: test support is a dev-dependency only")
            elif layers[name] <= floor:
                problems.append(f"{name} (layer {layers[name]}) dev-depends on {TESTKIT}, which depends on layer {floor}")
        elif layers[dep] >= layers[name]:
            problems.append(f"{name} (layer {layers[name]}) depends on {dep} (layer {layers[dep]}): not a lower layer")
    return problems


def check(root: pathlib.Path) -> list[str]:
    """Every problem found in the workspace at ``root``."""
    rows = read_layers(root)
    layers = dict(rows)
    problems = []
    order = [layer for _, layer in rows]
    if order != sorted(order):
        problems.append("ARCHITECTURE.md lists the crates out of layer order")
    for manifest in sorted(root.glob("crates/*/Cargo.toml")):
        package = tomllib.loads(manifest.read_text())
        name = package["package"]["name"]
        if name not in layers:
            problems.append(f"{name} is not listed in ARCHITECTURE.md")
            continue
        problems += check_crate(name, package, layers, testkit_floor(root, layers))
    return problems


def main() -> int:
    problems = check(ROOT)
    if problems:
        print("architecture check failed:\n  " + "\n  ".join(problems))
        return 1
    print(f"architecture check: {len(read_layers(ROOT))} crates, dependencies point down, outside crates where they belong")
    return 0


if __name__ == "__main__":
    sys.exit(main())
