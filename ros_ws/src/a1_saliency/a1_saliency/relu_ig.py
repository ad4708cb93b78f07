"""Exact integrated gradients for the project's actor shape: tanh(W3 relu(W2 relu(W1 x + b1) + b2) + b3).

The generic path (`attribution.IntegratedGradients`) back-propagates every one of the 12 outputs
at every one of the p path points. For this network the same right Riemann sum can be had with
far less work, exactly (not approximately), because the path is a straight line:

- Layer 1 pre-activations are affine in the path coordinate alpha, so each first-layer unit
  switches on or off at most once along the path: it has a constant state, or a prefix of the
  path points in one state and the rest in the other.
- Layer 2 units switch only a few times between neighbouring path points (about 4 of 256 for the
  shipped policies), so its masks are described by a short list of switching events.

With s_jk = 1 - tanh^2(mu_jk) and B_k = (W3 o d2_k) W2 (the Jacobian of the means with respect to
the first hidden layer at path point k), the summed gradient is
    sum_k dF_j/dx = [sum_k s_jk B_k[j] o d1_k] W1.
Units with a constant layer-1 state take the dense term (W3 o s^T d2) W2 masked by their state;
units that switch take a prefix sum over path points, which the layer-2 events turn into one small
batched matrix product. Every intermediate is float64 when the inputs are; the result equals the
generic path to rounding (tested against it and against captum).
"""

from __future__ import annotations

import torch
from torch import nn

from a1_saliency.saliency import PATH_POINTS


