"""Hand-written forward and backward passes of SAC's two networks, for a fast learner on one core.

Why: at batch 128 with 256x256 networks the matrix products take about half of an autograd SAC
update on this machine's core; the rest is the autograd engine, graph bookkeeping and small
elementwise kernels. These passes keep exactly the products autograd would run (the same GEMMs,
no recomputation) and skip everything else. `training.sac.SAC.update_autograd` is the readable
definition of the losses, and the tests hold these gradients to it.

Layouts follow the modules: `GaussianActor` layers are nn.Linear (weight [out, in]); the
`EnsembleCritic` keeps its first layer as [in, n * h1] and per-head [h1, h2] and [n, h2] weights.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from a1_core.network import LOG_STD_MAX, GaussianActor

from training.networks import EnsembleCritic

_HALF_LOG_2PI = 0.9189385332046727  # 0.5 * log(2 pi)
_relu_backward = torch.ops.aten.threshold_backward  # grad where the ReLU's output > 0, as autograd's own
_LOG_2 = 0.6931471805599453


@dataclass
class ActorPass:
    """What the backward pass needs from one actor forward pass."""

    inputs: list[torch.Tensor]  # the input of each linear layer (obs, then the hidden activations)
    mean: torch.Tensor
    raw_log_std: torch.Tensor
    log_std_min: float  # the actor's floor on the log-std

    def rows(self, start: int, stop: int | None = None) -> ActorPass:
        """The pass of the batch rows [start, stop), as views: one forward serves two batches."""
        cut = slice(start, stop)
        return ActorPass([x[cut] for x in self.inputs], self.mean[cut], self.raw_log_std[cut], self.log_std_min)


def actor_forward(actor: GaussianActor, obs: torch.Tensor) -> ActorPass:
    layers = [m for m in actor.net if isinstance(m, torch.nn.Linear)]
    inputs, x = [obs], obs
    for index, layer in enumerate(layers):
        x = torch.addmm(layer.bias, x, layer.weight.t())
        if index < len(layers) - 1:
            x = x.relu_()
            inputs.append(x)
    mean, raw = x.split(actor.action_dim, dim=-1)
    return ActorPass(inputs, mean, raw, actor.log_std_min)


def actor_backward(actor: GaussianActor, state: ActorPass, grad_out: torch.Tensor) -> list[torch.Tensor]:
    """Gradients of the actor's parameters (in `parameters()` order) for d loss / d output `grad_out`."""
    layers = [m for m in actor.net if isinstance(m, torch.nn.Linear)]
    grads: list[torch.Tensor] = []
    g = grad_out
    for index in reversed(range(len(layers))):
        x = state.inputs[index]
        grads += [g.sum(0), g.t().mm(x)]  # bias, weight (reversed below)
        if index > 0:
            g = _relu_backward(g.mm(layers[index].weight), x, 0.0)
    return grads[::-1]


@dataclass
class SampledAction:
    """A reparameterised tanh-Gaussian sample with what its gradient needs."""

    action: torch.Tensor
    log_prob: torch.Tensor  # [batch]
    log_std: torch.Tensor
    std: torch.Tensor
    noise: torch.Tensor
    mean_action: torch.Tensor  # tanh(mean)


def sample_action(state: ActorPass, noise: torch.Tensor | None = None) -> SampledAction:
    """As GaussianActor.sample, with the unit noise drawn the same way (randn_like of the means)
    unless given."""
    log_std = state.raw_log_std.clamp(state.log_std_min, LOG_STD_MAX)
    std = log_std.exp()
    noise = torch.randn_like(state.mean) if noise is None else noise
    pre = state.mean + std * noise
    action = torch.tanh(pre)
    # log N(pre; mean, std) - log(1 - tanh(pre)^2), the latter as 2 (log 2 - pre - softplus(-2 pre))
    squash = 2.0 * (_LOG_2 - pre - torch.nn.functional.softplus(-2.0 * pre))
    log_prob = (-0.5 * noise.square() - log_std - _HALF_LOG_2PI - squash).sum(-1)
    return SampledAction(action, log_prob, log_std, std, noise, torch.tanh(state.mean))


