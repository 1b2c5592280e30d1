"""Parity with the TorchRL multi-agent PPO tutorial: VMAS ``navigation``, 3 agents.

Two trainings run one after the other in this process, on the same machine, with the same
seed (``torch.manual_seed`` and the VMAS seed) and the tutorial's hyperparameters
(iterations of 6,000 frames from 60 environments of 100 steps, 30 epochs of minibatches
of 400, lr 3e-4, clip 0.2, gamma 0.99, GAE lambda 0.9, entropy 1e-4, shared 2x256 Tanh
networks, a centralised critic):

* **reference**: a self-contained re-implementation of the tutorial "Multi-Agent
  Reinforcement Learning (PPO) with TorchRL" (``ClipPPOLoss`` + GAE, ``Collector``,
  ``ReplayBuffer``), written against torchrl 0.14;
* **helpers**: ``mingle.train(mingle.config(["+experiment=tutorial", ...]))``.

The metric is the tutorial's: the mean of ``("next", "agents", "episode_reward")`` at the
done steps of each batch. The table gives each run's final and best value, its wall time
(environment and model construction included; for the helpers also their run folder,
checkpoints and plot), its frames per second and the time of its training loop alone;
then the difference and a parity verdict (on the means when there are several seeds).

    PYTHONPATH=. python benchmarks/parity_navigation.py --plot /tmp/parity.png
    PYTHONPATH=. python benchmarks/parity_navigation.py --seeds 3 --iters 5
"""

from __future__ import annotations

import argparse
import time
from functools import partial

import torch
from tensordict.nn import NormalParamExtractor, TensorDictModule
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer, SamplerWithoutReplacement
from torchrl.envs import RewardSum, TransformedEnv
from torchrl.envs.libs.vmas import VmasEnv
from torchrl.modules import MultiAgentMLP, ProbabilisticActor, TanhNormal
from torchrl.objectives import ClipPPOLoss, ValueEstimators

from mingle.judging import command_line, results_folder, write_results
from mingle.judging.parity import Run, helpers, plot, report

# The tutorial's hyperparameters.
FRAMES_PER_BATCH, NUM_EPOCHS, MINIBATCH_SIZE, LR, MAX_GRAD_NORM = 6_000, 30, 400, 3e-4, 1.0
CLIP_EPSILON, GAMMA, LMBDA, ENTROPY_COEFF = 0.2, 0.99, 0.9, 1e-4
MAX_STEPS, N_AGENTS = 100, 3
NUM_ENVS = FRAMES_PER_BATCH // MAX_STEPS  # 60


