"""Soft actor-critic with the smoothing loss, written for one CPU core.

Twin critics are one batched ensemble; the actor loss reads the critics with detached weights
(no wasted critic gradients); target networks move by a fused foreach lerp. `update` runs
the readable autograd form (`update_autograd`, the definition and the default); `update_path="manual"` opts into
hand-written backward passes (training/backprop.py), tested equal to it: the GEMMs are the same as autograd's, and
the engine's bookkeeping, which cost about a third of an update, is gone (the paper recipe uses it). The smoothing loss
c * ||mu(s_t) - q_m||^2 pulls the mapped deterministic action towards the measured (filtered)
joint positions, which keeps the targets near where the legs are and the motion smooth.

With demonstrations (`update(..., demo=batch)`), part of every batch comes from a fixed set of
scripted-controller transitions and the actor also pays a behaviour-cloning term on them, kept only where
the critics rate the demonstrated action above the actor's own (the Q-filter of Nair et al. 2018):
the demonstration holds the actor near a gait that moves forward until the critics find better.

With a mirror-symmetry weight w (`mirror_loss`, not the paper's), the actor also pays
w * ||mu(s) - Psi_a mu(Psi_s s)||^2 in joint targets (rad), summed over joints and averaged over the batch, with
gradients through both passes (Yu, Turk and Liu 2018, "Learning Symmetric and Low-Energy Locomotion"): a policy
that is its own mirror image has no side to drift to, which mirrored replay samples alone did not give
(docs/trot_mirror).
"""

from __future__ import annotations

import copy
import math
from dataclasses import asdict, dataclass
from typing import Any

import torch
import torch.nn.functional as F
from a1_core.network import GaussianActor

from training import backprop as bp
from training.mirror import SampleMirror
from training.networks import EnsembleCritic
from training.replay import Batch

UPDATE_PATHS = ("autograd", "manual")  # the readable definition, and the hand-written backward pass tested equal


@dataclass
class SACConfig:
    lr: float = 3e-4
    weight_decay: float = 1e-6
    discount: float = 0.955
    tau: float = 0.001
    batch_size: int = 128
    hidden: tuple[int, ...] = (256, 256)
    target_entropy: float = -12.0
    initial_alpha: float = 1.0
    smoothing_coef: float = 1.0
    mirror_loss: float = 0.0  # the actor's mirror-symmetry weight w (0 = off; SAC only; not the paper's)
    bc_weight: float = 0.0  # behaviour-cloning weight on demonstration samples (0 = off)
    q_filter: bool = True  # clone only where the critics prefer the demonstration
    optimizer: str = "adam"  # "adam" (weight decay as L2 in the gradient) or "adamw" (decoupled, the paper's)
    alpha_min: float = 0.0  # the temperature is kept in [alpha_min, alpha_max] (the paper: 0.001 and 5)
    alpha_max: float | None = None
    log_std_min: float = -20.0  # the actor's log-std floor (the paper: -10)
    init: str = "torch"  # "torch" (nn.Linear's default) or "paper" (small actor, He-scaled critics)
    adam_betas: tuple[float, float] = (0.9, 0.999)
    # "sac": twin critics with target networks (this file); "crossq": batch-renormalised critics and no
    # target networks (training/crossq.py); "droq": dropout and layer-norm critics with target networks, many
    # updates per environment step (training/droq.py). The rest configure those two only.
    algorithm: str = "sac"
    policy_delay: int = 1  # critic updates per actor and temperature update
    dropout: float = 0.01  # DroQ: the critics' dropout rate
    critic_hidden: tuple[int, ...] | None = None  # the critics' widths (None: as the actor's)
    renorm_momentum: float = 0.01  # batch renormalisation: the running statistics' update rate
    renorm_warmup: int = 100_000  # updates of plain batch normalisation before the running statistics correct it
    # SAC's update: "autograd" (the readable definition) or "manual" (hand-written backward passes, tested equal
    # to it and about 1.5x faster here: `make bench`, sac_vs_sb3). CrossQ and DroQ have their own (autograd).
    update_path: str = "autograd"

    def __post_init__(self) -> None:
        if self.optimizer not in ("adam", "adamw"):
            raise ValueError(f"optimizer {self.optimizer!r} is not adam or adamw")
        if self.init not in ("torch", "paper"):
            raise ValueError(f"init {self.init!r} is not torch or paper")
        if self.update_path not in UPDATE_PATHS:
            raise ValueError(f"update_path {self.update_path!r} is not one of {', '.join(UPDATE_PATHS)}")
        if self.algorithm not in ("sac", "crossq", "droq"):
            raise ValueError(f"algorithm {self.algorithm!r} is not sac, crossq or droq")
        if self.algorithm == "sac" and (self.policy_delay != 1 or self.critic_hidden not in (None, self.hidden)):
            raise ValueError(
                "policy_delay and critic_hidden are CrossQ and DroQ settings; plain SAC keeps 1 and its own"
            )
        if self.policy_delay < 1:
            raise ValueError("policy_delay must be at least 1")
        if not (math.isfinite(self.mirror_loss) and self.mirror_loss >= 0.0):
            raise ValueError(
                f"mirror_loss {self.mirror_loss} is not a finite weight >= 0: give one such as 1 (0 = off)"
            )
        if self.mirror_loss and self.algorithm != "sac":
            raise ValueError(f"mirror_loss is for SAC, not {self.algorithm}: drop --mirror-loss, or use --recipe paper")
        if self.alpha_max is not None and not 0.0 <= self.alpha_min < self.alpha_max:
            raise ValueError("the temperature bounds need 0 <= alpha_min < alpha_max")

    def to_dict(self) -> dict:
        return asdict(self)


