"""Stable-Baselines3's PPO on one robot of the classic Fungus World (``Classic-v0``).

Run it:  pip install -e ".[rl]" stable-baselines3 && python examples/sb3_classic.py

The adapter is a plain Gymnasium env, so SB3 trains on it as it is: no wrapper of ours.
The default budget is a brief one, enough to see the loop run; ``--steps 200000`` gives
the policy time to learn to forage. After training it plays a few evaluation episodes
greedily, beside a random policy on the same seeds, and prints each one's mean return
and life (cycles survived).
"""

from __future__ import annotations

import argparse

import gymnasium
import numpy as np
import torch
from stable_baselines3 import PPO

import fungus_world.envs  # noqa: F401  (registers fungus_world/Classic-v0)

ENV_ID = "fungus_world/Classic-v0"


def evaluate(env: gymnasium.Env, policy, seeds: list[int]) -> tuple[float, float]:
    """Mean return and mean cycles survived of ``policy(obs) -> action`` over ``seeds``."""
    returns, lives = [], []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        total, done, cycles = 0.0, False, 0
        while not done:
            obs, reward, terminated, truncated, _ = env.step(policy(obs))
            total += float(reward)
            cycles += 1
            done = terminated or truncated
        returns.append(total)
        lives.append(cycles)
    return float(np.mean(returns)), float(np.mean(lives))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=4096, help="PPO training steps")
    parser.add_argument("--episodes", type=int, default=3, help="evaluation episodes")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(1)  # a small MLP: more threads only contend

    env = gymnasium.make(ENV_ID, config={"size": 12}, max_cycles=200)
    model = PPO(
        "MlpPolicy",
        env,
        n_steps=min(1024, args.steps),
        batch_size=64,
        policy_kwargs={"net_arch": [64, 64]},
        seed=args.seed,
        device="cpu",
        verbose=0,
    )
    model.learn(total_timesteps=args.steps)

    seeds = [1000 + i for i in range(args.episodes)]  # evaluation worlds, unseen in training
    trained = evaluate(env, lambda obs: int(model.predict(obs, deterministic=True)[0]), seeds)
    rng = np.random.default_rng(args.seed)
    random = evaluate(env, lambda obs: int(rng.integers(env.action_space.n)), seeds)
    print(f"PPO trained {model.num_timesteps} steps on {ENV_ID} (12 x 12, 200 cycles)")
    print(f"  PPO     mean return {trained[0]:8.2f}, life {trained[1]:6.1f} cycles")
    print(f"  random  mean return {random[0]:8.2f}, life {random[1]:6.1f} cycles")
    print(f"  over {args.episodes} evaluation episodes (seeds {seeds[0]}-{seeds[-1]})")


if __name__ == "__main__":
    main()
