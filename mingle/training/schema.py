"""The typed parts of the experiment configuration: Hydra structured configs with their checks.

Each part of ``mingle/configs/config.yaml`` has a dataclass here (``train``: :class:`TrainConfig`,
``algo``: :class:`AlgoConfig`, ``log``: :class:`LogConfig`, ``env``: :class:`MingleEnvConfig` or
:class:`VmasEnvConfig`, ``curriculum``: :class:`CurriculumConfig`; each a :class:`Section`), registered in Hydra's
ConfigStore as the schema the YAML is merged into, so composing converts every value to its
field's type or names the key it cannot convert. The YAML keeps the values and their comments;
a dataclass says what each key allows: a :class:`Rule` beside the field, checked by
``__post_init__`` when :func:`typed` turns a part into its dataclass. :class:`MingleEnvConfig` is
derived from :class:`mingle.world.config.WorldConfig`, the one declaration of the world's options
(their types, rules and defaults); that class checks the world as a whole, ``+env.<option>`` too.

>>> from mingle import config
>>> cfg = config(["train.lr=3e-4"])
>>> OmegaConf.get_type(cfg.train).__name__, typed(TrainConfig, cfg.train).lr
('TrainConfig', 0.0003)
>>> typed(TrainConfig, {**cfg.train, "lr": float("nan")})
Traceback (most recent call last):
...
ValueError: train.lr must be in (0.0, 1.0], got nan
"""

from collections.abc import Mapping
from dataclasses import MISSING as MISSING_FIELD
from dataclasses import dataclass, field, fields, make_dataclass, replace
from typing import Any, ClassVar, get_args, get_origin, get_type_hints

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, OmegaConf
from omegaconf.errors import MissingMandatoryValue, OmegaConfBaseException

from ..curriculum import Curriculum
from ..world import config as world_config
from ..world.config import (  # noqa: F401  (Rule, number and optional are part of this module's interface)
    DEVICE,
    FLAG,
    NUM_ENVS_MAX,
    SEED_MAX,
    STEPS_MAX,
    Rule,
    count,
    device_error,
    number,
    one_of,
    optional,
)
from .models import ACTIVATIONS

# What a key allows: the same rules as the world's options (mingle.world.config), which declare
# each range once for the checks and for the tests that feed every key values in and out of it.
FLAG = replace(FLAG, allowed="true or false")
SEED = count(0, SEED_MAX)  # the top-level ``seed``: numpy's seeds, which VMAS sets, are 32-bit
FRAMES_MAX = 10**12  # team frames: far beyond any run, and clear of int64 counters
BATCH_MAX = 10**8  # frames held in memory at once


def checked(rule: Rule, default: Any = MISSING) -> Any:
    """A field whose value must pass ``rule``; without ``default`` the YAML must set it."""
    return field(default=default, metadata={"rule": rule})


#: What the top-level keys allow (``seed``, ``device``: the device must be one this machine has).
TOP_LEVEL: dict[str, Rule] = {"seed": SEED, "device": DEVICE}

_TYPE_WORDS = {int: "an integer", float: "a number", bool: "true or false", str: "a string"}


def describe(cls: type, name: str) -> str:
    """What field ``name`` of ``cls`` allows, in words (its rule's, else its type's)."""
    for f in fields(cls):
        if f.name == name:
            rule = f.metadata.get("rule")
            kind = f.type if isinstance(f.type, type) else None
            return rule.allowed if rule else _TYPE_WORDS.get(kind, f"of type {f.type}")
    raise KeyError(name)


@dataclass
class Section:
    """A typed part of the configuration, named ``key`` in it; ``__post_init__`` checks every
    field against its rule and raises ``ValueError`` naming the key, the value and what is allowed."""

    key: ClassVar[str] = ""

    def __post_init__(self) -> None:
        for f in fields(self):
            rule, value = f.metadata.get("rule"), getattr(self, f.name)
            if rule is not None and not rule.ok(value):
                raise ValueError(f"{self.key}.{f.name} must be {rule.allowed}, got {value!r}")


@dataclass
class TrainConfig(Section):
    """``train``: the PPO loop (frames are team steps; see ``config.yaml`` for each key)."""

    key: ClassVar[str] = "train"
    frames: int = checked(count(1, FRAMES_MAX))
    init: str | None = None  # keys added after the first release default to their old meaning
    init_critic: bool = checked(FLAG, True)
    frames_per_batch: int = checked(count(1, BATCH_MAX))
    epochs: int = checked(count(1, 10_000))
    minibatch_size: int = checked(count(1, BATCH_MAX))
    lr: float = checked(number(0, 1, low_open=True))
    lr_final: float | None = checked(optional(number(0, 1)), None)
    max_grad_norm: float = checked(number(0, low_open=True))
    gamma: float = checked(number(0, 1, low_open=True))
    lmbda: float = checked(number(0, 1))
    clip_epsilon: float = checked(number(0, 1, low_open=True))
    entropy_coeff: float = checked(number(0, 1))
    entropy_final: float | None = checked(optional(number(0, 1)), None)
    critic_coeff: float = checked(number(0))
    critic_loss: str = checked(one_of("l2", "l1", "smooth_l1"))
    penalty_warmup: float = checked(number(0, 1), 0.0)
    penalty_start: float = checked(number(0, 1), 1.0)
    price_from: float = checked(number(0, 1, high_open=True), 0.0)
    normalize_advantage: bool = checked(FLAG)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.minibatch_size > self.frames_per_batch:
            raise ValueError(
                f"train.minibatch_size ({self.minibatch_size}) must be <= train.frames_per_batch "
                f"({self.frames_per_batch})"
            )
        if self.frames < self.frames_per_batch:
            raise ValueError(
                f"train.frames ({self.frames}) must be >= train.frames_per_batch ({self.frames_per_batch})"
            )


