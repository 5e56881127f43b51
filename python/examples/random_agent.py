"""A random agent in skidpad's Gymnasium environment: the baseline every learned policy must beat.

    python examples/random_agent.py [--episodes N] [--seed S]

prints each episode's return, its length and why it ended.
"""

from __future__ import annotations

import argparse

import gymnasium as gym

import skidpad  # noqa: F401 - registers skidpad/Tracking-v0 and skidpad/Regulation-v0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--env", default="skidpad/Tracking-v0")
    args = parser.parse_args()
    env = gym.make(args.env)
    env.action_space.seed(args.seed)
    for episode in range(args.episodes):
        obs, info = env.reset(seed=args.seed + episode)
        total, steps = 0.0, 0
        while True:
            obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
            total += reward
            steps += 1
            if terminated or truncated:
                break
        why = "left the error limit" if terminated else "reached the duration"
        print(f"episode {episode}: return {total:.4f} over {steps} steps ({why})")
    env.close()


if __name__ == "__main__":
    main()
