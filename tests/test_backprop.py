"""The learner's hand-written gradients equal autograd's on the same losses (training/backprop.py)."""

from __future__ import annotations

import copy
import dataclasses

import pytest
import torch

from training.replay import Batch
from training.sac import SAC, SACConfig

OBS = 20


def random_batch(n: int, seed: int) -> Batch:
    g = torch.Generator().manual_seed(seed)
    return Batch(
        torch.randn(n, OBS, generator=g),
        torch.rand(n, 12, generator=g) * 2 - 1,
        torch.rand(n, generator=g),
        torch.randn(n, OBS, generator=g),
        (torch.rand(n, generator=g) < 0.2).float(),
        torch.randn(n, 12, generator=g),
        torch.randn(n, 3, generator=g),
    )


def twin_learners(positions: tuple[int, ...] | None = None, **options) -> tuple[SAC, SAC]:
    config = SACConfig(initial_alpha=0.2, smoothing_coef=0.5, update_path="manual", **options)
    lo, hi = -torch.linspace(0.5, 3.0, 12), torch.linspace(0.5, 1.5, 12)
    torch.manual_seed(3)
    manual = SAC(OBS, lo, hi, config, positions)
    reference = SAC(OBS, lo, hi, dataclasses.replace(config, update_path="autograd"), positions)
    reference.load_state_dict(copy.deepcopy(manual.state_dict()))
    with torch.no_grad():  # log-stds from small to past the upper clamp (2), so its gradient mask is exercised
        manual.actor.net[-1].bias[12:] = reference.actor.net[-1].bias[12:] = torch.linspace(-5.0, 3.0, 12)
    return manual, reference


def assert_same_gradients(first: torch.nn.Module, second: torch.nn.Module) -> None:
    for (name, a), (_, b) in zip(first.named_parameters(), second.named_parameters(), strict=True):
        assert a.grad is not None and b.grad is not None, name
        scale = float(b.grad.abs().max()) + 1e-12
        assert float((a.grad - b.grad).abs().max()) <= 1e-4 * scale, name


@pytest.mark.parametrize(
    "options, with_demo, positions",
    [
        ({}, False, None),
        ({"bc_weight": 4.0, "q_filter": True}, True, None),
        ({"bc_weight": 8.0, "q_filter": False}, True, None),
        ({}, False, (0, 1, 2, 5, 8, 13, 19)),  # an actor on 7 of the 20 values its critics see
    ],
    ids=["sac", "bc_q_filter", "bc", "asymmetric"],
)
def test_manual_update_has_autograds_gradients_losses_and_noise(options, with_demo, positions):
    manual, reference = twin_learners(positions, **options)
    if positions is not None:
        assert manual.actor.obs_dim == len(positions) and manual.critic.w1.shape[0] == OBS + 12
    batch, demo = random_batch(96, seed=1), (random_batch(32, seed=2) if with_demo else None)
    torch.manual_seed(7)
    ours = manual.update(batch, demo=demo)
    torch.manual_seed(7)
    theirs = reference.update_autograd(batch, demo=demo)
    assert ours.keys() == theirs.keys()
    for key in ours:
        torch.testing.assert_close(ours[key], theirs[key].detach(), rtol=1e-5, atol=1e-6)
    assert_same_gradients(manual.critic, reference.critic)
    assert_same_gradients(manual.actor, reference.actor)
    torch.testing.assert_close(manual.log_alpha.grad, reference.log_alpha.grad)
    for a, b in zip(manual.critic_target.parameters(), reference.critic_target.parameters(), strict=True):
        torch.testing.assert_close(a, b)


def test_manual_and_autograd_learners_stay_together_over_updates():
    manual, reference = twin_learners(bc_weight=4.0)
    for step in range(5):
        batch, demo = random_batch(96, seed=10 + step), random_batch(32, seed=20 + step)
        torch.manual_seed(step)
        manual.update(batch, demo=demo, actor=step > 0)
        torch.manual_seed(step)
        reference.update_autograd(batch, demo=demo, actor=step > 0)
    assert manual.updates == reference.updates == 4
    for a, b in zip(manual.actor.parameters(), reference.actor.parameters(), strict=True):
        torch.testing.assert_close(a, b, rtol=0, atol=1e-5)
    for a, b in zip(manual.critic.parameters(), reference.critic.parameters(), strict=True):
        torch.testing.assert_close(a, b, rtol=0, atol=1e-5)


def test_the_default_update_is_the_autograd_definition_and_manual_is_opt_in():
    manual, reference = twin_learners()
    assert SACConfig().update_path == "autograd"
    batch = random_batch(64, seed=4)
    default = copy.deepcopy(reference)
    torch.manual_seed(9)
    via_update = default.update(batch)
    torch.manual_seed(9)
    via_autograd = reference.update_autograd(batch)
    for key in via_update:  # the very same computation, bit for bit
        assert torch.equal(via_update[key], via_autograd[key].detach()), key
    for a, b in zip(default.actor.parameters(), reference.actor.parameters(), strict=True):
        assert torch.equal(a, b)
    with pytest.raises(ValueError, match="update_path 'fast'"):
        SACConfig(update_path="fast")