@dataclass
class AlgoConfig(Section):
    """``algo``: the actor and critic (MAPPO or IPPO)."""

    key: ClassVar[str] = "algo"
    name: str = checked(one_of("mappo", "ippo"))  # the run's label: algo=mappo or algo=ippo set it with the rest
    critic: str = checked(one_of("centralised", "local"))
    critic_input: str = checked(one_of("state", "observations", "pooled"))
    share_actor: bool = checked(FLAG)
    share_critic: bool = checked(FLAG)
    depth: int = checked(count(0, 64))
    num_cells: int = checked(count(1, 65_536))
    activation: str = checked(one_of(*ACTIVATIONS))
    normalise_obs: bool = checked(FLAG)
    value_norm: bool = checked(FLAG)


@dataclass
class LogConfig(Section):
    """``log``: what the run folder receives."""

    key: ClassVar[str] = "log"
    dir: str = MISSING
    name: str | None = None
    csv: bool = checked(FLAG)
    tensorboard: bool = checked(FLAG)
    wandb: bool = checked(FLAG)
    progress: bool = checked(FLAG)
    gif: bool = checked(FLAG)
    gif_steps: int | None = checked(optional(count(1, STEPS_MAX)), None)
    checkpoint_every: int = checked(count(0))
    eval_episodes: int = checked(count(0, 10**6), 0)


def _schema_type(hint: Any) -> Any:
    """The type OmegaConf holds a world option as: its own where OmegaConf has it (a number,
    a flag, a string, optional or not; a mapping as a dict), else ``Any`` (a layout name or
    mapping), whose values the option's rule checks."""
    plain = (int, float, bool, str)
    args = [a for a in get_args(hint) if a is not type(None)]
    if hint in plain or (len(args) == 1 and args[0] in plain and type(None) in get_args(hint)):
        return hint
    if get_origin(hint) in (Mapping, dict):
        return dict[get_args(hint)]
    return Any


def _world_field(f: Any, hints: Mapping[str, Any]) -> tuple[str, Any, Any]:
    """The schema's field for the world option ``f``: its type, rule and default from :class:`WorldConfig`."""
    if f.default_factory is not MISSING_FIELD:
        spec = field(default_factory=f.default_factory, metadata={"rule": f.metadata["rule"]})
    else:
        spec = checked(f.metadata["rule"], f.default)
    return f.name, _schema_type(hints[f.name]), spec


def _mingle_env_config() -> type[Section]:
    """``env`` with ``kind: mingle``, derived from :class:`~mingle.world.config.WorldConfig`:
    the options it lists (``listed=True``: the keys of ``env/mingle.yaml``), each with its type,
    rule and default, between the keys of how the world runs. Every other option is added
    with ``+env.<option>``; :class:`WorldConfig` checks the world as a whole."""
    hints = get_type_hints(world_config.WorldConfig)
    listed = set(world_config.listed_options())
    options = [_world_field(f, hints) for f in fields(world_config.WorldConfig) if f.name in listed]
    own = [
        ("kind", str, checked(one_of("mingle"))),
        *options,
        ("num_envs", int, checked(count(1, NUM_ENVS_MAX))),
        ("horizon_as_terminal", bool, checked(FLAG, False)),
    ]
    cls = make_dataclass("MingleEnvConfig", own, bases=(Section,), namespace={"key": "env"})
    cls.__module__, cls.__doc__ = __name__, _mingle_env_config.__doc__
    return cls


MingleEnvConfig = _mingle_env_config()


@dataclass
class VmasEnvConfig(Section):
    """``env`` with ``kind: vmas``: a VMAS scenario; other keys (``+env.<name>=...``) go to the scenario."""

    key: ClassVar[str] = "env"
    kind: str = checked(one_of("vmas"))
    scenario: str = MISSING
    n_agents: int = checked(count(1, 1024))
    num_envs: int = checked(count(1, NUM_ENVS_MAX))
    max_steps: int | None = checked(optional(count(1, STEPS_MAX)), None)
    horizon_as_terminal: bool = checked(FLAG, False)


ENVS: dict[str, type[Section]] = {"mingle": MingleEnvConfig, "vmas": VmasEnvConfig}


