"""Builders, a short training run and its artefacts, checkpoints, evaluation, config errors."""

import csv
import math

import pytest
import torch
from omegaconf import OmegaConf
from torchrl.envs.utils import ExplorationType, set_exploration_type

import mingle
from mingle.__main__ import main
from mingle.training import checkpoints, make_training_env
from mingle.training.evaluation import without_state

SMALL = [
    "env.layout=open",
    "env.n_agents=2",
    "env.num_envs=8",
    "env.max_steps=40",
    "train.frames_per_batch=320",
    "train.minibatch_size=160",
    "train.epochs=2",
    "algo.num_cells=32",
]


def small(*extra):
    return mingle.config([*SMALL, *extra])


@pytest.mark.parametrize("algo", ["mappo", "ippo"])
@pytest.mark.parametrize("critic_input", ["state", "observations"])
@pytest.mark.parametrize("share", [True, False])
def test_builders_shapes_and_keys(algo, critic_input, share):
    cfg = small(
        f"algo={algo}", f"algo.critic_input={critic_input}", f"algo.share_actor={share}", f"algo.share_critic={share}"
    )
    env = make_training_env(cfg, num_envs=3)
    actor, critic = mingle.make_actor(env, cfg.algo), mingle.make_critic(env, cfg.algo)
    assert actor.in_keys == [("agents", "observation")]
    expected = [("agents", "observation")]
    if algo == "mappo" and critic_input == "state":
        expected.append("state")
    assert critic.in_keys == expected
    td = actor(env.reset())
    assert td["agents", "action"].shape == (3, 2, 2)
    assert (td["agents", "action"].abs() <= torch.tensor([0.22, 2.84])).all()
    assert critic(td)["agents", "state_value"].shape == (3, 2, 1)
    n_params = sum(p.numel() for p in actor.parameters())
    shared = sum(p.numel() for p in mingle.make_actor(env, small("algo.share_actor=true").algo).parameters())
    assert n_params == (shared if share else 2 * shared)


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs")
    cfg = small("env.n_agents=1", "train.frames=3200", f"log.dir={out}", "log.name=t", "log.progress=false")
    return mingle.train(cfg)


def test_training_writes_every_artefact_and_improves(trained):
    files = {p.relative_to(trained.run_dir).as_posix() for p in trained.run_dir.rglob("*") if p.is_file()}
    for name in ("config.yaml", "progress.csv", "learning_curves.png", "final.gif", "checkpoints/final.pt"):
        assert name in files
    assert any(name.startswith("tensorboard/") for name in files)
    assert trained.checkpoint.is_file()
    assert len(trained.history) == 10
    for key in ("frames", "seconds", "mean_episode_reward", "success_rate", "collisions_agent_wall", "idle_agents"):
        assert key in trained.history[0]
    assert trained.history[-1]["frames"] == 3200
    lines = (trained.run_dir / "progress.csv").read_text().splitlines()
    assert len(lines) == 11
    first = sum(h["mean_episode_reward"] for h in trained.history[:3]) / 3
    last = sum(h["mean_episode_reward"] for h in trained.history[-3:]) / 3
    assert last > first + 0.5  # a single robot learns to approach its goal


def test_same_seed_same_training(tmp_path, trained):
    cfg = small("env.n_agents=1", "train.frames=640", f"log.dir={tmp_path}", "log.progress=false", "log.gif=false")
    a = mingle.train(cfg).history
    cfg.log.name = "again"
    b = mingle.train(cfg).history
    assert [h["mean_episode_reward"] for h in a] == [h["mean_episode_reward"] for h in b]


def test_checkpoint_round_trip_gives_identical_actions(trained):
    env = make_training_env(OmegaConf.create(OmegaConf.load(trained.run_dir / "config.yaml")), num_envs=4)
    loaded = mingle.load_policy(trained.checkpoint, env=env)
    td = env.reset()
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        a = trained.policy(td.clone())["agents", "action"]
        b = loaded(td.clone())["agents", "action"]
    assert torch.equal(a, b)
    with torch.no_grad():  # no exploration type set: a loaded policy is deterministic by default
        assert torch.equal(loaded(td.clone())["agents", "action"], b)


