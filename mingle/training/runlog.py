"""The run folder: resolved config, CSV and TensorBoard scalars, learning-curve plots."""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path

from .schema import LogConfig


class RunLog:
    """Writes one row per training iteration to ``progress.csv`` (flushed at once) and to
    TorchRL's TensorBoard logger (``tensorboard/``) and, optionally, an offline W&B run."""

    def __init__(
        self,
        run_dir: Path,
        log: LogConfig,
        config_yaml: str,
        rows: Sequence[dict] = (),
        transitions: Sequence[dict] = (),
    ) -> None:
        """``log``: what to write; ``config_yaml``: the resolved configuration, kept as ``config.yaml``;
        ``rows`` and ``transitions``: a resumed run's iterations and stage changes so far, written
        first in place of whatever the interrupted run had logged after its last checkpoint."""
        self.dir = Path(run_dir)
        self.dir.mkdir(parents=True, exist_ok=True)
        (self.dir / "config.yaml").write_text(config_yaml)
        self.loggers = []
        if log.tensorboard:
            from torchrl.record.loggers import TensorboardLogger

            self.loggers.append(TensorboardLogger(exp_name="tensorboard", log_dir=str(self.dir)))
        if log.wandb:
            try:
                from torchrl.record.loggers import WandbLogger

                self.loggers.append(
                    WandbLogger(exp_name=self.dir.name, offline=True, save_dir=str(self.dir), project="mingle")
                )
            except ImportError as err:
                raise ValueError("log.wandb=true needs the wandb package: pip install wandb") from err
        (self.dir / "curriculum.csv").unlink(missing_ok=True)  # a rerun into the same folder starts afresh
        self._csv = open(self.dir / "progress.csv", "w", newline="") if log.csv else None
        self._writer = None
        for row in rows:
            self._write(row)
        for row in transitions:
            self.transition(row)

    def log(self, row: dict[str, float]) -> None:
        step = int(row["frames"])
        for logger in self.loggers:
            for key, value in row.items():
                if key != "frames" and isinstance(value, (int, float)) and math.isfinite(value):
                    logger.log_scalar(key, float(value), step=step)
        self._write(row)

    def _write(self, row: dict[str, float]) -> None:
        if self._csv is not None:
            if self._writer is None:
                self._writer = csv.DictWriter(self._csv, fieldnames=list(row))
                self._writer.writeheader()
            self._writer.writerow({k: row.get(k) for k in self._writer.fieldnames})
            self._csv.flush()

    def transition(self, row: dict) -> None:
        """Append a curriculum stage change to ``curriculum.csv`` (flushed at once)."""
        path = self.dir / "curriculum.csv"
        new = not path.exists()
        with open(path, "a", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=["stage", "name", "frames", "reason"])
            if new:
                writer.writeheader()
            writer.writerow({k: row.get(k) for k in writer.fieldnames})

    def close(self) -> None:
        if self._csv is not None:
            self._csv.close()
        for logger in self.loggers:
            experiment = getattr(logger, "experiment", None)
            if hasattr(experiment, "finish"):  # a W&B run: finished, so the next training gets its own
                experiment.finish()
            elif hasattr(experiment, "close"):  # TensorBoard's writer
                experiment.close()


def plot_history(history: list[dict], path: Path, title: str = "") -> Path:
    """Learning curves (reward, success, collision-free rate, collisions) against frames."""
    from matplotlib.figure import Figure

    frames = [h["frames"] for h in history]
    panels = [
        ("mean_episode_reward", "mean episode reward"),
        ("success_rate", "success rate"),
        ("collision_free_rate", "collision-free episodes"),
        ("collisions_agent_agent", "robot-robot contacts / episode"),
    ]
    panels = [(k, label) for k, label in panels if k in history[0]]
    fig = Figure(figsize=(4 * len(panels), 3.2), dpi=100)
    for i, (key, label) in enumerate(panels):
        ax = fig.add_subplot(1, len(panels), i + 1)
        ax.plot(frames, [h[key] for h in history], color="tab:blue")
        ax.set_xlabel("frames")
        ax.set_title(label, fontsize=10)
        ax.grid(alpha=0.3)
    if title:
        fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    fig.savefig(path)
    return path
