"""Batched inverse kinematics with pytorch-kinematics' ``PseudoInverseIK``.

Every target gets several starts: the seed (the arm's current joints), perturbations of it,
and uniform samples inside the joint limits (deterministic, from a seeded generator). Among
the starts that converged, the one nearest the previous waypoint's answer is kept, so a
sequence of waypoints yields a continuous joint path. Joint limits are enforced: an answer
outside them is not a solution, and neither is one the caller's ``admissible`` check refuses
(the engine passes "the arm clears the table", so the redundant arm's elbow-up answers are
chosen over those that reach the pose through the table). Waypoints no start reached, but
some came near, get a second round with more starts (their neighbours' answers and fresh
samples).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytorch_kinematics as pk
import torch

from .model import DTYPE, Arm

POS_TOL = 1e-3   # m
ROT_TOL = 1e-2   # rad
RESCUE_ERR = 0.05   # m (+ 0.1 x rad): a missed target this near gets a second round of starts


@dataclass(frozen=True, eq=False)
class IKResult:
    q: np.ndarray          # (N,7) chosen joint vectors
    ok: np.ndarray         # (N,) converged within tolerance and inside the limits
    pos_err: np.ndarray    # (N,) m, measured by FK of q
    rot_err: np.ndarray    # (N,) rad
    blocked: np.ndarray | None = None   # (N,) not ok, though some answer reached it: ``admissible`` refused them all


def pose_errors(arm: Arm, q: np.ndarray, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position (m) and rotation (rad) distance of FK(q) from the targets."""
    T = arm.fk(q)
    pos = np.linalg.norm(T[:, :3, 3] - targets[:, :3, 3], axis=1)
    rel = np.einsum("nji,njk->nik", targets[:, :3, :3], T[:, :3, :3])
    cos = (np.trace(rel, axis1=1, axis2=2) - 1) / 2
    skew = rel - np.transpose(rel, (0, 2, 1))
    sin = np.linalg.norm(np.stack([skew[:, 2, 1], skew[:, 0, 2], skew[:, 1, 0]], axis=1), axis=1) / 2
    return pos, np.arctan2(sin, cos)  # the rotation angle, accurate near zero (arccos is not)


