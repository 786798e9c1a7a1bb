#!/usr/bin/env python3
"""Checks that every crate is listed in ARCHITECTURE.md and depends (dev-dependencies too) only on
lower layers, and that the test-support crate is a dev-dependency only."""
import pathlib
import re
import sys
import tomllib

root = pathlib.Path(__file__).resolve().parent.parent
layers = {}
for line in (root / "ARCHITECTURE.md").read_text().splitlines():
    m = re.match(r"\|\s*`(tracksuit-[a-z-]+)`\s*\|\s*(\d+)\s*\|", line)
    if m:
        layers[m.group(1)] = int(m.group(2))

problems = []
for manifest in sorted(root.glob("crates/*/Cargo.toml")):
    package = tomllib.loads(manifest.read_text())
    name = package["package"]["name"]
    if name not in layers:
        problems.append(f"{name} is not listed in ARCHITECTURE.md")
        continue
    if "tracksuit-testkit" in package.get("dependencies", {}):
        problems.append(f"{name} depends on tracksuit-testkit: test support is a dev-dependency only")
    for dep in [*package.get("dependencies", {}), *package.get("dev-dependencies", {})]:
        if dep.startswith("tracksuit-"):
            if dep not in layers:
                problems.append(f"{name} depends on unlisted {dep}")
            elif layers[dep] >= layers[name]:
                problems.append(f"{name} (layer {layers[name]}) depends on {dep} (layer {layers[dep]}): not a lower layer")

if problems:
    print("architecture check failed:\n  " + "\n  ".join(problems))
    sys.exit(1)
print(f"architecture check: {len(layers)} crates, dependencies point down")