def test_training_can_start_from_a_checkpoint(trained, tmp_path):
    cfg = small(
        "env.n_agents=1", "train.frames=320", f"train.init={trained.checkpoint}", f"log.dir={tmp_path}", "log.gif=false"
    )
    cfg.log.progress = False
    cfg.train.lr = 1e-12  # next to no update: the first batch must behave like the trained policy
    again = mingle.train(cfg)
    assert again.history[0]["mean_episode_reward"] > trained.history[0]["mean_episode_reward"] + 0.5
    cfg.train.init = str(tmp_path / "missing.pt")
    with pytest.raises(ValueError, match="no checkpoint file"):
        mingle.train(cfg)


def test_a_chain_of_runs_keeps_every_learning_curve(trained, tmp_path):
    cfg = small("env.n_agents=1", "train.frames=320", f"train.init={trained.checkpoint}", f"log.dir={tmp_path}")
    cfg.log.progress = cfg.log.gif = False
    cfg.log.name = "second"
    second = mingle.train(cfg)
    cfg.train.init, cfg.log.name = str(second.checkpoint), "third"
    third = mingle.load_checkpoint(mingle.train(cfg).checkpoint)
    first = mingle.load_checkpoint(trained.checkpoint)
    assert [run["name"] for run in third["lineage"]] == [first["config"]["log"]["name"], "second"]
    assert [run["frames"] for run in third["lineage"]] == [3200, 320]

    def curve(history):  # (nan-free columns: nan != nan)
        return [(row["frames"], row["mean_episode_reward"]) for row in history]

    assert curve(third["lineage"][0]["history"]) == curve(first["history"])
    assert curve(third["lineage"][1]["history"]) == curve(second.history)
    assert third["frames_total"] == 3200 + 320 + 320
    assert "lineage" not in first  # a run from scratch continues nothing


def test_loading_into_a_world_of_another_observation_size_fails(trained):
    env = mingle.make_env(layout="open", n_agents=1, num_envs=2, n_rays=12)
    with pytest.raises(ValueError, match="expects observations of size 36 but this env gives 24"):
        mingle.load_policy(trained.checkpoint, env=env)
    with pytest.raises(ValueError, match="no checkpoint file"):
        mingle.load_policy("no-such-team")


def test_shipped_checkpoints_load_by_name(trained, monkeypatch, tmp_path):
    (tmp_path / "open-1.pt").write_bytes(trained.checkpoint.read_bytes())
    monkeypatch.setattr(checkpoints, "_pretrained_dir", lambda: tmp_path)
    listed = mingle.list_pretrained()
    assert listed == {"open-1": {"layout": "open", "n_agents": 1, "max_steps": 40, **_options()}}
    env = mingle.make_env(num_envs=2, **listed["open-1"])
    assert mingle.load_policy("open-1", env=env)(env.reset())["agents", "action"].shape == (2, 1, 2)


def _options():
    return {
        "robot": "burger",
        "n_rays": 24,
        "lidar_noise_std": 0.0,
        "lidar_dropout": 0.0,
        "safety_filter": True,
        "team_reward": False,
        "reward": {},
        "gamma": 0.99,  # the learner's discount, for the potential-based progress term
    }


class StandStill(torch.nn.Module):
    def forward(self, td):
        td["agents", "action"] = torch.zeros(*td["agents", "observation"].shape[:-1], 2)
        return td


def test_evaluation_of_a_scripted_policy_matches_a_hand_count():
    env = mingle.make_env(layout="open", n_agents=1, num_envs=2, max_steps=50)
    out = mingle.evaluate(StandStill(), env, n_episodes=5, seed=3)
    assert out["episodes"] == 5
    assert out["success_rate"] == 0.0 and out["arrival_rate"] == 0.0
    # the time penalty, nothing else: standing still, progress (gamma d - d') and the distance
    # cost (-(1 - gamma) d) cancel
    assert out["mean_return"] == pytest.approx(-0.01 * 50, abs=1e-4)
    assert out["idle_agents"] == 1.0 and out["deadlock_rate"] == 1.0
    assert out["collision_free_rate"] == 1.0 and out["collisions_agent_agent"] == 0.0