class SAC:
    def __init__(
        self,
        obs_dim: int,
        action_lo: torch.Tensor,
        action_hi: torch.Tensor,
        config: SACConfig,
        actor_positions: tuple[int, ...] | None = None,
        mirror: SampleMirror | None = None,
    ) -> None:
        """`obs_dim` values are observed and stored; the critics read them all, the actor those at
        `actor_positions` (all of them when None): an asymmetric actor-critic, whose critics may see states
        the deployed policy never does. `mirror` (of the stored observations) serves the mirror-symmetry loss."""
        if config.mirror_loss and mirror is None:
            raise ValueError("mirror_loss needs the mirror of the observations: pass mirror=SampleMirror(...)")
        self.config = config
        self.mirror = mirror if config.mirror_loss else None
        self._actor_index = None if actor_positions is None else torch.tensor(actor_positions, dtype=torch.long)
        actor_dim = obs_dim if actor_positions is None else len(actor_positions)
        self.actor = GaussianActor(actor_dim, config.hidden, log_std_min=config.log_std_min)
        self.critic = EnsembleCritic(obs_dim, 12, config.hidden)
        if config.init == "paper":
            paper_initialisation(self.actor, self.critic)
        self.critic_target = copy.deepcopy(self.critic).requires_grad_(False)
        self.log_alpha = torch.tensor(float(torch.log(torch.tensor(config.initial_alpha))), requires_grad=True)
        opt: dict[str, Any] = {
            "lr": config.lr,
            "weight_decay": config.weight_decay,
            "betas": config.adam_betas,
            "fused": True,
        }
        optimiser = torch.optim.AdamW if config.optimizer == "adamw" else torch.optim.Adam
        self.actor_opt = optimiser(self.actor.parameters(), **opt)
        self.critic_opt = optimiser(self.critic.parameters(), **opt)
        self.alpha_opt = torch.optim.Adam([self.log_alpha], lr=config.lr, fused=True)
        self.action_lo = action_lo.float()
        self.action_span = (action_hi - action_lo).float()
        self._critic_params: list[torch.Tensor] = list(self.critic.parameters())
        self._actor_params: list[torch.Tensor] = list(self.actor.parameters())
        self._target_params: list[torch.Tensor] = list(self.critic_target.parameters())
        self.updates = 0

    def actor_obs(self, obs: torch.Tensor) -> torch.Tensor:
        """The actor's inputs out of observed values."""
        return obs if self._actor_index is None else obs.index_select(-1, self._actor_index)

    def update(self, batch: Batch, actor: bool = True, demo: Batch | None = None) -> dict[str, torch.Tensor]:
        """One gradient step on critics, actor and temperature (critics only with `actor=False`, to
        evaluate a demonstration-initialised actor before it moves); `demo` samples join the batch and
        carry the behaviour-cloning term. Returns detached losses.

        `update_path` chooses the form: `update_autograd` (the readable definition) or the hand-written
        backward passes (training/backprop.py), equal to it: same losses, same order (critics first, then
        the actor against the updated critics, then the temperature), same noise draws."""
        if self.config.update_path == "autograd":
            return self.update_autograd(batch, actor, demo)
        with torch.no_grad():
            return self._update_manual(batch, actor, demo)

    def _update_manual(self, batch: Batch, actor: bool, demo: Batch | None) -> dict[str, torch.Tensor]:
        cfg = self.config
        demo_count = 0 if demo is None else len(demo.reward)
        if demo is not None:
            batch = Batch.concat(batch, demo)
        n = len(batch.reward)
        alpha = self.log_alpha.exp()
        # one actor pass serves the next observations (target), the observations (actor loss) and, with the
        # symmetry loss, their mirror images: the critic step in between leaves the actor alone; the noise is
        # drawn in autograd's order
        noise_next = torch.randn(n, self.actor.action_dim)
        noise = torch.randn(n, self.actor.action_dim) if actor else None
        inputs = [batch.next_obs, *([batch.obs] if actor else [])]
        if actor and self.mirror is not None:  # the mirror images of the observations, for the symmetry loss
            inputs.append(self.mirror.observations(batch.obs))
        stacked = bp.actor_forward(self.actor, self.actor_obs(torch.cat(inputs)))
        following = bp.sample_action(stacked.rows(0, n), noise_next)
        q_next = bp.critic_forward(self.critic_target, batch.next_obs, following.action).q.min(0).values
        target = batch.reward + cfg.discount * (1.0 - batch.done) * (q_next - alpha * following.log_prob)
        critic_pass = bp.critic_forward(self.critic, batch.obs, batch.action)
        error = critic_pass.q - target
        critic_loss = error.square().mean(1).sum()
        self._step(
            self.critic_opt, self._critic_params, bp.critic_backward(self.critic, critic_pass, error * (2.0 / n))
        )
        if not actor:
            self._update_targets()
            return {"critic_loss": critic_loss}

        actor_pass = stacked.rows(n, 2 * n)
        sample = bp.sample_action(actor_pass, noise)
        q_pass = bp.critic_forward(self.critic, batch.obs, sample.action)
        q_pi, head = q_pass.q.min(0)
        grad_q = torch.zeros_like(q_pass.q).scatter_(0, head[None], -1.0 / n)
        grad_action = bp.critic_action_grad(self.critic, q_pass, grad_q)
        grad_pre, grad_log_std = bp.sample_backward(actor_pass, sample, grad_action, (alpha / n).expand(n))
        mean_action = sample.mean_action
        half_span = 0.5 * self.action_span
        offset = self.action_lo + (mean_action + 1.0) * half_span - batch.joint_position
        smoothing = offset.square().sum(-1).mean()
        grad_mean_action = offset * half_span * (2.0 * cfg.smoothing_coef / n)
        actor_loss = (alpha * sample.log_prob - q_pi).mean() + cfg.smoothing_coef * smoothing
        extra_stats: dict[str, torch.Tensor] = {}
        if demo_count and cfg.bc_weight > 0.0:
            obs, demo_action = batch.obs[-demo_count:], batch.action[-demo_count:]
            own = mean_action[-demo_count:]
            keep = self._q_filter(obs, demo_action, own)
            scaled = (own - demo_action) * half_span
            bc = (keep * scaled.square().sum(-1)).mean()
            grad_mean_action[-demo_count:] += (scaled * half_span) * (keep * (2.0 * cfg.bc_weight / demo_count))[
                :, None
            ]
            actor_loss = actor_loss + cfg.bc_weight * bc
            extra_stats = {"bc": bc, "bc_kept": keep.mean()}
        grad_mirrored_rows = None
        if self.mirror is not None:
            # d/d mu(s) = 2w/n D half_span; d/d mu(Psi s) = -Psi^T of it = -Psi of it (the mirror is its own
            # transpose); the mirrored pass's log-stds are not in the loss
            mirrored_mean = torch.tanh(stacked.rows(2 * n).mean)
            difference = (mean_action - self.mirror.joints(mirrored_mean)) * half_span
            symmetry = difference.square().sum(-1).mean()
            grad_own = difference * half_span * (2.0 * cfg.mirror_loss / n)
            grad_mean_action = grad_mean_action + grad_own
            grad_mirrored = -self.mirror.joints(grad_own) * (1.0 - mirrored_mean.square())
            grad_mirrored_rows = torch.cat([grad_mirrored, torch.zeros_like(grad_mirrored)], dim=-1)
            actor_loss = actor_loss + cfg.mirror_loss * symmetry
            extra_stats["symmetry"] = symmetry
        grad_mean = grad_pre + grad_mean_action * (1.0 - mean_action.square())
        grad_rows = torch.cat([grad_mean, grad_log_std], dim=-1)
        if grad_mirrored_rows is not None:  # the mirrored rows follow the observations' in the stacked pass
            grad_rows = torch.cat([grad_rows, grad_mirrored_rows])
        grads = bp.actor_backward(self.actor, stacked.rows(n), grad_rows)
        self._step(self.actor_opt, self._actor_params, grads)

        log_prob = sample.log_prob
        alpha_grad = -(log_prob + cfg.target_entropy).mean()  # of -(log_alpha (logp + H)).mean()
        self._step(self.alpha_opt, [self.log_alpha], [alpha_grad])
        self._clip_temperature()
        self._update_targets()
        self.updates += 1
        return {
            "critic_loss": critic_loss,
            "actor_loss": actor_loss,
            "smoothing": smoothing,
            "alpha": alpha,
            "entropy": -log_prob.mean(),
            **extra_stats,
        }

    def _q_filter(self, obs: torch.Tensor, demo_action: torch.Tensor, own: torch.Tensor) -> torch.Tensor:
        """1 where the critics rate the demonstrated action above the actor's own (all 1 when off)."""
        if not self.config.q_filter:
            return torch.ones(len(obs))
        with torch.no_grad():
            q = self.critic(torch.cat([obs, obs]), torch.cat([demo_action, own])).min(0).values
        return (q[: len(obs)] > q[len(obs) :]).float()

    def _clip_temperature(self) -> None:
        clip_temperature(self.log_alpha, self.config)

    @staticmethod
    def _step(optimiser: torch.optim.Optimizer, params: list[torch.Tensor], grads: list[torch.Tensor]) -> None:
        """Adam's fused kernel on the optimiser's own state (so checkpoints are unchanged), without the
        Optimizer.step wrapper, which costs as much as the kernel at these sizes; the first step, which
        creates the state, goes through the wrapper."""
        for param, grad in zip(params, grads, strict=True):
            param.grad = grad
        state = optimiser.state
        if any(p not in state for p in params):
            optimiser.step()
            return
        group = optimiser.param_groups[0]
        beta1, beta2 = group["betas"]
        steps = [state[p]["step"] for p in params]
        torch._foreach_add_(steps, 1)
        kernel = torch._fused_adamw_ if isinstance(optimiser, torch.optim.AdamW) else torch._fused_adam_
        kernel(
            params,
            grads,
            [state[p]["exp_avg"] for p in params],
            [state[p]["exp_avg_sq"] for p in params],
            [],
            steps,
            amsgrad=False,
            lr=group["lr"],
            beta1=beta1,
            beta2=beta2,
            weight_decay=group["weight_decay"],
            eps=group["eps"],
            maximize=False,
        )

    def update_autograd(self, batch: Batch, actor: bool = True, demo: Batch | None = None) -> dict[str, torch.Tensor]:
        """`update` written with autograd: the definition the hand-written gradients are tested against."""
        cfg = self.config
        demo_count = 0 if demo is None else len(demo.reward)
        if demo is not None:
            batch = Batch.concat(batch, demo)
        alpha = self.log_alpha.exp().detach()
        with torch.no_grad():
            next_action, next_logp, _ = self.actor.sample(self.actor_obs(batch.next_obs))
            q_next = self.critic_target(batch.next_obs, next_action).min(0).values - alpha * next_logp
            target = batch.reward + cfg.discount * (1.0 - batch.done) * q_next
        q = self.critic(batch.obs, batch.action)
        critic_loss = F.mse_loss(q, target.expand_as(q), reduction="none").mean(1).sum()
        self.critic_opt.zero_grad(set_to_none=True)
        critic_loss.backward()
        self.critic_opt.step()
        if not actor:
            self._update_targets()
            return {"critic_loss": critic_loss.detach()}

        action, logp, mean_action = self.actor.sample(self.actor_obs(batch.obs))
        q_pi = self.critic(batch.obs, action, detach_params=True).min(0).values
        targets = self.action_lo + (mean_action + 1.0) * 0.5 * self.action_span
        smoothing = ((targets - batch.joint_position) ** 2).sum(-1).mean()
        actor_loss = (alpha * logp - q_pi).mean() + cfg.smoothing_coef * smoothing
        extra_stats: dict[str, torch.Tensor] = {}
        if demo_count and cfg.bc_weight > 0.0:
            bc, kept = self._behaviour_cloning(batch, mean_action, demo_count)
            actor_loss = actor_loss + cfg.bc_weight * bc
            extra_stats = {"bc": bc.detach(), "bc_kept": kept}
        if self.mirror is not None:
            symmetry = self._mirror_symmetry(batch.obs, mean_action)
            actor_loss = actor_loss + cfg.mirror_loss * symmetry
            extra_stats["symmetry"] = symmetry.detach()
        self.actor_opt.zero_grad(set_to_none=True)
        actor_loss.backward()
        self.actor_opt.step()

        alpha_loss = -(self.log_alpha * (logp.detach() + cfg.target_entropy)).mean()
        self.alpha_opt.zero_grad(set_to_none=True)
        alpha_loss.backward()
        self.alpha_opt.step()
        self._clip_temperature()

        self._update_targets()
        self.updates += 1
        return {
            "critic_loss": critic_loss.detach(),
            "actor_loss": actor_loss.detach(),
            "smoothing": smoothing.detach(),
            "alpha": alpha,
            "entropy": -logp.detach().mean(),
            **extra_stats,
        }

    def _behaviour_cloning(
        self, batch: Batch, mean_action: torch.Tensor, demo_count: int
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Squared distance of the deterministic action from the demonstrated one on the last
        `demo_count` samples, where the critics prefer the demonstration; and the share kept.

        Measured in joint targets (rad), the smoothing loss's units: in action units a hip pitch
        (range 5.2 rad) would weigh 7x less than in the smoothing loss, which then pulls every
        demonstrated stride back towards the measured joint positions."""
        obs, demo_action = batch.obs[-demo_count:], batch.action[-demo_count:]
        own = mean_action[-demo_count:]
        keep = self._q_filter(obs, demo_action, own.detach())
        error = (((own - demo_action) * (0.5 * self.action_span)) ** 2).sum(-1)
        return (keep * error).mean(), keep.mean()

    def _mirror_symmetry(self, obs: torch.Tensor, mean_action: torch.Tensor) -> torch.Tensor:
        """Mean over the batch of ||mu(s) - Psi_a mu(Psi_s s)||^2 in joint targets (rad): how far the policy is
        from its own mirror image, with gradients through both actions."""
        assert self.mirror is not None
        mirrored = self.actor.deterministic(self.actor_obs(self.mirror.observations(obs)))
        difference = (mean_action - self.mirror.joints(mirrored)) * (0.5 * self.action_span)
        return difference.square().sum(-1).mean()

    def _update_targets(self) -> None:
        """Target critics move towards the critics by the soft-update rate tau."""
        with torch.no_grad():
            torch._foreach_lerp_(self._target_params, self._critic_params, self.config.tau)

    def state_dict(self) -> dict:
        return {**learner_state(self), "critic_target": self.critic_target.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        load_learner_state(self, state)
        self.critic_target.load_state_dict(state["critic_target"])


def clip_temperature(log_alpha: torch.Tensor, config: SACConfig) -> None:
    """Keep alpha in the configured [alpha_min, alpha_max] (a no-op without bounds)."""
    low = math.log(config.alpha_min) if config.alpha_min > 0.0 else -math.inf
    high = math.log(config.alpha_max) if config.alpha_max is not None else math.inf
    if low > -math.inf or high < math.inf:
        with torch.no_grad():
            log_alpha.clamp_(low, high)


def learner_state(agent: Any) -> dict:
    """What every soft actor-critic learner here checkpoints: networks, optimisers, temperature, update count
    (a learner with target critics adds them)."""
    return {
        "actor": agent.actor.state_dict(),
        "critic": agent.critic.state_dict(),
        "log_alpha": agent.log_alpha.detach().clone(),
        "actor_opt": agent.actor_opt.state_dict(),
        "critic_opt": agent.critic_opt.state_dict(),
        "alpha_opt": agent.alpha_opt.state_dict(),
        "updates": agent.updates,
    }


def load_learner_state(agent: Any, state: dict) -> None:
    """The inverse of `learner_state`."""
    agent.actor.load_state_dict(state["actor"])
    agent.critic.load_state_dict(state["critic"])
    with torch.no_grad():
        agent.log_alpha.copy_(state["log_alpha"])
    agent.actor_opt.load_state_dict(state["actor_opt"])
    agent.critic_opt.load_state_dict(state["critic_opt"])
    agent.alpha_opt.load_state_dict(state["alpha_opt"])
    agent.updates = int(state["updates"])


def _truncated(weight: torch.Tensor, std: float) -> None:
    """A truncated normal cut at two standard deviations, the authors' initialiser."""
    torch.nn.init.trunc_normal_(weight, std=std, a=-2.0 * std, b=2.0 * std)


def paper_actor_initialisation(actor: GaussianActor) -> None:
    """The authors' actor initialisation: standard deviations 0.1, 0.1 and 0.01 by layer (so the first
    actions sit near the middle of the joint ranges with log-stds near 0); biases zero."""
    with torch.no_grad():
        linears = [m for m in actor.net if isinstance(m, torch.nn.Linear)]
        stds = [0.1] * (len(linears) - 1) + [0.01]
        for layer, std in zip(linears, stds, strict=True):
            _truncated(layer.weight, std)
            layer.bias.zero_()


def paper_initialisation(actor: GaussianActor, critic: EnsembleCritic) -> None:
    """The authors' initialisation: the actor's (paper_actor_initialisation) and sqrt(2 / fan_in) for
    the critics' weights; all biases zero."""
    paper_actor_initialisation(actor)
    with torch.no_grad():
        for weight in [critic.w1, *critic.w2]:
            _truncated(weight, math.sqrt(2.0 / weight.shape[0]))  # stored [in, out]
        _truncated(critic.w3, math.sqrt(2.0 / critic.w3.shape[1]))  # [heads, in]
        for bias in [critic.b1, *critic.b2, critic.b3]:
            bias.zero_()