def sample_backward(
    state: ActorPass, sample: SampledAction, grad_action: torch.Tensor, grad_log_prob: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]:
    """d loss / d (mean, raw log-std) from d loss / d action and d loss / d log-prob [batch].

    pre = mean + std * noise; action = tanh(pre); d log_prob / d pre = 2 tanh(pre) (from the
    squashing term; the Gaussian term is constant in pre for fixed noise), d log_prob / d log_std
    = -1 directly; the clamp passes gradients inside its bounds (inclusive, as torch.clamp)."""
    a = sample.action
    grad_pre = grad_action * (1.0 - a * a) + grad_log_prob[:, None] * (2.0 * a)
    grad_log_std = grad_pre * sample.std * sample.noise - grad_log_prob[:, None]
    raw = state.raw_log_std
    grad_log_std = grad_log_std.mul_((raw >= state.log_std_min) & (raw <= LOG_STD_MAX))
    return grad_pre, grad_log_std


@dataclass
class CriticPass:
    x: torch.Tensor  # [batch, obs + action]
    hidden1: torch.Tensor  # [batch, n * h1]
    hidden2: list[torch.Tensor]  # per head [batch, h2]
    q: torch.Tensor  # [n, batch]


def critic_forward(critic: EnsembleCritic, obs: torch.Tensor, action: torch.Tensor) -> CriticPass:
    x = torch.cat([obs, action], dim=-1)
    hidden1 = torch.addmm(critic.b1, x, critic.w1).relu_()
    heads = hidden1.split(critic.h1, dim=-1)
    hidden2 = [torch.addmm(critic.b2[i], heads[i], critic.w2[i]).relu_() for i in range(critic.n)]
    q = torch.stack([torch.addmv(critic.b3[i], hidden2[i], critic.w3[i]) for i in range(critic.n)])
    return CriticPass(x, hidden1, hidden2, q)


def _hidden1_grad(critic: EnsembleCritic, state: CriticPass, grad_q: torch.Tensor) -> tuple[list, torch.Tensor]:
    """Per head d/d(second-layer pre-activation), and d/d(first-layer pre-activation)."""
    grad_z2 = [_relu_backward(torch.outer(grad_q[i], critic.w3[i]), state.hidden2[i], 0.0) for i in range(critic.n)]
    grad_h1 = torch.cat([grad_z2[i].mm(critic.w2[i].t()) for i in range(critic.n)], dim=-1)
    return grad_z2, _relu_backward(grad_h1, state.hidden1, 0.0)


def critic_backward(critic: EnsembleCritic, state: CriticPass, grad_q: torch.Tensor) -> list[torch.Tensor]:
    """Gradients of the critic's parameters (in `parameters()` order) for d loss / d q [n, batch]."""
    grad_z2, grad_z1 = _hidden1_grad(critic, state, grad_q)
    heads = state.hidden1.split(critic.h1, dim=-1)
    by_name = {
        "w1": state.x.t().mm(grad_z1),
        "b1": grad_z1.sum(0),
        "w3": torch.stack([state.hidden2[i].t().mv(grad_q[i]) for i in range(critic.n)]),
        "b3": grad_q.sum(1),
    }
    for i in range(critic.n):
        by_name[f"w2.{i}"] = heads[i].t().mm(grad_z2[i])
        by_name[f"b2.{i}"] = grad_z2[i].sum(0)
    return [by_name[name] for name, _ in critic.named_parameters()]


def critic_action_grad(critic: EnsembleCritic, state: CriticPass, grad_q: torch.Tensor) -> torch.Tensor:
    """d loss / d action for d loss / d q, without the critic's own parameter gradients."""
    _, grad_z1 = _hidden1_grad(critic, state, grad_q)
    return grad_z1.mm(critic.w1[-critic.action_dim :].t())