def reference(seed: int, iters: int, device: str) -> Run:
    """The tutorial's MAPPO training loop, step for step."""
    start = time.perf_counter()
    torch.manual_seed(seed)
    env = VmasEnv(
        scenario="navigation",
        num_envs=NUM_ENVS,
        continuous_actions=True,
        max_steps=MAX_STEPS,
        device=device,
        seed=seed,
        n_agents=N_AGENTS,
    )
    env = TransformedEnv(env, RewardSum(in_keys=[env.reward_key], out_keys=[("agents", "episode_reward")]))
    obs_dim = env.observation_spec["agents", "observation"].shape[-1]
    action_spec = env.full_action_spec_unbatched[env.action_key]

    def mlp(n_out: int, centralised: bool) -> MultiAgentMLP:
        return MultiAgentMLP(
            n_agent_inputs=obs_dim,
            n_agent_outputs=n_out,
            n_agents=env.n_agents,
            centralized=centralised,
            share_params=True,
            device=device,
            depth=2,
            num_cells=256,
            activation_class=torch.nn.Tanh,
        )

    # Decentralised actor: a TanhNormal over each agent's 2-D force, from its own observation.
    policy = ProbabilisticActor(
        module=TensorDictModule(
            torch.nn.Sequential(mlp(2 * action_spec.shape[-1], centralised=False), NormalParamExtractor()),
            in_keys=[("agents", "observation")],
            out_keys=[("agents", "loc"), ("agents", "scale")],
        ),
        spec=env.full_action_spec_unbatched,
        in_keys=[("agents", "loc"), ("agents", "scale")],
        out_keys=[env.action_key],
        distribution_class=TanhNormal,
        distribution_kwargs={"low": action_spec.space.low, "high": action_spec.space.high},
        return_log_prob=True,
        log_prob_key=("agents", "sample_log_prob"),
    )
    # Centralised critic (MAPPO): every agent's value from all observations.
    critic = TensorDictModule(
        mlp(1, centralised=True), in_keys=[("agents", "observation")], out_keys=[("agents", "state_value")]
    )

    collector = Collector(
        env,
        policy,
        device=device,
        storing_device=device,
        frames_per_batch=FRAMES_PER_BATCH,
        total_frames=FRAMES_PER_BATCH * iters,
    )
    buffer = ReplayBuffer(
        storage=LazyTensorStorage(FRAMES_PER_BATCH, device=device),
        sampler=SamplerWithoutReplacement(),
        batch_size=MINIBATCH_SIZE,
    )
    loss_module = ClipPPOLoss(
        actor_network=policy,
        critic_network=critic,
        clip_epsilon=CLIP_EPSILON,
        entropy_coeff=ENTROPY_COEFF,
        normalize_advantage=False,  # standardising would mix the agent dimension in
    )
    loss_module.set_keys(
        reward=env.reward_key,
        action=env.action_key,
        sample_log_prob=("agents", "sample_log_prob"),
        value=("agents", "state_value"),
        done=("agents", "done"),
        terminated=("agents", "terminated"),
    )
    loss_module.make_value_estimator(ValueEstimators.GAE, gamma=GAMMA, lmbda=LMBDA)
    gae = loss_module.value_estimator
    optim = torch.optim.Adam(loss_module.parameters(), LR)

    rewards: list[float] = []
    frames = 0
    loop_start = time.perf_counter()
    for batch in collector:
        # The value estimator wants per-agent done flags, shaped like the reward.
        shape = batch.get_item_shape(("next", env.reward_key))
        for key in ("done", "terminated"):
            batch.set(("next", "agents", key), batch.get(("next", key)).unsqueeze(-1).expand(shape))
        with torch.no_grad():
            gae(batch, params=loss_module.critic_network_params, target_params=loss_module.target_critic_network_params)
        buffer.extend(batch.reshape(-1))
        for _ in range(NUM_EPOCHS):
            for _ in range(FRAMES_PER_BATCH // MINIBATCH_SIZE):
                parts = loss_module(buffer.sample())
                loss = parts["loss_objective"] + parts["loss_critic"] + parts["loss_entropy"]
                loss.backward()
                torch.nn.utils.clip_grad_norm_(loss_module.parameters(), MAX_GRAD_NORM)
                optim.step()
                optim.zero_grad()
        collector.update_policy_weights_()
        done = batch.get(("next", "agents", "done"))
        rewards.append(batch.get(("next", "agents", "episode_reward"))[done].mean().item())
        frames += batch.numel()
    loop_seconds = time.perf_counter() - loop_start
    collector.shutdown()
    return Run("reference", seed, rewards, frames, time.perf_counter() - start, loop_seconds)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0, help="the seed of a single-seed comparison")
    parser.add_argument("--seeds", type=int, default=1, help="N > 1: repeat over seeds 0..N-1")
    parser.add_argument("--iters", type=int, default=10, help="training iterations of 6,000 frames")
    parser.add_argument("--threads", type=int, default=2, help="torch threads (1 on a busy machine)")
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--plot", default=None, metavar="PATH", help="write both reward curves to this PNG")
    parser.add_argument("--out", default=str(results_folder() / "parity_navigation.json"))
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    seeds = list(range(args.seeds)) if args.seeds > 1 else [args.seed]
    print(f"VMAS navigation, {N_AGENTS} agents, {args.iters} x {FRAMES_PER_BATCH} frames, seeds {seeds}, {args.device}")
    runs: list[Run] = []
    for seed in seeds:
        for train in (reference, partial(helpers, frames_per_batch=FRAMES_PER_BATCH)):
            runs.append(run := train(seed, args.iters, args.device))
            curve = " ".join(f"{x:.2f}" for x in run.rewards)
            print(f"  {run.name:<9} seed {seed}: {run.seconds:6.1f} s, reward per iteration: {curve}", flush=True)
    settings = {k: v for k, v in vars(args).items() if k not in ("out", "plot")}
    record = report(runs, settings, command_line("benchmarks/parity_navigation.py"))
    if args.plot:
        plot(runs, args.plot)
        print(f"reward curves: {args.plot}")
    print(f"wrote {write_results(args.out, record)}")


if __name__ == "__main__":
    main()
