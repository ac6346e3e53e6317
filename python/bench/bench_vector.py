"""Steps/s of the vector env from Python beside the Rust ``bench-env`` figure,
measured in the same run (issue 17's target: >= 70 % of Rust's).

Both step the same envs (task, N, number of envs, threads) with random
actions in [-1, 1] drawn beforehand (Rust: 64 batches from its RNG; Python: 64
batches from numpy), so both measure the env and its API, not the action
draw. Rust and Python rounds alternate, to share the machine's drift; the
medians are printed with their ratio and one JSON line.

    python python/bench/bench_vector.py [--cli PATH] [--task planar_reach]
        [--segments 5] [--envs 32] [--threads 1] [--steps 50000] [--rounds 3]

The CLI is ``target/release/complexity-curriculum`` unless given.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import statistics
import subprocess
import time

import numpy as np

import complexity_curriculum as cc

REPO = pathlib.Path(__file__).resolve().parents[2]


def rust_rate(cli: str, a: argparse.Namespace) -> float:
    """One round of ``bench-env`` (it warms up first), env steps/s."""
    out = subprocess.run(
        [
            cli, "bench-env", "--task", a.task, "--segments", str(a.segments),
            "--steps", str(a.steps), "--threads", str(a.threads),
            "--envs", str(a.envs), "--rounds", "1",
        ],
        check=True, capture_output=True, text=True,
    ).stdout
    return float(json.loads(out.strip().splitlines()[-1])["env_steps_per_s"])


def python_rate(envs: cc.SoftArmVectorEnv, pool: np.ndarray, steps: int) -> float:
    """Env steps/s of ``steps`` env steps (over all envs) through the
    Gymnasium API: step, and the arrays it returns."""
    iters = -(-steps // envs.num_envs)
    start = time.perf_counter()
    for i in range(iters):
        envs.step(pool[i % len(pool)])
    return iters * envs.num_envs / (time.perf_counter() - start)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--cli", default=str(REPO / "target" / "release" / "complexity-curriculum"))
    p.add_argument("--task", default="planar_reach", choices=["planar_reach", "block_push"])
    p.add_argument("--segments", type=int, default=5)
    p.add_argument("--envs", type=int, default=32)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--steps", type=int, default=50_000)
    p.add_argument("--rounds", type=int, default=3)
    a = p.parse_args()

    envs = cc.SoftArmVectorEnv(
        a.task, num_envs=a.envs, segments=a.segments, threads=a.threads
    )
    envs.reset(seed=0)
    rng = np.random.default_rng(1)
    pool = rng.uniform(-1, 1, (64, a.envs, 4)).astype(np.float32)
    python_rate(envs, pool, a.envs * 10)  # warm up, as bench-env does
    rust, python = [], []
    for _ in range(a.rounds):
        rust.append(rust_rate(a.cli, a))
        python.append(python_rate(envs, pool, a.steps))
    r, q = statistics.median(rust), statistics.median(python)
    print(
        f"{a.task} N={a.segments}, {a.envs} envs on {a.threads} thread(s), "
        f"{a.steps} env steps per round, median of {a.rounds}:"
    )
    print(f"  Rust bench-env   {r:>10.0f} env steps/s   rounds {[round(x) for x in rust]}")
    print(f"  Python vector    {q:>10.0f} env steps/s   rounds {[round(x) for x in python]}")
    print(f"  Python / Rust    {100 * q / r:>9.1f} %")
    print(json.dumps({
        "task": a.task, "segments": a.segments, "envs": a.envs, "threads": a.threads,
        "steps_per_round": a.steps, "rounds": a.rounds,
        "rust_env_steps_per_s": r, "python_env_steps_per_s": q, "ratio": q / r,
    }))


if __name__ == "__main__":
    main()
