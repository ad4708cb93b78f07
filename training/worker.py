"""Environment worker process: steps its own simulator with the latest actor weights.

The learner sends weights and a step count; the worker answers with the transitions. Episodes
continue across requests, so a request is a slice of experience, not an episode.
"""

from __future__ import annotations

import os
from multiprocessing.connection import Connection
from typing import Any

import numpy as np


def worker_main(conn: Connection, run: dict[str, Any], worker_seed: int) -> None:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import torch

    torch.set_num_threads(1)
    from a1_policy.network import GaussianActor

    from training.collect import Collector
    from training.config import RunConfig
    from training.env import make_env

    cfg = RunConfig.from_dict(run)
    env = make_env(cfg, worker_seed)
    actor = GaussianActor(cfg.layout.size, cfg.sac.hidden)
    torch.manual_seed(worker_seed)
    rng = np.random.default_rng(worker_seed + 1)
    collector = Collector(env)
    while True:
        message = conn.recv()
        if message is None:
            break
        weights, steps, random_actions = message
        if weights is not None:
            actor.load_state_dict({k: torch.from_numpy(v) for k, v in weights.items()})

        def act(obs, info, random_actions=random_actions):
            if random_actions:
                return rng.uniform(-1.0, 1.0, 12)
            with torch.no_grad():
                return actor.sample(torch.as_tensor(obs, dtype=torch.float32).unsqueeze(0))[0][0].numpy()

        conn.send(collector.collect(steps, act))
    env.close()