def _starts(arm: Arm, n: int, seed: np.ndarray | None, retries: int, gen: torch.Generator) -> torch.Tensor:
    low = torch.as_tensor(arm.low, dtype=DTYPE)
    high = torch.as_tensor(arm.high, dtype=DTYPE)
    uniform = low + torch.rand((n, retries, 7), generator=gen, dtype=DTYPE) * (high - low)
    if seed is None:
        return uniform
    s = torch.as_tensor(np.broadcast_to(seed, (n, 7)).copy(), dtype=DTYPE)
    k = min(retries, max(1, retries // 3))
    near = s[:, None, :] + 0.25 * torch.randn((n, k, 7), generator=gen, dtype=DTYPE)
    near[:, 0] = s
    near = torch.minimum(torch.maximum(near, low), high)
    return torch.cat([near, uniform[:, k:]], dim=1)


def _run(arm: Arm, targets: np.ndarray, starts: torch.Tensor, max_iterations: int, early: bool,
         admissible=None):
    """Candidates (N,R,7), their validity (N,R), error (N,R) and which targets (N,) some
    candidate reached at all, for per-target starts; ``admissible`` (M,7) -> (M,) bool, when
    given, also decides validity."""
    limits = torch.as_tensor(np.stack([arm.low, arm.high], axis=1), dtype=DTYPE)
    solver = pk.PseudoInverseIK(arm.chain, retry_configs=starts[0], joint_limits=limits,
                                max_iterations=max_iterations, pos_tolerance=POS_TOL,
                                rot_tolerance=ROT_TOL, early_stopping_any_converged=early,
                                early_stopping_no_improvement=None if not early else "any")
    solver.initial_config = starts  # one set of starts per target
    goal = pk.Transform3d(matrix=torch.as_tensor(targets, dtype=DTYPE), dtype=DTYPE)
    sol = solver.solve(goal)
    cand = sol.solutions.detach().numpy()
    inside = np.all((cand >= arm.low - 1e-9) & (cand <= arm.high + 1e-9), axis=-1)
    good = sol.converged.numpy() & inside
    reached = good.any(axis=1)
    if admissible is not None and good.any():
        flat = good.reshape(-1).copy()
        idx = np.flatnonzero(flat)
        flat[idx] = np.asarray(admissible(cand.reshape(-1, cand.shape[-1])[idx]), dtype=bool)
        good = flat.reshape(good.shape)
    err = sol.err_pos.numpy() + sol.err_rot.numpy() * 0.1
    return cand, good, err, reached


def _pick(cand, good, err, seed, continuous: bool) -> tuple[np.ndarray, np.ndarray]:
    n = len(cand)
    chosen = np.empty((n, cand.shape[-1]))
    found = good.any(axis=1)
    prev = None if seed is None else np.asarray(seed, dtype=float)
    for i in range(n):
        if found[i]:
            idx = np.flatnonzero(good[i])
            pick = idx[np.argmin(np.abs(cand[i, idx] - prev).sum(axis=1))] if prev is not None else idx[np.argmin(err[i, idx])]
        else:
            pick = int(np.argmin(err[i]))
        chosen[i] = cand[i, pick]
        if continuous:
            prev = chosen[i]
    return chosen, found


def _rescue(arm: Arm, targets, cand, good, err, reached, chosen, found, seed, retries, max_iterations, gen,
            admissible):
    """A second round for the targets no start reached but some came near (best error under
    ``RESCUE_ERR``, or reached only through the table): the neighbouring waypoints' answers
    (and the seed) jittered, and 3 x ``retries`` fresh uniform samples; merged into the pool.
    A target every start ended far from is out of the arm's reach: no second round."""
    miss = np.flatnonzero(~found & ((err.min(axis=1) < RESCUE_ERR) | reached))
    if not len(miss):
        return cand, good, err, reached
    n = len(targets)
    low, high = torch.as_tensor(arm.low, dtype=DTYPE), torch.as_tensor(arm.high, dtype=DTYPE)
    near = []
    for i in miss:
        ref = [chosen[j] for j in (i - 1, i + 1) if 0 <= j < n and found[j]]
        if seed is not None:
            ref.append(np.asarray(seed, dtype=float))
        ref = (ref + [chosen[i]])[:3]
        while len(ref) < 3:
            ref.append(ref[-1])
        near.append(np.stack(ref))
    base = torch.as_tensor(np.stack(near), dtype=DTYPE)                         # (M,3,7)
    jitter = base + 0.3 * torch.randn(base.shape, generator=gen, dtype=DTYPE)
    uniform = low + torch.rand((len(miss), 3 * retries, 7), generator=gen, dtype=DTYPE) * (high - low)
    starts = torch.minimum(torch.maximum(torch.cat([base, jitter, uniform], dim=1), low), high)
    c2, g2, e2, r2 = _run(arm, targets[miss], starts, max_iterations, early=True, admissible=admissible)
    reached = reached.copy()
    reached[miss] |= r2
    r = c2.shape[1]
    pad_c = np.repeat(cand[:, :1], r, axis=1)                                   # placeholders elsewhere
    pad_g = np.zeros((n, r), dtype=bool)
    pad_e = np.full((n, r), np.inf)
    pad_c[miss], pad_g[miss], pad_e[miss] = c2, g2, e2
    return (np.concatenate([cand, pad_c], axis=1), np.concatenate([good, pad_g], axis=1),
            np.concatenate([err, pad_e], axis=1), reached)


def solve(arm: Arm, targets: np.ndarray, seed: np.ndarray | None = None, *, retries: int = 12,
          max_iterations: int = 60, rng: int = 0, continuous: bool = True, passes: int = 2,
          admissible=None, rescue: bool = True) -> IKResult:
    """Joint vectors reaching the gripper-tip poses ``targets`` (N,4,4) in the torso frame.

    With ``continuous``, waypoint i's answer is the converged start nearest waypoint i-1's
    (the first is compared with ``seed``), and ``passes`` refinement rounds re-solve every
    waypoint from its predecessor's answer (batched), so the joint path does not jump between
    IK branches; otherwise each target independently keeps the converged start nearest the
    seed (or the most accurate one without a seed). ``admissible``: (M,7) joint vectors ->
    (M,) bool, a further condition on an answer (e.g. no arm-table contact); ``rescue``:
    give near misses a second round of starts (``_rescue``).
    """
    targets = np.asarray(targets, dtype=float).reshape(-1, 4, 4)
    n = len(targets)
    gen = torch.Generator().manual_seed(rng)
    starts = _starts(arm, n, seed, retries, gen)
    cand, good, err, reached = _run(arm, targets, starts, max_iterations, early=not continuous,
                                    admissible=admissible)
    chosen, found = _pick(cand, good, err, seed, continuous)
    if rescue and not found.all():
        cand, good, err, reached = _rescue(arm, targets, cand, good, err, reached, chosen, found, seed, retries,
                                           max_iterations, gen, admissible)
        chosen, found = _pick(cand, good, err, seed, continuous)
    if continuous:
        low, high = torch.as_tensor(arm.low, dtype=DTYPE), torch.as_tensor(arm.high, dtype=DTYPE)
        for _ in range(passes):
            prev = np.vstack([np.asarray(seed if seed is not None else chosen[0], dtype=float)[None], chosen[:-1]])
            base = torch.as_tensor(prev, dtype=DTYPE)[:, None, :]                      # (N,1,7)
            jitter = base + 0.05 * torch.randn((n, 2, 7), generator=gen, dtype=DTYPE)
            more = torch.minimum(torch.maximum(torch.cat([base, jitter], dim=1), low), high)
            c2, g2, e2, r2 = _run(arm, targets, more, max_iterations, early=True, admissible=admissible)
            reached = reached | r2
            cand, good, err = (np.concatenate([cand, c2], axis=1), np.concatenate([good, g2], axis=1),
                               np.concatenate([err, e2], axis=1))
            chosen, found = _pick(cand, good, err, seed, continuous)
    chosen = np.clip(chosen, arm.low, arm.high)
    pos, rot = pose_errors(arm, chosen, targets)
    ok = found & (pos <= POS_TOL * 1.0001) & (rot <= ROT_TOL * 1.0001)
    return IKResult(chosen, ok, pos, rot, reached & ~ok)