def test_the_actor_never_reads_the_global_state(trained):
    env = make_training_env(OmegaConf.load(trained.run_dir / "config.yaml"), num_envs=3)
    td = env.reset()
    assert "state" not in without_state(env).reset().keys()
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        a = trained.policy(td.clone())["agents", "action"]
        scrambled = td.clone()
        scrambled["state"] = torch.randn_like(td["state"]) * 100
        b = trained.policy(scrambled)["agents", "action"]
        c = trained.policy(td.clone().exclude("state"))["agents", "action"]
    assert torch.equal(a, b) and torch.equal(a, c)
    assert mingle.evaluate(trained.policy, env, n_episodes=3)["episodes"] == 3


def test_command_line_evaluate(trained, tmp_path, capsys):
    gif = tmp_path / "e.gif"
    main(["evaluate", str(trained.checkpoint), "env.n_agents=1", "--episodes", "2", "--gif", str(gif)])
    printed = capsys.readouterr().out
    assert "success_rate" in printed and "collision_free_rate" in printed
    assert gif.is_file()


def test_any_vmas_scenario_trains(tmp_path):
    cfg = mingle.config(
        [
            "env=vmas",
            "env.scenario=navigation",
            "env.num_envs=4",
            "env.max_steps=20",
            "algo.critic_input=observations",
            "algo.num_cells=16",
            "train.frames=160",
            "train.frames_per_batch=80",
            "train.minibatch_size=40",
            f"log.dir={tmp_path}",
            "log.progress=false",
        ]
    )
    result = mingle.train(cfg)
    assert len(result.history) == 2 and "mean_episode_reward" in result.history[-1]
    assert mingle.load_checkpoint(result.checkpoint)["env_kwargs"] == {"scenario": "navigation"}


def test_config_composes_groups_and_overrides():
    cfg = mingle.config(["env.layout=intersection", "algo=ippo", "seed=3"])
    assert (cfg.env.layout, cfg.algo.name, cfg.algo.critic, cfg.seed) == ("intersection", "ippo", "local", 3)
    tutorial = mingle.config(["+experiment=tutorial"])
    assert tutorial.env.scenario == "navigation" and tutorial.train.frames == 60_000
    assert tutorial.algo.critic_input == "observations"


@pytest.mark.parametrize(
    "override, message",
    [
        ("train.frames=0", "train.frames must be a positive integer"),
        ("train.minibatch_size=100000", "train.minibatch_size"),
        ("train.frames_per_batch=24040", "must be a multiple of env.num_envs"),
        ("train.gamma=1.5", r"train.gamma must be in \(0.0, 1.0\]"),
        ("algo.critic=shared", "algo.critic must be"),
        ("algo.critic_input=pixels", "algo.critic_input must be"),
        ("env=vmas", "reads the Mingle world's global 'state'"),
        ("device=gpu0", "device must be a torch device"),
        ("train.critic_loss=huber", "train.critic_loss must be"),
        ("train.lr_final=-0.1", r"train.lr_final must be in \[0.0, 1.0\]"),
        ("train.entropy_final=2", r"train.entropy_final must be in \[0.0, 1.0\]"),
        ("algo=dqn", "Could not find 'algo/dqn' Available options in 'algo': ippo mappo"),
        ("env.nope=1", r"Could not override 'env.nope'. To append to your config use \+env.nope=1"),
    ],
)
def test_bad_configuration_is_named(override, message):
    with pytest.raises(ValueError, match=message):
        mingle.config([override])


def test_penalty_warmup_ramps_the_contact_weights():
    from mingle.training.ppo import penalty_scale

    cfg = small("train.frames=1000", "train.penalty_warmup=0.5", "train.penalty_start=0.2")
    assert [penalty_scale(f, cfg.train) for f in (0, 250, 500, 900)] == pytest.approx([0.2, 0.6, 1.0, 1.0])
    assert penalty_scale(0, small().train) == 1.0  # no warm-up by default


def test_price_from_holds_the_filter_prices_off_until_late():
    from mingle.training.callbacks import price_scale

    cfg = small("train.frames=1000", "train.price_from=0.6")
    assert [price_scale(f, cfg.train) for f in (0, 599, 600, 900)] == [0.0, 0.0, 1.0, 1.0]
    cfg = small("train.frames=1000", "train.price_from=0.6", "train.penalty_warmup=0.8", "train.penalty_start=0.2")
    assert price_scale(700, cfg.train) == pytest.approx(0.2 + 0.8 * 0.7 / 0.8)  # then as the warm-up says
    assert price_scale(0, small().train) == 1.0  # from the start by default