@dataclass
class CurriculumConfig(Section):
    """``curriculum``: stages from easy to hard; :class:`mingle.curriculum.Curriculum` checks them."""

    key: ClassVar[str] = "curriculum"
    name: str = "custom"
    threshold: float = 0.8
    window: int = 3
    min_frames: int = 0
    stages: list[dict[str, Any]] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.curriculum()  # Curriculum and Stage raise for bad values and unknown stage options

    def curriculum(self) -> Curriculum:
        """The :class:`~mingle.curriculum.Curriculum` these keys describe."""
        keys = ("name", "threshold", "window", "min_frames", "stages")
        try:
            return Curriculum.from_dict({k: getattr(self, k) for k in keys})
        except ValueError as err:
            message = str(err)
            raise ValueError(message if message.startswith("curriculum") else f"curriculum: {message}") from None


CLOSED = (TrainConfig, AlgoConfig, LogConfig, CurriculumConfig)  # the parts that take no keys beyond their fields


@dataclass(frozen=True)
class Parts:
    """The typed parts of one configuration (``env`` without its extra world or scenario options)."""

    train: TrainConfig
    algo: AlgoConfig
    log: LogConfig
    env: MingleEnvConfig | VmasEnvConfig
    curriculum: CurriculumConfig


def explain(err: OmegaConfBaseException, cls: type | None = None, prefix: str = "") -> str:
    """A one-line message for OmegaConf's ``err`` about a value of part ``cls`` (its
    ``object_type`` where not given); ``prefix`` goes before a key that lacks its part's name."""
    cls = cls or err.object_type
    key = f"{prefix}{err.full_key}" if err.full_key else prefix.rstrip(".") or "the configuration"
    if isinstance(err, MissingMandatoryValue):
        return f"{key} has no value: set it"
    name = str(err.key)
    if isinstance(cls, type) and issubclass(cls, Section) and name in {f.name for f in fields(cls)}:
        return f"{key} must be {describe(cls, name)}, got {err.value!r}"
    return f"{key}: {(err.msg or str(err)).splitlines()[0]}"


def not_an_option(cls: type[Section], name: str) -> str:
    """The message for a key ``name`` that part ``cls`` does not have."""
    return f"{cls.key}.{name} is not an option of {cls.key}; allowed: {', '.join(f.name for f in fields(cls))}"


_CHECKED_RAW = ("bool", "weights", "pair", "sectors", "terms")  # kinds checked before conversion


def typed(cls: type[Section], node: Mapping[str, Any]) -> Section:
    """``node`` (a part of a configuration, typed or not) as the dataclass ``cls``.

    Raises ``ValueError`` naming the key for a key ``cls`` does not have, a value of the wrong
    type and a value its rule does not allow.
    """
    names = [f.name for f in fields(cls)]
    if not isinstance(node, Mapping) and not OmegaConf.is_dict(node):  # train=5
        raise ValueError(f"{cls.key} must be a mapping of its keys ({', '.join(names)}), got {node!r}")
    data = OmegaConf.to_container(node, resolve=True) if OmegaConf.is_config(node) else dict(node)
    unknown = sorted(set(data) - set(names))
    if unknown:
        raise ValueError(not_an_option(cls, unknown[0]))
    for f in fields(cls):  # before OmegaConf converts: it takes any integer for a flag (-1: True)
        rule, value = f.metadata.get("rule"), data.get(f.name)
        if rule is None or f.name not in data or rule.kind not in _CHECKED_RAW or rule.ok(value):
            continue
        if not (rule.kind == "bool" and isinstance(value, str)):  # "true": OmegaConf's to convert, or name
            raise ValueError(f"{cls.key}.{f.name} must be {rule.allowed}, got {value!r}")
    try:
        return OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(cls), data))
    except OmegaConfBaseException as err:  # a value OmegaConf cannot convert to the field's type
        raise ValueError(explain(err, cls, f"{cls.key}.")) from None


def typed_env(node: Mapping[str, Any]) -> MingleEnvConfig | VmasEnvConfig:
    """The ``env`` part as the dataclass of its kind, its extra options left out."""
    if not isinstance(node, Mapping) and not OmegaConf.is_dict(node):  # env=5
        raise ValueError(f"env must be a mapping of the world's options, got {node!r}")
    kind = node.get("kind")
    if kind not in ENVS:
        raise ValueError(f"env.kind must be {one_of(*ENVS).allowed}, got {kind!r}")
    cls = ENVS[kind]
    names = {f.name for f in fields(cls)}
    return typed(cls, {k: node[k] for k in node if k in names})


def _register() -> None:
    """The schemas in Hydra's ConfigStore: ``schema`` (``config.yaml``'s parts) and
    ``schema/env/<kind>`` (``env/<kind>.yaml``)."""
    store = ConfigStore.instance()
    # env and seed first: the composed config keeps the key order of the YAML it comes from
    parts = {"env": MISSING, "algo": AlgoConfig, "seed": MISSING, "device": MISSING}
    store.store(name="schema", node={**parts, "train": TrainConfig, "log": LogConfig, "curriculum": CurriculumConfig})
    for kind, cls in ENVS.items():
        store.store(group="schema/env", name=kind, node=cls)


_register()
