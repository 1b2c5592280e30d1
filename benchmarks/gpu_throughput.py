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

import torch

from mingle.judging import command_line, provenance, results_folder, write_results
from mingle.judging.speed import training_fps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-envs", type=int, nargs="+", default=[200, 1000, 4000])
    parser.add_argument("--steps", type=int, default=50, help="steps per environment and batch")
    parser.add_argument("--minibatch", type=int, default=6000)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--out", default=str(results_folder() / "gpu_throughput.json"))
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    gpu = torch.cuda.get_device_name(0) if torch.cuda.is_available() else None
    devices = ["cpu"] + (["cuda"] if gpu else [])
    if gpu is None:
        print("no GPU found: measuring the CPU only")
    rows = []
    for n in args.num_envs:
        for device in devices:
            row = {"device": device, "num_envs": n, **training_fps(device, n, args.steps, args.minibatch)}
            rows.append(row)
            print(
                f"{device:<5} {n:>5} environments: collect {row['collect_fps']:>9,.0f} frames/s, "
                f"update {row['train_fps']:>9,.0f} frames/s"
            )
    record = {
        **provenance(command_line("benchmarks/gpu_throughput.py")),
        "gpu": gpu,
        "settings": {k: v for k, v in vars(args).items() if k != "out"},
        "rows": rows,
    }
    print(f"wrote {write_results(args.out, record)}")


if __name__ == "__main__":
    main()
