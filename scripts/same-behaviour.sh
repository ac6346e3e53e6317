#!/usr/bin/env bash
# Same behaviour, byte for byte (wall times aside), of two builds of the CLI:
#   scripts/same-behaviour.sh BASELINE_BIN NEW_BIN [WORKDIR]
# Runs a seeded set of commands with each binary (both called
# `complexity-curriculum`, each in its own folder, so help texts name the same
# program) and compares what they print and write: stdout and exit codes,
# metrics.csv (wall-time columns aside), checkpoints (every tensor byte-equal;
# metadata equal but for the wall times and the `ppo_config` text), MCAP
# recordings, MJCF scenes, plots and compare.md/csv. The baseline's outputs
# are kept in WORKDIR/base and reused when WORKDIR/base/.done exists.
# `compare --from` and `train --resume` are checked on the baseline's own
# folders too (the new binary reading what the old one wrote). Exit 0 when
# everything matches.
set -uo pipefail
BASE_BIN=$(realpath "$1"); NEW_BIN=$(realpath "$2"); W=${3:-/tmp/same-behaviour}
mkdir -p "$W"
here=$(cd "$(dirname "$0")/.." && pwd)

# A tiny pushing config: curriculum 2 -> 5 with a yardstick evaluation.
cat > "$W/push-tiny.yaml" <<'YAML'
ppo:
  num_envs: 8
  num_steps: 50
  num_minibatches: 4
  update_epochs: 2
train:
  eval_every_steps: 800
  eval_episodes: 4
  checkpoint_every_updates: 2
curriculum:
  enabled: true
  stages: [2, 5]
  rule: fixed
  stage_fractions: [1, 1]
YAML
# The gone rollout choices (under ppo:, their oldest place), overlap on: ignored with a note.
cat > "$W/reach-overlap-old.yaml" <<'YAML'
ppo:
  num_envs: 8
  num_steps: 50
  num_minibatches: 4
  update_epochs: 2
  overlap: true
YAML

run_all() { # BIN DIR
  local bin=$1 d=$2
  rm -rf "$d"; mkdir -p "$d/bin"; cp "$bin" "$d/bin/complexity-curriculum"
  local cc="$d/bin/complexity-curriculum"
  cd "$d" || exit 1
  log() { local name=$1; shift; "$cc" "$@" > "out/$name.stdout" 2> "out/$name.stderr"; echo $? > "out/$name.rc"; }
  mkdir -p out
  log help --help
  for c in mjcf train eval layout compare sweep export render reachable plot bench-env bench-train fidelity; do
    log "help-$c" "$c" --help; log "h-$c" "$c" -h
  done
  for c in plan run local slurm status; do log "help-sweep-$c" sweep "$c" --help; done
  log bad-task train --task foo
  log bad-integrator fidelity --task planar_reach --segments 2 --integrator bogus
  log bad-segments train --task planar_reach --segments 99
  log bad-steps train --task planar_reach --steps 0
  log no-task train
  log layout-reach layout --task planar_reach
  log layout-push layout --task block_push
  log mjcf mjcf --out mjcf
  log train-reach train --task planar_reach --steps 40000 --seed 3 --out reach
  log train-reach5 train --task planar_reach --steps 40000 --seed 3 --segments 5 --out reach5
  log train-sync train --task planar_reach --steps 20000 --seed 4 --threads 1 --out sync
  log train-overlap train --task planar_reach --steps 4000 --seed 5 --segments 2 --config "$W/reach-overlap-old.yaml" --out overlap
  log train-push train --task block_push --steps 2400 --seed 1 --config "$W/push-tiny.yaml" --out push
  log train-half train --task planar_reach --steps 16000 --seed 6 --segments 2 --out resumed
  log train-resume train --resume resumed --steps 32000
  log eval eval --run reach --episodes 20
  log eval-n2 eval --run push --segments 2 --episodes 6 --stochastic
  log export export --run reach --segments 5 --episodes 2 --seed 1 --out base.mcap
  log export-random export --random --task block_push --episodes 1 --out random.mcap
  log render render --in base.mcap --out frames --every 25
  log plot plot --run reach
  log fidelity fidelity --task planar_reach --segments 2
  log reachable reachable --segments 2 --grid 3 --targets 200
  log sweep-plan sweep plan --task planar_reach --arms curriculum,constant,gap --seeds 1 --steps 1000 --grid ppo.learning_rate=1e-3,3e-4 --out sweep
  log sweep-status sweep status sweep
  log compare compare --task planar_reach --seeds 2 --steps 30000 --arms constant,fixed --out cmp
  log compare-from compare --from cmp
  cd - > /dev/null
}

if [ ! -f "$W/base/.done" ]; then run_all "$BASE_BIN" "$W/base" && touch "$W/base/.done"; fi
run_all "$NEW_BIN" "$W/new"
# The new binary on what the baseline wrote: compare --from and a resume.
rm -rf "$W/cross"; mkdir -p "$W/cross/out"
cp -r "$W/base/cmp" "$W/cross/cmp"; cp -r "$W/base/reach" "$W/cross/reach"
( cd "$W/cross" && "$W/new/bin/complexity-curriculum" compare --from cmp > out/compare-from.stdout 2> out/compare-from.stderr; echo $? > out/compare-from.rc
  "$W/new/bin/complexity-curriculum" train --resume reach --steps 48000 > out/resume.stdout 2> out/resume.stderr; echo $? > out/resume.rc )
rm -rf "$W/cross-base"; mkdir -p "$W/cross-base/out"; cp -r "$W/base/reach" "$W/cross-base/reach"
( cd "$W/cross-base" && "$W/base/bin/complexity-curriculum" train --resume reach --steps 48000 > out/resume.stdout 2> out/resume.stderr; echo $? > out/resume.rc )

python3 "$here/scripts/same_behaviour_compare.py" "$W"
