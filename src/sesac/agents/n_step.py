"""n-step returns for the SAC target, summed when a batch is drawn (``SACConfig.n_step``).

The critics' target of a transition at step t of its episode becomes

    y = sum_{k<m} gamma^k r_{t+k} + gamma^m (1 - d) (min Q'(s_{t+m}, a') - alpha log pi(a'|s_{t+m})),

with a' drawn from the policy at s_{t+m}. The window stops early: m <= N is the first k at which
step t+k-1 ended the episode (a termination, d = 1) or at which no stored step follows (the
episode's last step was a truncation, or the episode is still being written: d = 0 and the
target bootstraps from the last frame stored). N = 1 is the 1-step target.

The sums are taken when a batch is drawn, from the per-step rewards and terminations as the
buffer stores them or, for a relabeling learner, as :class:`~sesac.agents.relabel.Relabeler`
judges them under the criterion in force: a curriculum level-up that judges a step again changes
every window that holds it, and where a judgement now ends the episode, the window ends there.

The entropy term is taken at s_{t+m} only, as Stable-Baselines3's and Acme's n-step returns do:
the steps inside the window earn no entropy bonus. The rewards r_{t+1} .. r_{t+m-1} were earned
by the actions the behaviour policy took then, not by the current policy; there is no off-policy
correction (no importance weights, no Retrace), so with N > 1 the target is biased toward the
behaviour policy's returns, more so for older transitions.

The functions work on numpy arrays and, with ``xp=jax.numpy``, inside the jitted update: the
buffer's arrays (:class:`~sesac.agents.buffers.BufferArrays`) are read as
:func:`~sesac.agents.buffers.gather_transitions` reads them, with their ``valid`` flags telling
where an episode's stored steps end (its last slot holds a frame only).
"""

from __future__ import annotations

import numpy as np

from sesac.agents.buffers import BufferArrays, Transitions, gather_transitions


def window_slots(slots, n_step: int, capacity: int, xp=np):
    """The ring slots of the ``n_step`` steps from each of ``slots``: shape (B, n_step)."""
    return (slots[:, None] + xp.arange(n_step)) % capacity


def n_step_returns(rewards, terminations, stored, gamma: float, xp=np):
    """(returns, discounts, terminations, lengths) of windows of N steps.

    ``rewards[b, k]`` and ``terminations[b, k]`` (bool) are those of step t+k of window b;
    ``stored[b, k]`` whether step t+k is a stored step of the same episode (column 0, the
    sampled step itself, is taken as stored). A window counts steps up to and including its
    first termination and stops before its first step not stored. Returns, per window: the
    discounted sum of the rewards it counts, gamma^m, whether its last counted step terminated,
    and m.
    """
    n = rewards.shape[1]
    # Step k counts when step k-1 counted and did not terminate and step k is stored.
    goes_on = xp.concatenate([xp.ones_like(stored[:, :1]), stored[:, 1:] & ~terminations[:, :-1]], axis=1)
    counted = xp.cumprod(goes_on.astype(xp.int32), axis=1) > 0
    powers = (float(gamma) ** np.arange(n + 1)).astype(np.float32)  # gamma^0 .. gamma^N
    # where, not a product: a reward beyond the episode may be anything (a stale slot, NaN).
    returns = xp.sum(xp.where(counted, xp.asarray(powers[:n]) * rewards, 0.0), axis=1)
    lengths = xp.sum(counted.astype(xp.int32), axis=1)
    done = xp.any(counted & terminations, axis=1)
    return returns.astype(xp.float32), xp.asarray(powers)[lengths], done, lengths


def gather_n_step(arrays: BufferArrays, slots, window: int, n_step: int, gamma: float, relabeler=None, criterion=None,
                  xp=np) -> Transitions:
    """The transitions starting at ``slots`` with n-step targets: ``rewards`` the discounted sums,
    ``next_obs`` the window of s_{t+m}, ``terminations`` whether the sum ended at a termination
    and ``discounts`` gamma^m; with ``relabeler``, the steps judged under ``criterion`` first
    (rewards in the learner's scale, as :func:`sesac.agents.sac.gather_batch` judges them)."""
    if arrays.valid is None:
        raise ValueError("n-step returns need the buffer's valid flags (BufferArrays.valid)")
    capacity = arrays.frames.shape[0]
    batch = gather_transitions(arrays, slots, window, xp)  # obs and actions: those of step t
    steps = window_slots(slots, n_step, capacity, xp)
    if relabeler is None:
        rewards, terminated = arrays.rewards[steps], arrays.terminations[steps]
    else:
        history, valid = relabeler.gather(arrays.relabel, arrays.pos, steps.reshape(-1), xp)
        rewards, terminated = relabeler.judge(history, valid, criterion, xp, scaled=True)
        rewards, terminated = rewards.reshape(steps.shape), terminated.reshape(steps.shape)
    returns, discounts, done, lengths = n_step_returns(
        rewards.astype(xp.float32), terminated.astype(bool), arrays.valid[steps], gamma, xp)
    # The window of s_{t+m}, padded at the episode's start as gather_transitions pads.
    t = arrays.pos[slots]
    k = xp.maximum((t + lengths)[:, None] + xp.arange(-window + 1, 1), 0)
    next_obs = arrays.frames[(slots[:, None] - t[:, None] + k) % capacity]
    return batch._replace(rewards=returns, next_obs=next_obs, terminations=done.astype(xp.float32),
                          discounts=discounts)
