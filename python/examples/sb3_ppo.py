"""Re-measures the README's stable-baselines3 row through this package, on
the very env the Rust trainer uses: SB3's PPO with its defaults, 2 envs,
VecNormalize (observations and rewards), 1M steps, one core.

    pip install stable-baselines3        # brings torch (CPU is enough)
    python python/examples/sb3_ppo.py --seed 0 [--segments 5] [--steps 1000000]

Prints the training wall time and the deterministic policy's success on
fresh episodes (success = within 1 cm at the episode's last step, as the
Rust ``eval``), then one JSON line. Not a test: 1M steps take about a
quarter of an hour on one core. Saves the policy and the normalizer
statistics under ``--out``.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import time

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecNormalize

import complexity_curriculum  # noqa: F401  (registers the Gymnasium ids)

ENV_ID = {
    "planar_reach": "complexity_curriculum/PlanarReach-v0",
    "block_push": "complexity_curriculum/BlockPush-v0",
}


def evaluate(model: PPO, train_env: VecNormalize, env_id: str, segments: int,
             episodes: int, seed: int) -> float:
    """Success rate of the deterministic policy over ``episodes`` fresh
    episodes, with the training normalizer frozen."""
    env = make_vec_env(env_id, n_envs=1, seed=seed, env_kwargs={"segments": segments})
    env = VecNormalize(env, training=False, norm_reward=False)
    env.obs_rms = train_env.obs_rms
    obs = env.reset()
    successes = []
    while len(successes) < episodes:
        action, _ = model.predict(obs, deterministic=True)
        obs, _, dones, infos = env.step(action)
        if dones[0]:
            successes.append(bool(infos[0]["is_success"]))
    return float(np.mean(successes))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--task", default="planar_reach", choices=sorted(ENV_ID))
    p.add_argument("--segments", type=int, default=5)
    p.add_argument("--steps", type=int, default=1_000_000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--episodes", type=int, default=500, help="evaluation episodes")
    p.add_argument("--out", type=pathlib.Path, default=pathlib.Path("runs/sb3"))
    a = p.parse_args()

    torch.set_num_threads(1)  # one core: the envs step in this process too
    env_id = ENV_ID[a.task]
    # DummyVecEnv of 2 envs, each in a Monitor that keeps `is_success`
    # (SB3 then logs rollout/success_rate).
    train_env = make_vec_env(
        env_id, n_envs=2, seed=a.seed, env_kwargs={"segments": a.segments},
        monitor_kwargs={"info_keywords": ("is_success",)},
    )
    train_env = VecNormalize(train_env)
    model = PPO("MlpPolicy", train_env, seed=a.seed, device="cpu", verbose=1)
    start = time.perf_counter()
    model.learn(total_timesteps=a.steps)
    wall_s = time.perf_counter() - start

    a.out.mkdir(parents=True, exist_ok=True)
    model.save(a.out / f"ppo_{a.task}_seed{a.seed}")
    train_env.save(str(a.out / f"vecnormalize_{a.task}_seed{a.seed}.pkl"))
    success = evaluate(model, train_env, env_id, a.segments, a.episodes, seed=10_000 + a.seed)
    print(f"{a.task} N={a.segments} seed {a.seed}: {a.steps} steps in {wall_s / 60:.1f} min, "
          f"success {100 * success:.0f}% on {a.episodes} fresh episodes")
    print(json.dumps({"task": a.task, "segments": a.segments, "seed": a.seed, "steps": a.steps,
                      "wall_s": wall_s, "success": success, "episodes": a.episodes}))


if __name__ == "__main__":
    main()
