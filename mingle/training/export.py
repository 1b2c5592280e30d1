"""Export a trained actor for a robot: TorchScript always, ONNX when its exporter is installed.

The exported module maps the local observation tensor ``[..., n_agents, obs_dim]`` to the
deterministic action ``[..., n_agents, 2]`` (forward speed m/s, turn rate rad/s): the
observation standardiser, the policy network and the squashing into the action bounds,
with no TorchRL, TensorDict or VMAS needed to run it (``torch.jit.load`` in C++ or Python,
or any ONNX runtime).
"""

from __future__ import annotations

import copy
import warnings
from pathlib import Path

import torch
from torch import Tensor, nn
from torchrl.modules import MultiAgentMLP, TanhNormal

from ..files import atomic_path
from .models import Standardise


class ExportedActor(nn.Module):
    """``obs [..., N, D] -> action [..., N, A]``: the mode of the actor's ``TanhNormal``,
    ``low + (high - low) * (tanh(loc) + 1) / 2``. One network for a shared actor, one per
    robot otherwise."""

    def __init__(self, norm: Standardise, nets: list[nn.Module], low: Tensor, high: Tensor) -> None:
        super().__init__()
        self.norm = norm
        self.nets = nn.ModuleList(nets)
        self.register_buffer("low", low.clone())
        self.register_buffer("high", high.clone())

    def forward(self, obs: Tensor) -> Tensor:
        x = self.norm(obs)
        if len(self.nets) == 1:
            out = self.nets[0](x)
        else:
            out = torch.stack([net(x[..., i, :]) for i, net in enumerate(self.nets)], -2)
        loc = out[..., : self.low.shape[-1]]  # NormalParamExtractor: loc first, then scale
        return self.low + (self.high - self.low) * (torch.tanh(loc) + 1.0) / 2.0


def _parts(policy) -> tuple[Standardise, MultiAgentMLP, Tensor, Tensor]:
    """The standardiser, network and action bounds inside a :func:`make_actor` policy."""
    try:
        seq = policy.module[0].module
        norm, mlp, head = seq[0], seq[1], policy.module[1]
    except (AttributeError, IndexError, TypeError):
        norm = mlp = head = None
    if not isinstance(norm, Standardise) or not isinstance(mlp, MultiAgentMLP):
        raise ValueError("export_policy takes an actor built by mingle.make_actor or mingle.load_policy")
    if head.distribution_class is not TanhNormal:
        raise ValueError("export_policy expects a TanhNormal actor")
    low, high = (torch.as_tensor(head.distribution_kwargs[k]) for k in ("low", "high"))
    return norm, mlp, low.reshape(-1, low.shape[-1])[0], high.reshape(-1, high.shape[-1])[0]  # same for every robot


def _plain_net(mlp: MultiAgentMLP, params: dict[str, Tensor]) -> nn.Sequential:
    """One robot's network as a plain ``nn.Sequential`` of ``Linear`` and activation layers
    (TorchRL's ``MLP`` takes ``*inputs``, which TorchScript cannot compile)."""
    layers: list[nn.Module] = []
    for name, child in mlp._empty_net.named_children():
        if isinstance(child, nn.Linear):
            linear = nn.Linear(child.in_features, child.out_features)
            linear.weight.data.copy_(params[f"{name}.weight"])
            linear.bias.data.copy_(params[f"{name}.bias"])
            layers.append(linear)
        elif any(True for _ in child.parameters()) or next(iter(child.buffers()), None) is not None:
            raise ValueError(f"export_policy handles Linear and activation layers only, not {type(child).__name__}")
        else:
            layers.append(copy.deepcopy(child).to("cpu"))
    return nn.Sequential(*layers)


def exportable(policy) -> ExportedActor:
    """A plain-PyTorch copy of ``policy``'s deterministic path, on the CPU."""
    norm, mlp, low, high = _parts(policy)
    flat = mlp.params.flatten_keys(".").detach().cpu()
    if mlp.share_params:
        nets = [_plain_net(mlp, dict(flat.items()))]
    else:  # parameters stacked over robots: one plain network each
        nets = [_plain_net(mlp, dict(flat[i].items())) for i in range(mlp.n_agents)]
    module = ExportedActor(copy.deepcopy(norm).cpu(), nets, low.cpu(), high.cpu()).eval()
    return module.requires_grad_(False)


def export_policy(policy, path: str | Path, n_agents: int | None = None, onnx: bool = True) -> dict[str, Path | None]:
    """Write ``policy`` as TorchScript to ``path`` (and ONNX beside it, ``.onnx``).

    ``n_agents`` sets the example input for ONNX (default: the policy's own team size); the
    TorchScript module accepts any leading batch shape. Returns the written paths; the
    ONNX entry is None when ``onnx`` is False or the exporter (``pip install onnx
    onnxscript``) is missing.

    >>> import tempfile, torch, mingle
    >>> env = mingle.make_env(layout="doors", n_agents=4, num_envs=1)
    >>> policy = mingle.load_policy("doors-4", env=env)
    >>> paths = mingle.export_policy(policy, tempfile.mkdtemp() + "/actor.pt", onnx=False)
    >>> actor = torch.jit.load(str(paths["torchscript"]))
    >>> actor(env.reset()["agents", "observation"]).shape  # (v m/s, w rad/s) per robot
    torch.Size([1, 4, 2])

    Defined in chapter 11 (beyond the simulator).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    module = exportable(policy)
    _, mlp, _, _ = _parts(policy)
    n = n_agents or mlp.n_agents
    obs_dim = module.norm.loc.shape[-1]
    if len(module.nets) > 1 and n != len(module.nets):
        raise ValueError(f"n_agents must be {len(module.nets)} for an actor with one network per robot, got {n}")
    scripted = torch.jit.script(module)
    with atomic_path(path) as tmp:  # a failed export never leaves half a file
        scripted.save(str(tmp))
    out: dict[str, Path | None] = {"torchscript": path, "onnx": None}
    if onnx:
        try:
            import onnx as _onnx  # noqa: F401
            import onnxscript  # noqa: F401
        except ImportError:
            return out
        target = path.with_suffix(".onnx")
        example = torch.zeros(1, n, obs_dim)
        with warnings.catch_warnings():  # the exporter warns about optional packages it does not need here
            warnings.simplefilter("ignore")
            torch.onnx.export(
                module,
                (example,),
                str(target),
                input_names=["observation"],
                output_names=["action"],
                dynamic_shapes={"obs": {0: torch.export.Dim("batch")}},
                dynamo=True,
                verbose=False,
            )
        out["onnx"] = target
    return out