def test_the_warmup_callback_switches_the_prices_on_at_price_from():
    from types import SimpleNamespace

    from mingle.training.callbacks import PenaltyWarmup

    cfg = small("train.frames=1000", "train.price_from=0.5")
    _, scenario = mingle.make_world(
        layout="open", n_agents=2, num_envs=2, reward={"crowd_cut": 2.0, "collision_agent": 1.0}
    )
    view = SimpleNamespace(train=cfg.train, scenario=scenario, frames=400)
    warmup, row = PenaltyWarmup(), {}
    warmup.on_update_end(view, None, row)
    assert (scenario.weights["crowd_cut"], scenario.weights["collision_agent"]) == (0.0, 1.0)
    view.frames = 500
    warmup.on_update_end(view, None, row)
    assert (scenario.weights["crowd_cut"], scenario.weights["collision_agent"]) == (2.0, 1.0)


def test_learning_rate_falls_linearly_to_lr_final():
    from mingle.training.ppo import learning_rate

    cfg = small("train.frames=1000", "train.lr=0.004", "train.lr_final=0.001")
    assert [learning_rate(f, cfg.train) for f in (0, 500, 1000, 1200)] == pytest.approx([0.004, 0.0025, 0.001, 0.001])
    assert learning_rate(700, small("train.lr=0.002").train) == 0.002  # constant by default


def test_training_logs_the_annealed_step_size(tmp_path):
    cfg = small(f"log.dir={tmp_path}", "log.name=lr", "train.frames=1280", "train.lr=0.002", "train.lr_final=0.0")
    cfg.log.progress = cfg.log.gif = False
    result = mingle.train(cfg)
    per_batch = cfg.train.frames_per_batch / cfg.train.frames
    expected = [0.002 * (1 - k * per_batch) for k in range(len(result.history))]
    assert [row["lr"] for row in result.history] == pytest.approx(expected)


def test_the_entropy_bonus_falls_linearly_to_entropy_final(tmp_path):
    from mingle.training.callbacks import entropy_coeff

    cfg = small("train.frames=1000", "train.entropy_coeff=0.01", "train.entropy_final=0.0")
    assert [entropy_coeff(f, cfg.train) for f in (0, 500, 1000, 1200)] == pytest.approx([0.01, 0.005, 0.0, 0.0])
    cfg = small(f"log.dir={tmp_path}", "log.name=ent", "train.frames=1280", "train.entropy_coeff=0.01")
    cfg.train.entropy_final, cfg.log.progress, cfg.log.gif = 0.0, False, False
    result = mingle.train(cfg)
    per_batch = cfg.train.frames_per_batch / cfg.train.frames
    expected = [0.01 * (1 - k * per_batch) for k in range(len(result.history))]
    assert [row["entropy_coeff"] for row in result.history] == pytest.approx(expected)
    # the loss used it: its entropy term is the weight times the policy's entropy
    for row in result.history:
        assert row["loss_entropy"] == pytest.approx(-row["entropy_coeff"] * row["entropy"], rel=1e-4, abs=1e-9)


def test_without_entropy_final_the_bonus_stays_and_is_not_logged(tmp_path):
    cfg = small(f"log.dir={tmp_path}", "log.name=const", "train.frames=640", "train.entropy_coeff=0.01")
    cfg.log.progress, cfg.log.gif = False, False
    result = mingle.train(cfg)
    assert all("entropy_coeff" not in row for row in result.history)
    for row in result.history:
        assert row["loss_entropy"] == pytest.approx(-0.01 * row["entropy"], rel=1e-4)


def test_wandb_without_the_package_is_explained(tmp_path):
    try:
        import wandb  # noqa: F401
    except ImportError:
        cfg = small("log.wandb=true", f"log.dir={tmp_path}", "train.frames=320", "log.progress=false")
        with pytest.raises(ValueError, match="pip install wandb"):
            mingle.train(cfg)
    else:
        pytest.skip("wandb is installed")


