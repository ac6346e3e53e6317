#!/usr/bin/env bash
# Fails when a crate in Cargo.toml ([dependencies], [build-dependencies],
# [dev-dependencies]) is named nowhere in src/, build.rs, benches/ or tests/
# (as `name::` or `use name`, with - read as _).
#
# Not cargo-machete: `cargo install --locked cargo-machete` took 4 min 18 s
# here (2 min 24 s of CPU, machine busy), and its current release (0.10.1)
# does not compile on this Rust (1.95), so it would need a pin. It greps
# the sources for the names too; this does the same in a second.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 - <<'PYEOF'
import pathlib, re, sys, tomllib

manifest = tomllib.load(open("Cargo.toml", "rb"))
sections = ["dependencies", "build-dependencies", "dev-dependencies"]
files = [p for d in ["src", "benches", "tests"] for p in pathlib.Path(d).rglob("*.rs")]
files += [pathlib.Path("build.rs")] if pathlib.Path("build.rs").is_file() else []
named = set()
for f in files:
    text = f.read_text(encoding="utf-8")
    named.update(re.findall(r"\b([A-Za-z_][A-Za-z0-9_]*)::", text))
    named.update(re.findall(r"\b(?:use|extern crate)\s+([A-Za-z_][A-Za-z0-9_]*)", text))
unused = []
for section in sections:
    # The key is the name code uses, also for `alias = { package = .. }`.
    for name in manifest.get(section, {}):
        if name.replace("-", "_") not in named:
            unused.append(f"{name} ([{section}])")
if unused:
    print("check-deps: dependencies named nowhere in src/, build.rs, benches/, tests/:")
    for u in unused:
        print(f"  {u}")
    print("use them where they serve or remove them from Cargo.toml")
    sys.exit(1)
total = sum(len(manifest.get(s, {})) for s in sections)
print(f"check-deps: all {total} dependencies are used")
PYEOF
