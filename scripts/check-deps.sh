#!/usr/bin/env bash
# Fails when a crate in Cargo.toml ([dependencies], [build-dependencies],
# [dev-dependencies]) is named nowhere in src/, build.rs, benches/ or tests/
# (as `name::` or `use name`, with - read as _), or one in python/Cargo.toml
# nowhere in python/src/.
#
# Not cargo-machete: `cargo install --locked cargo-machete` took 4 min 18 s
# here (2 min 24 s of CPU, machine busy), and its current release (0.10.1)
# does not compile on this Rust (1.95), so it would need a pin. It greps
# the sources for the names too; this does the same in a second.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 - <<'PYEOF'
import pathlib, re, sys, tomllib

# (manifest, source folders, extra files): the CLI crate and the Python one.
crates = [
    ("Cargo.toml", ["src", "benches", "tests"], ["build.rs"]),
    ("python/Cargo.toml", ["python/src"], []),
]
sections = ["dependencies", "build-dependencies", "dev-dependencies"]
unused, total = [], 0
for manifest_path, dirs, extra in crates:
    manifest = tomllib.load(open(manifest_path, "rb"))
    files = [p for d in dirs for p in pathlib.Path(d).rglob("*.rs")]
    files += [pathlib.Path(f) for f in extra if pathlib.Path(f).is_file()]
    named = set()
    for f in files:
        text = f.read_text(encoding="utf-8")
        named.update(re.findall(r"\b([A-Za-z_][A-Za-z0-9_]*)::", text))
        named.update(re.findall(r"\b(?:use|extern crate)\s+([A-Za-z_][A-Za-z0-9_]*)", text))
    for section in sections:
        # The key is the name code uses, also for `alias = { package = .. }`.
        for name in manifest.get(section, {}):
            total += 1
            if name.replace("-", "_") not in named:
                unused.append(f"{name} ({manifest_path} [{section}])")
if unused:
    print("check-deps: dependencies named nowhere in their crate's sources:")
    for u in unused:
        print(f"  {u}")
    print("use them where they serve or remove them from Cargo.toml")
    sys.exit(1)
print(f"check-deps: all {total} dependencies are used")
PYEOF
