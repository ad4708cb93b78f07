"""Environment worker process: steps its own simulator with the actor weights the learner sends.

Requests are dicts. {"kind": "steps"}: the next `steps` transitions (episodes continue across
requests, so a request is a slice of experience). {"kind": "episodes"}: whole episodes from a reset
seeded by the request, at least `steps` transitions (one epoch of the paper's loop; the action
noise is seeded by the request too, so the answer depends on the request alone), answered with each reward
term's mean over them. {"kind": "test"}:
`episodes` deterministic episodes from the task's test starts. None ends the worker.
"""

from __future__ import annotations

import os
import signal
from multiprocessing.connection import Connection
from typing import Any

import numpy as np


def worker_main(conn: Connection, run: dict[str, Any], worker_seed: int) -> None:
    # Ctrl-C or a `timeout` signals the whole process group: the learner finishes its epoch, saves and then ends
    # the workers with None; a worker that died with it would lose that checkpoint
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import torch

    torch.set_num_threads(1)
    from a1_core.network import GaussianActor

    from training.collect import Collector, run_test_episodes
    from training.config import RunConfig
    from training.env import make_env

    cfg = RunConfig.from_dict(run)
    env = make_env(cfg, worker_seed)
    actor = GaussianActor(cfg.layout.size, cfg.sac.hidden, log_std_min=cfg.sac.log_std_min)
    positions = cfg.actor_positions  # the actor's inputs within the environment's observation, when fewer
    index = None if positions is None else np.array(positions)  # made once: the lookup runs every step

    def actor_input(obs: np.ndarray) -> torch.Tensor:
        return torch.as_tensor(obs if index is None else obs[index], dtype=torch.float32).unsqueeze(0)

    torch.manual_seed(worker_seed)
    rng = np.random.default_rng(worker_seed + 1)
    collector = Collector(env)
    while True:
        request = conn.recv()
        if request is None:
            break
        if request.get("weights") is not None:
            actor.load_state_dict({k: torch.from_numpy(v) for k, v in request["weights"].items()})
        random_actions = bool(request.get("random_actions", False))
        if request["kind"] == "episodes":
            torch.manual_seed(request["seed"])
            rng = np.random.default_rng(request["seed"] + 1)

        def act(obs, info, random_actions=random_actions, rng=rng):
            if random_actions:
                return rng.uniform(-1.0, 1.0, 12)
            with torch.no_grad():
                return actor.sample(actor_input(obs))[0][0].numpy()

        def act_deterministic(obs, info):
            with torch.no_grad():
                return actor.deterministic(actor_input(obs))[0].numpy()

        if request["kind"] == "steps":
            conn.send(collector.collect(request["steps"], act))
        elif request["kind"] == "episodes":
            data, episodes = collector.collect_episodes(request["steps"], act, request["seed"])
            conn.send((data, episodes, collector.take_term_means()))
        elif request["kind"] == "test":
            env.sim.seed_noise(request["seed"])
            conn.send(run_test_episodes(env, request["episodes"], act_deterministic))
        else:
            raise ValueError(f"unknown worker request {request['kind']!r}")
    env.close()
