"""Saving and loading the replay buffers of a long run: the pickle-free ``.npz`` format (what run
folders and checkpoints use) against SB3's pickle, side by side in one run, on full buffers.

    python benchmarks/buffer_files.py [--algo hrl2e] [--repeats 3]

The agent is the zoo's preset for ``hrl2e/AntMazeHRL2E-v0`` (buffer_size 3e5); its buffers are
filled with random values (a save or load costs the same for any values). Prints the best of
``--repeats`` times and the file sizes.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

import numpy as np

import envs
from sb3_hrl2e.zoo import register

ENV_ID = "hrl2e/AntMazeHRL2E-v0"


def fill(model, rng: np.random.Generator) -> None:
    """Fill every float array of the model's buffers with random values (the files are as large
    as for full buffers: both formats store whole arrays)."""
    for attr in model.replay_buffer_attributes.values():
        for value in vars(getattr(model, attr)).values():
            if isinstance(value, np.ndarray) and value.dtype.kind == "f":
                value[...] = rng.standard_normal(value.shape, dtype=np.float32).astype(value.dtype)


def best_time(action, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        action()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--algo", default="hrl2e", choices=["hrl2e", "hiro", "hac"])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    entry = register.entry_for(register.load_config(register.config_path(args.algo)), ENV_ID)
    model = register.build_model(args.algo, envs.resolve_env_id(ENV_ID), entry)
    fill(model, np.random.default_rng(0))
    print(f"{args.algo} preset on {ENV_ID}, buffers of {model.buffer_size} transitions, best of {args.repeats}")
    print(f"{'format':8s} {'save s':>8s} {'load s':>8s} {'size MB':>8s}")
    rows = {}
    with tempfile.TemporaryDirectory() as folder:
        for suffix in ("pkl", "npz"):
            path = os.path.join(folder, f"replay_buffer.{suffix}")
            save = best_time(lambda: model.save_replay_buffer(path), args.repeats)
            load = best_time(lambda: model.load_replay_buffer(path), args.repeats)
            rows[suffix] = (save, load, os.path.getsize(path) / 1e6)
            print(f"{suffix:8s} {save:8.2f} {load:8.2f} {rows[suffix][2]:8.1f}")
    (ps, pl, pm), (ns, nl, nm) = rows["pkl"], rows["npz"]
    print(f"npz / pickle: save {ns / ps:.2f}x the time, load {nl / pl:.2f}x, size {nm / pm:.2f}x")


if __name__ == "__main__":
    main()
