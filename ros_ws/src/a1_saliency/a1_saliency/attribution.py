"""Integrated gradients of a policy's deterministic action, vectorised over time and path points.

The paper's saliency starts from G(x_i,t) = sum_j | (x_i,t - xhat_i,t) / p * sum_{k=1..p}
dF_j(xhat_t + k/p (x_t - xhat_t)) / dx_i,t |: the right Riemann sum of integrated gradients (p = 25
points, zero baseline xhat) of every action output F_j, made absolute per output and summed over
the 12 outputs. Here all p path points of a chunk of time steps go through the network in one
forward pass, and one batched backward pass (autograd's `is_grads_batched`) returns the
gradients of all outputs at once, where captum makes one call (p forwards and backwards) per
output. Any differentiable torch policy works: `forward_func` maps [N, D] inputs to [N, J] outputs.

`actor_saliency_g` takes the exact shortcut in `relu_ig` when the actor is the project's
two-hidden-layer ReLU MLP, and this generic path otherwise.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import cast

import torch

from a1_saliency.relu_ig import ReluMlpIntegratedGradients
from a1_saliency.saliency import IG_METHODS, PATH_POINTS

ForwardFunc = Callable[[torch.Tensor], torch.Tensor]


class IntegratedGradients:
    """Per-output integrated gradients for a batch of independent inputs (captum-like API)."""

    def __init__(self, forward_func: ForwardFunc) -> None:
        self.forward_func = forward_func

    def attribute(
        self,
        inputs: torch.Tensor,
        baselines: torch.Tensor | None = None,
        n_steps: int = PATH_POINTS,
        chunk_size: int = 512,
    ) -> torch.Tensor:
        """Attributions [J, T, D]: for each output j, (x - xhat) * mean_k dF_j/dx on the right Riemann path."""
        if inputs.ndim != 2:
            raise ValueError(f"inputs must be [time, dims], got shape {tuple(inputs.shape)}")
        if baselines is None:
            baselines = torch.zeros_like(inputs)
        if baselines.shape != inputs.shape:
            raise ValueError("baselines must have the shape of inputs")
        alphas = torch.arange(1, n_steps + 1, dtype=inputs.dtype, device=inputs.device) / n_steps
        out: list[torch.Tensor] = []
        for start in range(0, inputs.shape[0], chunk_size):
            x = inputs[start : start + chunk_size]
            xhat = baselines[start : start + chunk_size]
            delta = x - xhat
            # [p, T, D] path points, flattened so one forward pass evaluates all of them
            path = (xhat.unsqueeze(0) + alphas.view(-1, 1, 1) * delta.unsqueeze(0)).reshape(-1, x.shape[1])
            path.requires_grad_(True)
            outputs = self.forward_func(path)  # [p*T, J]
            n_out = outputs.shape[1]
            # one batched backward: grad_outputs[j] selects output j of every row
            selector = torch.eye(n_out, dtype=outputs.dtype, device=outputs.device)
            selector = selector.unsqueeze(1).expand(n_out, outputs.shape[0], n_out)
            (grads,) = torch.autograd.grad(outputs, path, grad_outputs=selector, is_grads_batched=True)
            grads = grads.view(n_out, n_steps, x.shape[0], x.shape[1]).mean(1)  # [J, T, D]
            out.append(grads * delta.unsqueeze(0))
        return torch.cat(out, dim=1)


def saliency_g(
    forward_func: ForwardFunc, inputs: torch.Tensor, n_steps: int = PATH_POINTS, chunk_size: int = 512
) -> torch.Tensor:
    """G [T, D]: the absolute integrated gradients summed over all action outputs (zero baseline)."""
    attributions = IntegratedGradients(forward_func).attribute(inputs, None, n_steps, chunk_size)
    return attributions.abs().sum(0)


def actor_saliency_g(
    actor: torch.nn.Module,
    inputs: torch.Tensor,
    n_steps: int = PATH_POINTS,
    chunk_size: int = 512,
    method: str = "auto",
) -> torch.Tensor:
    """G [T, D] for a GaussianActor-like module (`net`, `action_dim`, `deterministic`).

    method "auto" uses the exact ReLU-MLP shortcut where the architecture allows, "generic" always
    back-propagates (any differentiable policy), "relu_mlp" insists on the shortcut.
    """
    if method not in IG_METHODS:
        raise ValueError(f"method '{method}' must be one of {', '.join(IG_METHODS)}")
    fast = None
    if method != "generic":
        fast = ReluMlpIntegratedGradients.for_module(getattr(actor, "net", None), getattr(actor, "action_dim", 0))
        if fast is None and method == "relu_mlp":
            raise ValueError("the actor is not a two-hidden-layer ReLU MLP; use method 'generic'")
    parts: list[torch.Tensor] = []
    for start in range(0, inputs.shape[0], chunk_size):
        chunk = inputs[start : start + chunk_size]
        if fast is not None:
            parts.append(fast.saliency_g(chunk, None, n_steps))
        else:
            deterministic = cast(ForwardFunc, actor.deterministic)  # a method of GaussianActor-like actors
            parts.append(saliency_g(deterministic, chunk, n_steps, chunk_size).detach())
    return torch.cat(parts)
