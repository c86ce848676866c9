"""SPEC §9: the EM joint tool–action model, its semi-supervised variant, the supervised
concatenated-feature classifier, and k-means without language as the baseline.

Feature files are JSON lines, one video each::

    {"id": "v07", "features": [0.3, -1.2, ...], "tools": {"knife": 0.8, "fork": 0.2},
     "action": "cut", "split": "train"}

``features`` is F_d, ``tools`` is P_I(i | d) (normalised on reading), ``action`` the true
label (used only for scoring, and as supervision where ``split`` is ``train``).

EM (unsupervised): W_ijd ∝ P_I(i|d) · P_L(j|i) · Pen(d|j), Pen(d|j) = exp(−‖F_d − C_j‖² / 2s²)/Z;
M-step C_j = Σ_{i,d} W_ijd F_d / Σ_{i,d} W_ijd. SPEC fixes 2s² = 1; we re-estimate the shared
variance s² in the M-step (an isotropic Gaussian mixture), which keeps Pen meaningful for
features of any scale. Semi-supervised: W of ``train`` videos is clamped to their label.
Test rule: v* = argmax_j Σ_i P_I(i|d) · P_L(j|i) · Pen(F_d | C_j).
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Mapping, Sequence

import numpy as np

from reasoner.fileio import atomic_write, read_text

from .vocabulary import LanguageError, canonical


@dataclass(frozen=True)
class Video:
    """One row of a feature file."""
    id: str
    features: tuple[float, ...]
    tools: tuple[tuple[str, float], ...]
    action: str | None = None
    split: str = "test"


@dataclass(frozen=True)
class FeatureSet:
    """Videos as arrays: F (D×k), P_I (D×T) over ``tools``, labels (index into ``actions`` or −1)."""
    ids: tuple[str, ...]
    F: np.ndarray
    PI: np.ndarray
    tools: tuple[str, ...]
    labels: np.ndarray
    train: np.ndarray


def read_features(path: str | Path) -> list[Video]:
    """Parse a feature file; errors name the file and line."""
    videos, width = [], None
    for lineno, line in enumerate(read_text(path).splitlines(), 1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
            features = tuple(float(x) for x in row["features"])
            tools = {canonical(k): float(v) for k, v in row["tools"].items()}
        except (ValueError, KeyError, TypeError, AttributeError) as exc:
            raise LanguageError(f"bad feature row ({type(exc).__name__}: {exc}); expected "
                                '{"features": [...], "tools": {name: p}, "action": ..., "split": ...}',
                                source=str(path), line=lineno) from None
        if not features or any(not np.isfinite(x) for x in features):
            raise LanguageError("features must be a non-empty list of finite numbers", source=str(path), line=lineno)
        if width is not None and len(features) != width:
            raise LanguageError(f"{len(features)} features where earlier rows have {width}", source=str(path), line=lineno)
        width = len(features)
        if not tools or any(v < 0 or not np.isfinite(v) for v in tools.values()) or sum(tools.values()) <= 0:
            raise LanguageError("tools must map names to non-negative beliefs with positive sum",
                                source=str(path), line=lineno)
        split = str(row.get("split", "test"))
        if split not in ("train", "test"):
            raise LanguageError(f"split must be 'train' or 'test', not {split!r}", source=str(path), line=lineno)
        action = row.get("action")
        videos.append(Video(str(row.get("id", f"video{lineno}")), features, tuple(sorted(tools.items())),
                            canonical(action) if action else None, split))
    if not videos:
        raise LanguageError("feature file has no videos", source=str(path))
    return videos


def write_features(path: str | Path, videos: Iterable[Video]) -> Path:
    lines = [json.dumps({"id": v.id, "features": list(v.features), "tools": dict(v.tools), "action": v.action,
                         "split": v.split}) for v in videos]
    return atomic_write(path, "\n".join(lines) + "\n")


def as_arrays(videos: Sequence[Video], actions: Sequence[str]) -> FeatureSet:
    tools = tuple(sorted({t for v in videos for t, _ in v.tools}))
    index = {t: i for i, t in enumerate(tools)}
    PI = np.zeros((len(videos), len(tools)))
    for d, v in enumerate(videos):
        for t, p in v.tools:
            PI[d, index[t]] = p
    PI /= PI.sum(axis=1, keepdims=True)
    actions = [canonical(a) for a in actions]
    labels = np.array([actions.index(v.action) if v.action in actions else -1 for v in videos])
    unknown = sorted({v.action for v in videos if v.action and v.action not in actions})
    if unknown:
        raise LanguageError(f"feature file labels {unknown} are not among the actions {actions}")
    return FeatureSet(tuple(v.id for v in videos), np.array([v.features for v in videos]), PI, tools, labels,
                      np.array([v.split == "train" for v in videos]))


def language_table(tools: Sequence[str], actions: Sequence[str], p_l) -> np.ndarray:
    """P_L(j | i) as a T×J array from ``p_l(tool) -> {action: p}``."""
    return np.array([[p_l(t)[a] for a in actions] for t in tools])


@dataclass(frozen=True)
class EMResult:
    """Centres C (J×k), final predictions, and accuracy after each iteration (``nan`` without labels)."""
    centres: np.ndarray
    predictions: np.ndarray
    accuracy: tuple[float, ...]
    variance: float


def _accuracy(pred: np.ndarray, labels: np.ndarray, mask: np.ndarray) -> float:
    mask = mask & (labels >= 0)
    return float((pred[mask] == labels[mask]).mean()) if mask.any() else float("nan")


def _pen(F: np.ndarray, C: np.ndarray, s2: float) -> np.ndarray:
    d2 = ((F[:, None, :] - C[None, :, :]) ** 2).sum(axis=2)
    logits = -d2 / (2.0 * s2)
    logits -= logits.max(axis=1, keepdims=True)
    pen = np.exp(logits)
    return pen / pen.sum(axis=1, keepdims=True)


def em(fs: FeatureSet, PL: np.ndarray, iterations: int = 20, semi_supervised: bool = False) -> EMResult:
    """Run EM; accuracy is scored on test videos (all videos when none is marked train)."""
    F = (fs.F - fs.F.mean(axis=0)) / np.where(fs.F.std(axis=0) > 0, fs.F.std(axis=0), 1.0)
    D, J = F.shape[0], PL.shape[1]
    prior = fs.PI @ PL                       # Σ_i P_I(i|d) P_L(j|i): D×J
    clamp = semi_supervised & fs.train & (fs.labels >= 0)
    if semi_supervised and not clamp.any():
        raise LanguageError("semi-supervised EM needs some videos with split 'train' and an action")
    score_mask = ~fs.train if (~fs.train).any() else np.ones(D, dtype=bool)
    W = prior / prior.sum(axis=1, keepdims=True)  # first E-step without Pen (no centres yet)
    W[clamp] = np.eye(J)[fs.labels[clamp]]
    accuracy, s2, C = [], 1.0, np.zeros((J, F.shape[1]))
    for _ in range(iterations):
        mass = W.sum(axis=0)
        C = np.where(mass[:, None] > 0, (W.T @ F) / np.maximum(mass[:, None], 1e-12), C)
        d2 = ((F[:, None, :] - C[None, :, :]) ** 2).sum(axis=2)
        s2 = max(float((W * d2).sum() / (D * F.shape[1])), 1e-6)
        pen = _pen(F, C, s2)
        W = prior * pen
        W /= W.sum(axis=1, keepdims=True)
        W[clamp] = np.eye(J)[fs.labels[clamp]]
        accuracy.append(_accuracy((prior * pen).argmax(axis=1), fs.labels, score_mask))
    pred = (prior * _pen(F, C, s2)).argmax(axis=1)
    return EMResult(C, pred, tuple(accuracy), s2)


def kmeans_accuracy(fs: FeatureSet, n_actions: int, seed: int = 0) -> float:
    """k-means on F alone, clusters mapped to actions one-to-one by the best (Hungarian) matching."""
    from scipy.optimize import linear_sum_assignment
    from sklearn.cluster import KMeans
    F = (fs.F - fs.F.mean(axis=0)) / np.where(fs.F.std(axis=0) > 0, fs.F.std(axis=0), 1.0)
    clusters = KMeans(n_clusters=n_actions, n_init=10, random_state=seed).fit_predict(F)
    mask = (~fs.train if (~fs.train).any() else np.ones(len(F), dtype=bool)) & (fs.labels >= 0)
    table = np.zeros((n_actions, n_actions))
    for c, y in zip(clusters[mask], fs.labels[mask]):
        table[c, y] += 1
    rows, cols = linear_sum_assignment(-table)
    return float(table[rows, cols].sum() / max(mask.sum(), 1))


def supervised(fs: FeatureSet, PL: np.ndarray, model: str = "svm", language: bool = True, seed: int = 0) -> float:
    """Train on ``train`` videos, accuracy on ``test``: features [F ; P_I ; P_L(V|m_d)] or F alone."""
    from sklearn.naive_bayes import GaussianNB
    from sklearn.preprocessing import StandardScaler
    from sklearn.svm import SVC
    if not fs.train.any() or fs.train.all():
        raise LanguageError("the supervised classifier needs both 'train' and 'test' videos")
    X = np.hstack([fs.F, fs.PI, fs.PI @ PL]) if language else fs.F
    X = StandardScaler().fit(X[fs.train]).transform(X)
    if model == "svm":
        clf = SVC(kernel="rbf", C=10.0, gamma="scale", random_state=seed)
    elif model == "nb":
        clf = GaussianNB()
    else:
        raise LanguageError(f"unknown classifier {model!r} (known: svm, nb)")
    train = fs.train & (fs.labels >= 0)
    clf.fit(X[train], fs.labels[train])
    test = ~fs.train & (fs.labels >= 0)
    return float((clf.predict(X[test]) == fs.labels[test]).mean())


def generate(pairs: Sequence[tuple[str, str]], tools: Sequence[str], videos_per_pair: int = 6, dim: int = 12,
             spread: float = 1.0, tool_confidence: float = 0.7, train_fraction: float = 0.25,
             seed: int = 0) -> list[Video]:
    """Synthetic videos with known labels: per (tool, action) pair, features around the action's
    centre (unit-variance noise scaled by ``spread``) and a noisy tool belief whose true tool gets
    ``tool_confidence`` on average; a ``train_fraction`` of each pair's videos is marked train."""
    rng = np.random.default_rng(seed)
    actions = sorted({a for _, a in pairs})
    centres = {a: rng.normal(0.0, 1.0, dim) for a in actions}
    out = []
    for t, a in pairs:
        for k in range(videos_per_pair):
            f = centres[a] + spread * rng.normal(0.0, 1.0, dim)
            noise = rng.dirichlet(np.ones(len(tools)))
            conf = float(np.clip(rng.normal(tool_confidence, 0.1), 0.05, 0.99))
            belief = {u: (1 - conf) * noise[i] + (conf if u == t else 0.0) for i, u in enumerate(tools)}
            out.append(Video(f"{t}-{a}-{k}", tuple(round(x, 5) for x in f),
                             tuple(sorted((u, round(p, 5)) for u, p in belief.items())), a,
                             "train" if k < round(train_fraction * videos_per_pair) else "test"))
    return out


def summary(fs: FeatureSet, PL: np.ndarray, actions: Sequence[str], iterations: int = 20, seed: int = 0) -> Mapping:
    """Everything the thesis compares, on one feature set."""
    unsup = em(fs, PL, iterations)
    result = {"videos": int(len(fs.ids)), "actions": list(actions), "tools": list(fs.tools),
              "em_unsupervised": list(unsup.accuracy), "kmeans": kmeans_accuracy(fs, len(actions), seed)}
    if fs.train.any() and (fs.labels[fs.train] >= 0).any():
        result["em_semi_supervised"] = list(em(fs, PL, iterations, semi_supervised=True).accuracy)
        if (~fs.train).any():
            result["svm_language"] = supervised(fs, PL, "svm", True, seed)
            result["svm_features_only"] = supervised(fs, PL, "svm", False, seed)
            result["nb_language"] = supervised(fs, PL, "nb", True, seed)
    return result
