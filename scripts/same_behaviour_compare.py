#!/usr/bin/env python3
"""The comparison half of scripts/same-behaviour.sh: WORKDIR/base against
WORKDIR/new (and the cross checks). Prints one line per difference, exits 1
when there is any. Wall times are masked; the documented changes of form
(config.yaml's gone rollout keys and curriculum rule, the checkpoint's
ppo_config text) are applied to the baseline's files before comparing."""
import csv, json, re, struct, sys
from pathlib import Path

import yaml

W = Path(sys.argv[1])
BASE, NEW = W / "base", W / "new"
WALL_COLUMNS = {"wall_s", "steps_per_s", "rollout_s", "learner_s", "eval_wall_s"}
problems = []


def differ(what, detail=""):
    problems.append(f"DIFF {what} {detail}".rstrip())


def mask(text):
    for d in ("base", "new", "cross-base", "cross"):
        text = text.replace(str(W / d), "<W>")
    text = re.sub(r"\bin \d+ s\b", "in # s", text)
    text = re.sub(r"learner share of wall time \d+%", "learner share #", text)
    text = re.sub(r"finished in \d+ s", "finished in # s", text)
    text = re.sub(r"\d+ steps in \d+ s", "# steps in # s", text)
    return text


def compare_outputs(a, b, label):
    for f in sorted((a / "out").glob("*")):
        g = b / "out" / f.name
        if not g.exists():
            differ(f"{label}/out/{f.name}", "missing")
            continue
        ta, tb = f.read_text(errors="replace"), g.read_text(errors="replace")
        if f.name.startswith("compare") and f.suffix == ".stdout" and label == "new":
            continue  # tables of two trainings: wall times differ (cross check below)
        if mask(ta) != mask(tb):
            differ(f"{label}/out/{f.name}", first_diff(mask(ta), mask(tb)))


def first_diff(a, b):
    la, lb = a.splitlines(), b.splitlines()
    for i, (x, y) in enumerate(zip(la, lb)):
        if x != y:
            return f"line {i + 1}:\n    - {x}\n    + {y}"
    return f"lengths {len(la)} vs {len(lb)} lines"


def read_csv(path, skip):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head = rows[0]
    keep = [i for i, h in enumerate(head) if not any(h.startswith(s) for s in skip)]
    return [[r[i] for i in keep] for r in rows]


def safetensors(path):
    data = path.read_bytes()
    (n,) = struct.unpack("<Q", data[:8])
    header = json.loads(data[8 : 8 + n])
    meta = header.pop("__metadata__", {})
    body = data[8 + n :]
    tensors = {k: (v["dtype"], v["shape"], body[v["data_offsets"][0] : v["data_offsets"][1]]) for k, v in header.items()}
    return meta, tensors


ROLLOUT_KEYS = ("rollout_workers", "overlap", "overlap_decoupled")
RULE_FIELDS = {
    "fixed": {"stage_fractions"},
    "adaptive": {"success_threshold", "window_updates", "plateau_min_gain", "min_stage_fraction", "max_stage_fraction"},
    "gap": {"gap_tolerance", "gap_patience_evals", "gap_plateau_min_gain", "min_stage_fraction", "max_stage_fraction"},
}


def migrate_ppo_yaml(ppo):
    """The PPO section without the rollout choices (gone since issue 29)."""
    return {k: v for k, v in ppo.items() if k not in ROLLOUT_KEYS}


def migrate_config(c):
    """A baseline config.yaml in the new form: no rollout choices (README:
    Configuration), only the curriculum rule's own settings."""
    c = dict(c)
    c.pop("rollout", None)
    c["ppo"] = migrate_ppo_yaml(c["ppo"])
    cur = dict(c["curriculum"])
    rule = cur["rule"]
    shared = {"enabled", "stages", "rule"}
    c["curriculum"] = {k: v for k, v in cur.items() if k in shared or k in RULE_FIELDS[rule]}
    return c


def compare_config(a, b, label):
    ca, cb = yaml.safe_load(a.read_text()), yaml.safe_load(b.read_text())
    ca, cb = [migrate_config(c) for c in (ca, cb)]
    if ca != cb:
        differ(label, f"\n    - {ca}\n    + {cb}")


def compare_runs(a, b, label):
    for f in sorted(a.rglob("*")):
        rel = f.relative_to(a)
        g = b / rel
        if f.is_dir() or f.name == "lock" or rel.parts[0] == "plots":
            continue
        if not g.exists():
            differ(f"{label}/{rel}", "missing")
        elif f.name == "metrics.csv":
            if read_csv(f, WALL_COLUMNS) != read_csv(g, WALL_COLUMNS):
                differ(f"{label}/{rel}")
        elif f.name == "compare.csv":
            if read_csv(f, ("wall",)) != read_csv(g, ("wall",)):
                differ(f"{label}/{rel}")
        elif f.name == "compare.md" or f.suffix == ".png" and "frames" not in rel.parts:
            continue  # wall times of two trainings; checked by the cross run
        elif f.name in ("config.yaml",):
            compare_config(f, g, f"{label}/{rel}")
        elif f.name == "done.json":
            da, db = json.loads(f.read_text()), json.loads(g.read_text())
            da.pop("wall_s", None), db.pop("wall_s", None)
            if da != db:
                differ(f"{label}/{rel}", f"{da} vs {db}")
        elif f.suffix == ".safetensors":
            ma, ta = safetensors(f)
            mb, tb = safetensors(g)
            if ta != tb:
                differ(f"{label}/{rel}", "tensors")
            for k in set(ma) | set(mb):
                if k in ("extra.wall_s", "extra.eval_wall_s"):
                    continue
                va, vb = ma.get(k), mb.get(k)
                if k == "ppo_config" and va is not None and vb is not None:
                    pa, pb = (migrate_ppo_yaml(yaml.safe_load(v)) for v in (va, vb))
                    if pa != pb:
                        differ(f"{label}/{rel}", f"ppo_config {pa} vs {vb}")
                elif va != vb:
                    differ(f"{label}/{rel}", f"metadata {k}: {va!r} vs {vb!r}")
        elif f.name.endswith(".log"):
            continue
        elif f.read_bytes() != g.read_bytes():
            differ(f"{label}/{rel}", "bytes")


compare_outputs(BASE, NEW, "new")
for d in sorted(BASE.iterdir()):
    if d.is_dir() and d.name not in ("out", "bin"):
        compare_runs(d, NEW / d.name, f"new/{d.name}")
for f in sorted(BASE.glob("*.mcap")):
    if f.read_bytes() != (NEW / f.name).read_bytes():
        differ(f"new/{f.name}", "bytes")
# The new binary on the baseline's own folders.
for name in ("compare.md", "compare.csv"):
    if (BASE / "cmp" / name).read_bytes() != (W / "cross" / "cmp" / name).read_bytes():
        differ(f"cross/cmp/{name}", first_diff((BASE / "cmp" / name).read_text(), (W / "cross" / "cmp" / name).read_text()))
if (BASE / "out" / "compare-from.stdout").read_text() != (W / "cross" / "out" / "compare-from.stdout").read_text():
    differ("cross/out/compare-from.stdout")
compare_outputs(W / "cross-base", W / "cross", "cross")
compare_runs(W / "cross-base" / "reach", W / "cross" / "reach", "cross/reach")

for p in problems:
    print(p)
print(f"{len(problems)} differences")
sys.exit(1 if problems else 0)
