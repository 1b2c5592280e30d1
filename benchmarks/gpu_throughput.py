"""Training throughput on the CPU and, where one is found, on a GPU, side by side in one run:
frames per second of collection and of the PPO update for the default ``doors`` configuration
(4 robots), at the chapters' batch size (200 environments) and at larger ones (1k, 4k).

Each setting trains two iterations of ``--steps`` steps per environment with the default
networks and PPO settings (5 epochs, minibatches of 6,000) and reports the second iteration's
``collect_fps`` and ``train_fps`` from the run's log (the first pays for warm-up). The CPU side
uses ``--threads`` torch threads (2: a Colab or lab machine's share). With no GPU the script
measures the CPU alone and says so in the file (``gpu``: null). Time it alone. Writes
``mingle/results/gpu_throughput.json``::

    python benchmarks/gpu_throughput.py                      # 200, 1000, 4000 environments
    python benchmarks/gpu_throughput.py --num-envs 64 --steps 10 --out /tmp/t.json   # a quick look
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import torch
from compare import RESULTS, command_line, git_commit, machine

import mingle


def measure(device: str, num_envs: int, steps: int, minibatch: int) -> dict[str, float]:
    """The second iteration's collection and update frames/s of a two-iteration run."""
    batch = num_envs * steps
    with tempfile.TemporaryDirectory() as tmp:
        cfg = mingle.config(
            [
                f"device={device}",
                f"env.num_envs={num_envs}",
                f"train.frames_per_batch={batch}",
                f"train.frames={2 * batch}",
                f"train.minibatch_size={min(minibatch, batch)}",
                f"log.dir={tmp}",
                "log.name=run",
                "log.gif=false",
                "log.progress=false",
                "log.tensorboard=false",
            ]
        )
        last = mingle.train(cfg).history[-1]
    return {"collect_fps": float(last["collect_fps"]), "train_fps": float(last["train_fps"])}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-envs", type=int, nargs="+", default=[200, 1000, 4000])
    parser.add_argument("--steps", type=int, default=50, help="steps per environment and batch")
    parser.add_argument("--minibatch", type=int, default=6000)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--out", default=str(Path(RESULTS) / "gpu_throughput.json"))
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    gpu = torch.cuda.get_device_name(0) if torch.cuda.is_available() else None
    devices = ["cpu"] + (["cuda"] if gpu else [])
    if gpu is None:
        print("no GPU found: measuring the CPU only")
    rows = []
    for n in args.num_envs:
        for device in devices:
            row = {"device": device, "num_envs": n, **measure(device, n, args.steps, args.minibatch)}
            rows.append(row)
            print(
                f"{device:<5} {n:>5} environments: collect {row['collect_fps']:>9,.0f} frames/s, "
                f"update {row['train_fps']:>9,.0f} frames/s"
            )
    record = {
        "command": command_line("benchmarks/gpu_throughput.py"),
        "commit": git_commit(),
        "machine": machine(),
        "gpu": gpu,
        "settings": {k: v for k, v in vars(args).items() if k != "out"},
        "rows": rows,
    }
    Path(args.out).write_text(json.dumps(record, indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
