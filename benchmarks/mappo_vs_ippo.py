"""MAPPO against IPPO where a centralised critic should matter: ``+experiment=team_corridor``.

Three robots cross ``corridor`` and share one reward, the team's mean, so each robot's
return depends on where its teammates are and where their goals lie, which no robot
observes. MAPPO's critic reads the global state (every robot's pose, speed and goal, and the
time left) with the robot's own observation; IPPO's only the latter. Everything else is
equal: networks, PPO settings, 100 environments x 300 steps per batch, the frames.

Each seed's final policy is evaluated on 500 episodes with seeds from 10,000 (sampled actions
and the mode); ``mingle/results/mappo_vs_ippo.json`` gets the per-seed values, each arm's
mean with its t-interval over seeds, and MAPPO minus IPPO with Welch's interval and the
difference that the seeds can detect (``mingle.judging.run_comparison``); the plot goes to
``benchmarks/results/mappo_vs_ippo.png``. A run takes about 4 minutes on 2 CPU cores; runs go
to ``runs/mappo_vs_ippo/<arm>/seed<s>``, and a rerun reuses the finished ones.

    python benchmarks/mappo_vs_ippo.py                      # 5 seeds x 1.2M frames per arm
    python benchmarks/mappo_vs_ippo.py --eval-only          # evaluate the finished runs again
    python benchmarks/mappo_vs_ippo.py --seeds 2 --frames 120000 --episodes 200   # a quick look
"""

from __future__ import annotations

from mingle.judging import cli

COMMON = ["+experiment=team_corridor"]
ARMS = {"mappo": ["algo=mappo", *COMMON], "ippo": ["algo=ippo", *COMMON]}

if __name__ == "__main__":
    cli(
        "mappo_vs_ippo", ARMS, compare=("mappo", "ippo"), seeds=5, frames=1_200_000, description=__doc__.splitlines()[0]
    )
