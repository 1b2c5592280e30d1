"""Chapter 4's own training loop and ``mingle.train`` give the same numbers, iteration by iteration.

The test runs the chapter's code itself: the code cells tagged ``pipeline`` in
``notebooks/04_mappo_from_parts.md``, in one namespace, in fast mode. It then trains with
``mingle.train`` configured from that namespace's settings and compares the mean episode
reward of every iteration. The same cells as a student copy (every solution cut) run on the
kit's fallbacks to the same numbers; a copy with one wrong part stops at that part's check,
naming it; and a run with the student's own GAE, normalisation and surrogate equals the
reference run (``mingle.exercises.own_parts``), a wrong one named on the chapter's batch.
"""

import math
from pathlib import Path

import jupytext
import pytest

import mingle
from mingle.exercises import own_parts

ROOT = Path(__file__).resolve().parents[1]
CHAPTER = ROOT / "notebooks" / "04_mappo_from_parts.md"
TAG = "pipeline"


def pipeline_cells() -> list[str]:
    cells = [c for c in jupytext.read(CHAPTER).cells if c.cell_type == "code" and TAG in c.metadata.get("tags", [])]
    return [c.source for c in cells]


def test_the_pipeline_cells_are_the_whole_loop():
    sources = "\n".join(pipeline_cells())
    for part in (
        "make_env(",
        "ProbabilisticActor(",
        "ClipPPOLoss(",
        "Collector(",
        "ReplayBuffer(",
        "for batch in",
        "learn(",
    ):
        assert part in sources, f"the cells tagged {TAG!r} must include {part}"
    assert "%pip" not in sources and "mingle.train(" not in sources


@pytest.fixture(scope="module")
def chapter(tmp_path_factory):
    """The namespace after running the chapter's pipeline cells in fast mode (seed 0)."""
    mp = pytest.MonkeyPatch()
    mp.setenv("MINGLE_FAST", "1")
    mp.chdir(tmp_path_factory.mktemp("ch4"))
    namespace: dict = {}
    try:
        for source in pipeline_cells():
            exec(compile(source, str(CHAPTER), "exec"), namespace)
    finally:
        mp.undo()
    return namespace


def test_the_chapters_loop_is_mingle_train(chapter, tmp_path):
    ns = chapter
    assert ns["SEED"] == 0 and ns["n_iters"] == 3
    cfg = mingle.config(
        [
            f"seed={ns['SEED']}",
            "env.layout=corridor",
            f"env.n_agents={ns['n_agents']}",
            f"env.num_envs={ns['num_envs']}",
            f"env.max_steps={ns['horizon']}",
            f"train.frames={ns['total_frames']}",
            f"train.frames_per_batch={ns['frames_per_batch']}",
            f"train.minibatch_size={ns['minibatch_size']}",
            f"train.epochs={ns['epochs']}",
            f"train.lr={ns['lr']}",
            f"train.max_grad_norm={ns['max_grad_norm']}",
            f"train.gamma={ns['gamma']}",
            f"train.lmbda={ns['lmbda']}",
            f"train.clip_epsilon={ns['clip_epsilon']}",
            f"train.entropy_coeff={ns['entropy_coeff']}",
            f"train.critic_coeff={ns['critic_coeff']}",
            f"algo.depth={ns['depth']}",
            f"algo.num_cells={ns['num_cells']}",
            "algo=mappo",
            "algo.value_norm=false",  # the chapter's loss has no PopArt; everything else is the default
            "device=cpu",
            f"log.dir={tmp_path}",
            "log.name=kit",
            "log.progress=false",
            "log.gif=false",
            "log.tensorboard=false",
        ]
    )
    kit = mingle.train(cfg).history
    ours = ns["history"]
    assert len(ours) == len(kit) == 3
    for i, (a, b) in enumerate(zip(ours, kit, strict=True)):
        assert not math.isnan(a["mean_episode_reward"])
        assert abs(a["mean_episode_reward"] - b["mean_episode_reward"]) <= 1e-5, f"iteration {i}: {a} vs {b}"
        assert abs(a["success_rate"] - b["success_rate"]) <= 1e-6
        assert a["frames"] == b["frames"]


def _run(sources: list[str], folder: Path, strict: bool = False) -> dict:
    """The namespace after ``sources`` run in one namespace in fast mode, in ``folder``."""
    mp = pytest.MonkeyPatch()
    mp.setenv("MINGLE_FAST", "1")
    mp.setenv("MINGLE_STRICT_CHECKS", "1" if strict else "0")
    mp.chdir(folder)
    namespace: dict = {}
    try:
        for source in sources:
            exec(compile(source, str(CHAPTER), "exec"), namespace)
    finally:
        mp.undo()
    return namespace


def test_the_untouched_student_copy_runs_on_the_fallbacks_to_the_same_numbers(chapter, tmp_path, capsys):
    from mingle.students import strip_code

    sources = [strip_code(source) for source in pipeline_cells()]
    assert sum("raise NotImplementedError" in s for s in sources) >= 10  # the parts the student builds
    ns = _run(sources, tmp_path)
    printed = capsys.readouterr().out
    for name in own_parts.PARTS:  # every part of the pipeline fell back on the kit's
        assert f"{name}: not implemented yet." in printed, name
    assert [r["mean_episode_reward"] for r in ns["history"]] == [r["mean_episode_reward"] for r in chapter["history"]]


@pytest.mark.parametrize(
    ("part", "old", "new"),
    [
        ("make_loss", "normalize_advantage_exclude_dims=(-2,),", ""),
        ("make_policy", "share_params=True,  # one network for every robot", "share_params=False,"),
    ],
)
def test_a_copy_with_one_wrong_part_fails_naming_that_part(tmp_path, part, old, new):
    sources = pipeline_cells()
    at = next(i for i, s in enumerate(sources) if f"def {part}(" in s)
    assert old in sources[at]
    sources[at] = sources[at].replace(old, new)
    end = next(i for i, s in enumerate(sources) if f'check("{part}"' in s)
    with pytest.raises(AssertionError, match=rf"strict checks: {part}: case 1"):
        _run(sources[: end + 1], tmp_path, strict=True)


def test_a_run_with_the_students_own_parts_equals_the_reference_run(chapter, capsys):
    settings = {name: chapter[name] for name in own_parts.SETTINGS}
    parts = {name: chapter[name] for name in own_parts.PARTS}
    assert own_parts.check_own_parts(settings, parts, n_iters=2)
    assert "equals the reference run to 1e-05 over 2 iterations" in capsys.readouterr().out


def test_a_wrong_own_part_is_named_on_the_chapters_batch(chapter):
    settings = {name: chapter[name] for name in own_parts.SETTINGS}
    parts = {name: chapter[name] for name in own_parts.PARTS}
    gae = parts["gae_with_truncation"]

    def gae_without_bootstrap(reward, value, next_value, terminated, truncated, gamma, lmbda):
        return gae(reward, value, next_value, terminated | truncated, truncated, gamma, lmbda)

    def normalised_across_robots(adv):
        return (adv - adv.mean()) / adv.std()

    assert own_parts.first_part_on_a_batch(settings, parts) is None
    named = own_parts.first_part_on_a_batch(settings, {**parts, "gae_with_truncation": gae_without_bootstrap})
    assert named.startswith("gae_with_truncation")
    named = own_parts.first_part_on_a_batch(settings, {**parts, "normalise_advantage": normalised_across_robots})
    assert named.startswith("normalise_advantage")