def test_the_shipped_doors_team_loads_and_acts_locally():
    listed = mingle.list_pretrained()
    assert "doors-4" in listed
    kwargs = listed["doors-4"]
    assert kwargs["layout"] == "doors" and kwargs["n_agents"] == 4
    env = without_state(mingle.make_env(num_envs=3, seed=5, **kwargs))
    team = mingle.load_policy("doors-4", env=env)
    td = team(env.reset())
    action = td["agents", "action"]
    assert action.shape == (3, 4, 2) and (action.abs() <= torch.tensor([0.22, 2.84]) + 1e-6).all()


def test_evaluation_accepts_an_env_whose_state_is_already_removed():
    from torchrl.envs import ExcludeTransform, TransformedEnv

    env = mingle.make_env(layout="open", n_agents=1, num_envs=2, max_steps=20)
    stripped = TransformedEnv(env, ExcludeTransform("state"))
    a = mingle.evaluate(StandStill(), env, n_episodes=2, seed=5)
    b = mingle.evaluate(StandStill(), stripped, n_episodes=2, seed=5)
    assert a.keys() == b.keys()
    assert all(a[k] == b[k] or (math.isnan(a[k]) and math.isnan(b[k])) for k in a)


def test_progress_logs_ppo_diagnostics(trained):
    rows = list(csv.DictReader((trained.run_dir / "progress.csv").open()))
    for key in ("kl_approx", "clip_fraction", "explained_variance", "grad_norm", "entropy"):
        values = [float(r[key]) for r in rows]
        assert all(math.isfinite(v) for v in values), key
    assert all(0.0 <= float(r["clip_fraction"]) <= 1.0 for r in rows)
    assert all(float(r["grad_norm"]) > 0.0 for r in rows)


QUICK = ["train.frames=640", "log.gif=false", "log.progress=false", "log.tensorboard=false"]


def test_same_seed_one_thread_gives_an_identical_progress_csv(tmp_path):
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        runs = [mingle.train(small(*QUICK, f"log.dir={tmp_path}", f"log.name=run{k}", "seed=5")) for k in range(2)]
    finally:
        torch.set_num_threads(threads)
    timing = {"seconds", "collect_fps", "train_fps"}
    a, b = (
        [{k: v for k, v in r.items() if k not in timing} for r in csv.DictReader((x.run_dir / "progress.csv").open())]
        for x in runs
    )
    assert a == b and len(a) >= 2


def test_the_command_line_names_the_choices_of_an_unknown_group_option(capsys):
    from mingle.__main__ import main

    with pytest.raises(SystemExit) as exit_info:
        main(["train", "algo=dqn"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "Available options in 'algo': ippo mappo" in err and "Traceback" not in err


def test_log_eval_episodes_judges_the_final_policy_on_unseen_episodes(tmp_path):
    import json

    cfg = small("train.frames=320", "log.eval_episodes=6", f"log.dir={tmp_path}", "log.name=judged", "log.gif=false")
    cfg.log.tensorboard = cfg.log.progress = False
    result = mingle.train(cfg)
    stored = json.loads((result.run_dir / "evaluation.json").read_text())
    env = mingle.make_env(num_envs=6, seed=10_000, **mingle.load_checkpoint(result.checkpoint)["env_kwargs"])
    policy = mingle.load_policy(result.checkpoint, env=env)
    for name, deterministic in (("mode", True), ("sampled", False)):
        expected = mingle.evaluate(policy, env, 6, seed=10_000, deterministic=deterministic)
        assert stored[name]["episodes"] == 6
        assert stored[name]["success_rate"] == pytest.approx(expected["success_rate"])
        assert stored[name]["mean_return"] == pytest.approx(expected["mean_return"])
    with pytest.raises(ValueError, match="log.eval_episodes must be an integer >= 0"):
        small("log.eval_episodes=-1")


@pytest.mark.parametrize("override", ["train.critic_coeff=0.0", "train.entropy_coeff=0.0"])
def test_a_loss_term_switched_off_trains_without_it(override, tmp_path):
    cfg = small("train.frames=320", override, f"log.dir={tmp_path}", "log.gif=false")
    cfg.log.tensorboard = cfg.log.progress = False
    row = mingle.train(cfg).history[-1]
    assert math.isfinite(row["loss_objective"]) and math.isfinite(row["grad_norm"])
