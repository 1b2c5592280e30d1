"""Chapter 4's own training loop and ``mingle.train`` give the same numbers, iteration by iteration.

The test runs the chapter's code itself: the code cells tagged ``pipeline`` in
``notebooks/04_mappo_from_parts.md``, in one namespace, in fast mode. It then trains with
``mingle.train`` configured from that namespace's settings and compares the mean episode
reward of every iteration.
"""

import math
from pathlib import Path

import jupytext
import pytest

import mingle

ROOT = Path(__file__).resolve().parents[1]
CHAPTER = ROOT / "notebooks" / "04_mappo_from_parts.md"
TAG = "pipeline"


def pipeline_cells() -> list[str]:
    cells = [c for c in jupytext.read(CHAPTER).cells if c.cell_type == "code" and TAG in c.metadata.get("tags", [])]
    return [c.source for c in cells]


def test_the_pipeline_cells_are_the_whole_loop():
    sources = "\n".join(pipeline_cells())
    for part in ("make_env(", "ProbabilisticActor(", "ClipPPOLoss(", "Collector(", "ReplayBuffer(", "for batch in"):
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
