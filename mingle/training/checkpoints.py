"""Checkpoints: policy and critic weights (with their input statistics) and the config.

Files are written atomically (a temporary file, then a rename), so an interrupted run
never leaves a half-written checkpoint in place of a good one.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path
from typing import Any

import torch
from omegaconf import DictConfig, OmegaConf
from torchrl.envs import EnvBase

from ..files import atomic_path
from .models import OBS_KEY, make_actor

# The checkpoint format, "<name>/<version>". Bump the version when a change to what
# save_checkpoint writes would break an older load_checkpoint, and list the old versions
# this one still reads in READS.
FORMAT_NAME, FORMAT_VERSION = "mingle-checkpoint", 1
FORMAT = f"{FORMAT_NAME}/{FORMAT_VERSION}"
READS = (FORMAT,)


def atomic_save(obj: Any, path: str | Path) -> Path:
    """``torch.save`` to ``path`` via a temporary file in the same folder."""
    with atomic_path(path) as tmp:
        torch.save(obj, tmp)
    return Path(path)


def save_checkpoint(path: str | Path, cfg: DictConfig, actor, critic, env_kwargs: dict, obs_dim: int, **extra) -> Path:
    """Write a checkpoint that :func:`load_policy` can rebuild without the training code."""
    payload = {
        "format": FORMAT,
        "config": OmegaConf.to_container(cfg, resolve=True),
        "env_kwargs": env_kwargs,
        "obs_dim": obs_dim,
        "actor": actor.state_dict(),
        "critic": critic.state_dict(),
        **extra,
    }
    return atomic_save(payload, path)


def _pretrained_dir() -> Path:
    return Path(str(resources.files("mingle").joinpath("pretrained")))


def list_pretrained() -> dict[str, dict]:
    """Checkpoints shipped with the package: name -> ``mingle.make_env`` keyword arguments."""
    out = {}
    for path in sorted(_pretrained_dir().glob("*.pt")):
        out[path.stem] = load_checkpoint(path)["env_kwargs"]
    return out


def _resolve(path_or_name: str | Path) -> Path:
    path = Path(path_or_name)
    if path.is_file():
        return path
    shipped = _pretrained_dir() / f"{path_or_name}.pt"
    if shipped.is_file():
        return shipped
    names = sorted(p.stem for p in _pretrained_dir().glob("*.pt"))
    raise ValueError(f"no checkpoint file {str(path_or_name)!r}, and no pretrained one of that name; shipped: {names}")


def load_checkpoint(path_or_name: str | Path) -> dict:
    """The raw checkpoint dictionary of a file or a shipped name.

    Raises ``ValueError`` naming the file, the format found in it and the format expected
    when the file is not a checkpoint this version of the kit reads.
    """
    if not isinstance(path_or_name, (str, os.PathLike)):
        raise ValueError(f"a checkpoint is a file path or a shipped name (a string), got {path_or_name!r}")
    path = _resolve(path_or_name)
    try:
        data = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # noqa: BLE001 - torch raises UnpicklingError, RuntimeError, EOFError, ... for non-checkpoints
        reason = " ".join(f"{type(err).__name__}: {err}".split())[:200]
        raise ValueError(f"{path} is not a Mingle checkpoint: torch cannot load it ({reason})") from None
    found = data.get("format") if isinstance(data, dict) else None
    if found in READS:
        return data
    expected = " or ".join(READS)
    if not isinstance(found, str) or not found.startswith(f"{FORMAT_NAME}/"):
        what = f"format {found!r}" if isinstance(found, str) else "no checkpoint format"
        raise ValueError(f"{path} is not a Mingle checkpoint: found {what}, expected {expected}")
    from ..version import __version__

    raise ValueError(
        f"{path} is a checkpoint of format {found}, but mingle {__version__} reads {expected}: "
        "load it with the mingle release that wrote it, or upgrade mingle if the file is newer"
    )


def load_policy(path_or_name: str | Path, env: EnvBase | None = None, device: str | torch.device = "cpu"):
    """A ready decentralised actor from a checkpoint file or a shipped name (``"doors-4"``).

    With ``env`` the actor is built for that environment, and a mismatch in observation
    size is reported. The actor acts deterministically (the mode of its distribution)
    unless an exploration type is set around it.

    >>> import mingle
    >>> env = mingle.make_env(layout="doors", n_agents=4, num_envs=2)
    >>> load_policy("doors-4", env=env)(env.reset())["agents", "action"].shape
    torch.Size([2, 4, 2])

    Defined in chapter 5 (CTDE).
    """
    from ..world.config import device_error
    from .config import make_training_env
    from .schema import AlgoConfig, typed

    if device_error(device) is not None:
        raise ValueError(device_error(device))
    if env is not None and not isinstance(env, EnvBase):
        raise ValueError(f"env must be a TorchRL environment (mingle.make_env) or None, got {env!r}")
    data = load_checkpoint(path_or_name)
    cfg = OmegaConf.create(data["config"])
    cfg.device = str(device)
    if env is None:
        env = make_training_env(cfg, num_envs=1)
    obs_dim = env.observation_spec[OBS_KEY].shape[-1]
    if obs_dim != data["obs_dim"]:
        raise ValueError(
            f"checkpoint {path_or_name!s} expects observations of size {data['obs_dim']} but this env gives "
            f"{obs_dim}: build the env with the checkpoint's options (its 'env_kwargs': {data['env_kwargs']})"
        )
    actor = make_actor(env, typed(AlgoConfig, cfg.algo), deterministic=True)
    actor.load_state_dict(data["actor"])
    return actor.to(device)