class ReluMlpIntegratedGradients:
    """Per-input saliency G [T, D] (sum over outputs of |IG|) for a two-hidden-layer ReLU MLP with tanh."""

    def __init__(self, linears: list[nn.Linear], n_outputs: int) -> None:
        if len(linears) != 3:
            raise ValueError("the fast path needs exactly two hidden layers")
        first, second, last = linears
        self.w1, self.b1 = first.weight, first.bias
        self.w2, self.b2 = second.weight, second.bias
        self.w3, self.b3 = last.weight[:n_outputs], last.bias[:n_outputs]

    @classmethod
    def for_module(cls, net: nn.Module | None, n_outputs: int) -> ReluMlpIntegratedGradients | None:
        """The fast path for `net` if it is Sequential(Linear, ReLU, Linear, ReLU, Linear), else None."""
        if not isinstance(net, nn.Sequential) or len(net) != 5:
            return None
        kinds = [nn.Linear, nn.ReLU, nn.Linear, nn.ReLU, nn.Linear]
        if not all(type(m) is k for m, k in zip(net, kinds, strict=True)):
            return None
        linears = [m for m in net if isinstance(m, nn.Linear)]
        if any(m.bias is None for m in linears):
            return None
        return cls(linears, n_outputs)

    @torch.no_grad()
    def saliency_g(
        self, inputs: torch.Tensor, baselines: torch.Tensor | None = None, n_steps: int = PATH_POINTS
    ) -> torch.Tensor:
        """G [T, D] = sum_j |(x - xhat) / p * sum_{k=1..p} dF_j(xhat + k/p (x - xhat)) / dx|."""
        x = inputs
        xhat = torch.zeros_like(x) if baselines is None else baselines
        dtype, p = x.dtype, n_steps
        w1, b1, w2, b2, w3, b3 = (t.to(dtype) for t in (self.w1, self.b1, self.w2, self.b2, self.w3, self.b3))
        n_time, h1, n_out = x.shape[0], w1.shape[0], w3.shape[0]
        delta = x - xhat
        alphas = torch.arange(1, p + 1, dtype=dtype, device=x.device) / p
        # layer 1 along the path: z1_k = alpha_k (W1 delta) + (W1 xhat + b1)
        z1 = alphas.view(1, p, 1) * (delta @ w1.T).unsqueeze(1) + torch.addmm(b1, xhat, w1.T).unsqueeze(1)
        d1 = z1 > 0
        z2 = torch.addmm(b2, z1.clamp_min(0).reshape(-1, h1), w2.T).view(n_time, p, -1)
        d2 = z2 > 0
        mu = torch.addmm(b3, z2.clamp_min(0).reshape(n_time * p, -1), w3.T).view(n_time, p, n_out)
        s = 1 - torch.tanh(mu) ** 2  # dtanh at each path point, [T, p, J]
        d2f = d2.to(dtype)

        # dense part: sum_k s_jk B_k for all layer-1 units, and B_1 for the prefix sums below
        dense = torch.cat([torch.bmm(s.transpose(1, 2), d2f) * w3, w3 * d2f[:, :1]], 1)
        dense = (dense.reshape(-1, w2.shape[0]) @ w2).view(n_time, 2 * n_out, h1)
        v_full, b_first = dense[:, :n_out], dense[:, n_out:]
        final = d1[:, -1]
        v = v_full * final.unsqueeze(1)
        sign = d1[:, 0].to(dtype) - final.to(dtype)  # +1 on then off, -1 off then on, 0 constant
        if bool(sign.any()):
            v = v + self._switching_units(s, d2, d2f, d1, final, sign, b_first, w2, w3)
        attributions = (v @ w1) * delta.unsqueeze(1) / p  # [T, J, D]
        return attributions.abs().sum(1)

    @staticmethod
    def _switching_units(s, d2, d2f, d1, final, sign, b_first, w2, w3) -> torch.Tensor:
        """Correction for layer-1 units that switch along the path: sign * sum_{k<=l} s_k B_k."""
        n_time, p, n_out = s.shape
        h1 = d1.shape[2]
        dtype = s.dtype
        lead = (d1 != final.unsqueeze(1)).sum(1)  # l: the leading path points in the initial state
        # S[:, l] = sum_{k<=l} s_k (S[:, 0] = 0)
        cum = torch.cat([s.new_zeros(n_time, 1, n_out), torch.cumsum(s, 1)], 1)
        # layer-2 switching events: unit m changes at point k' (1-based, 2..p) by sigma = +-1
        changed = d2[:, 1:] != d2[:, :-1]
        ev_t, ev_i, ev_m = changed.nonzero(as_tuple=True)
        counts = torch.bincount(ev_t, minlength=n_time)
        width = int(counts.max()) if len(ev_t) else 0
        slot = torch.arange(len(ev_t), device=s.device) - (torch.cumsum(counts, 0) - counts)[ev_t]
        ev_k = torch.full((n_time, width), p + 1, dtype=torch.long, device=s.device)  # padding: never <= l
        ev_unit = torch.zeros((n_time, width), dtype=torch.long, device=s.device)
        ev_sigma = torch.zeros((n_time, width), dtype=dtype, device=s.device)
        ev_k[ev_t, slot] = ev_i + 2
        ev_unit[ev_t, slot] = ev_m
        ev_sigma[ev_t, slot] = d2f[ev_t, ev_i + 1, ev_m] - d2f[ev_t, ev_i, ev_m]
        # M[t, n, e] = [k'_e <= l_tn] W2[m_e, n]; sigma_e goes with the right-hand factor
        m = w2[ev_unit].transpose(1, 2).masked_fill_(ev_k.unsqueeze(1) > lead.unsqueeze(2), 0.0)
        w3_events = w3.T[ev_unit] * ev_sigma.unsqueeze(-1)  # [T, E, J]
        cum_before = torch.gather(cum, 1, (ev_k - 1).clamp(max=p).unsqueeze(-1).expand(n_time, width, n_out))
        r = torch.bmm(m, torch.cat([w3_events, w3_events * cum_before], 2))  # [T, H1, 2J]
        cum_lead = torch.gather(cum, 1, lead.unsqueeze(-1).expand(n_time, h1, n_out))
        prefix = cum_lead * (b_first.transpose(1, 2) + r[..., :n_out]) - r[..., n_out:]
        return (sign.unsqueeze(-1) * prefix).transpose(1, 2)
