"""What a learnt hands model is fitted as (``realhands.learnt.LearntChoice``: columns, depth-2 trees, class
balance, the power threshold) and bench_real's nested choice of it (``_nested_answers``: the choice made again
inside each outer fold). No MediaPipe, no photograph."""
from __future__ import annotations

import json
import re
from dataclasses import replace
from pathlib import Path

import pytest

np = pytest.importorskip("numpy")
pytest.importorskip("sklearn")

from perception_plugins.realhands import learnt
from perception_plugins.realhands.evaluate import PhotoLabel, repository
from reasoner.errors import PerceptionError

ROOT = Path(__file__).resolve().parents[2]
F = len(learnt.FEATURES)
GROUP = learnt.FEATURES.index("rel_size")           # the synthetic rows carry their repository's number here


def _images(seed: int = 0, n_repos: int = 5, per_repo: int = 8):
    """Labelled images of ``n_repos`` repositories: one hand each, holding raises app_hold, power raises
    app_power; column rel_size holds the repository's number (so a prediction knows whose image it is)."""
    rng = np.random.default_rng(seed)
    out = []
    for g in range(n_repos):
        for k in range(per_repo):
            holds, power = k % 2 == 0, k % 4 == 0
            r = rng.normal(size=(1, F))
            r[0, learnt.FEATURES.index("app_hold")] += 2.5 * holds
            r[0, learnt.FEATURES.index("app_power")] += 2.5 * (power if holds else 0)
            r[0, GROUP] = g
            cls = ("power" if power else "precision") if holds else "rest"
            out.append((PhotoLabel(f"images/{g}_{k}.jpg", f"r/repo{g}", 1, holds, cls), r))
    return out


@pytest.fixture
def bench(load_benchmark):
    return load_benchmark("bench_real")


def test_the_nested_cv_never_fits_on_the_group_it_scores(bench, monkeypatch):
    images = _images()
    monkeypatch.setattr(bench, "LEARNT_GRID", {**bench.LEARNT_GRID, "holding": ("appearance", "app+kp"),
                                               "holder": ("largest",), "power": ("appearance", "thumb gap"),
                                               "power model": (("logistic", True, 0.5), ("tree", False, 0.5))})
    outer = []                                     # the groups each outer fold's training set holds
    real_fit, real_choose, real_answer = bench._fit_learnt, bench._choose_learnt, learnt.image_answer

    def groups(train):
        return {int(r[0, GROUP]) for _, r in train}

    def fit(train, choice=None, note=""):
        if outer:                                  # inside an outer fold: inner fits read only its training images
            assert groups(train) <= outer[-1]
        model = real_fit(train, choice, note)
        if model is not None:
            object.__setattr__(model, "fitted_on", groups(train))
        return model

    def choose(train, folds=4):
        outer.append(groups(train))
        try:
            return real_choose(train, folds)
        finally:
            outer.pop()

    scored = []

    def answer(model, rows):
        g = int(np.asarray(rows)[0, GROUP])
        assert g not in model.fitted_on            # the image is answered by a fit that never saw its group
        if not outer:                              # an outer fold's answer (inner ones are the choice's)
            scored.append(g)
        return real_answer(model, rows)

    monkeypatch.setattr(bench, "_fit_learnt", fit)
    monkeypatch.setattr(bench, "_choose_learnt", choose)
    monkeypatch.setattr(learnt, "image_answer", answer)
    answers, chosen = bench._nested_answers(images)
    assert sorted(scored) == sorted(int(r[0, GROUP]) for _, r in images)
    assert set(answers) == {label for label, _ in images} and sum(chosen.values()) == 5
    assert all(isinstance(c, learnt.LearntChoice) for c in chosen)
    right = sum(h == label.holding for label, (h, _) in answers.items())
    assert right >= 0.75 * len(images)             # app_hold separates holding: the nested fits learn it


def test_the_choice_is_made_on_the_training_repositories_only(bench, monkeypatch):
    images = _images(1)
    seen = []
    real = bench._grid_answers
    monkeypatch.setattr(bench, "LEARNT_GRID", {**bench.LEARNT_GRID, "holding": ("appearance", "object cue"),
                                               "holder": ("largest",), "holding model": (("logistic", True),),
                                               "power": ("appearance",), "power model": (("logistic", True, 0.5),)})
    monkeypatch.setattr(bench, "_grid_answers", lambda imgs, c, group: seen.append({repository(lab.source) for lab, _ in imgs})
                        or real(imgs, c, group))
    train = [(label, r) for label, r in images if label.source != "r/repo3"]
    choice = bench._choose_learnt(train)
    assert choice.holding == ("app_hold",)         # the column that separates, not the noise
    assert seen and all("r/repo3" not in s for s in seen)


def _tree_model():
    images = _images(2, 4, 10)
    return learnt.fit_learnt(images, ("app_hold", "kp_hold"), ("app_power",), holding_kind="tree", power_kind="tree",
                             note="t")


def test_a_depth_2_tree_fits_reads_back_and_answers_as_before(tmp_path):
    model = _tree_model()
    assert isinstance(model.holding, learnt.TreeModel) and len(model.holding.value) <= 7
    path = learnt.write_learnt(model, tmp_path / "m.json")
    back = learnt.LearntHands.from_json(path.read_text(encoding="utf-8"), str(path))
    rows = np.vstack([r for _, r in _images(3, 2, 6)])
    assert np.array_equal(back.p_holding(rows), model.p_holding(rows))
    assert np.array_equal(back.p_power(rows), model.p_power(rows))
    assert model.p_holding(rows)[rows[:, 0] > 3].min() > 0.5        # app_hold is column 0: high means holding
    nan = rows.copy()
    nan[:, 0] = np.nan                                              # a missing cue: the fit's mean
    assert np.isfinite(model.p_holding(nan)).all()


def test_bad_tree_json_is_a_clear_error_naming_the_file():
    good = json.loads(_tree_model().to_json())
    tree = good["holding"]
    bad = {"no format": {**tree, "format": "mirror-tree-0"},
           "a node past the end": {**tree, "left": [len(tree["value"]) + 3] + tree["left"][1:]},
           "short values": {**tree, "value": tree["value"][:-1]},
           "fractional index": {**tree, "feature": [0.5] * len(tree["feature"])},
           "missing threshold": {k: v for k, v in tree.items() if k != "threshold"},
           "p above 1": {**tree, "value": [2.0] * len(tree["value"])}}
    said = {"no format": "format 'mirror-tree-0'", "a node past the end": "points outside the tree",
            "short values": "wrong shape", "fractional index": "not whole numbers", "missing threshold": "'threshold'",
            "p above 1": "wrong shape or values"}
    for what, part in bad.items():
        text = json.dumps({**good, "holding": part})
        with pytest.raises(PerceptionError, match=re.escape(said[what])) as exc:
            learnt.LearntHands.from_json(text, "models/t.json")
        assert "models/t.json" in str(exc.value), what


def test_a_power_threshold_says_precision_only_where_the_fit_is_sure():
    images = _images(4)
    plain = learnt.LearntChoice(("app_hold",), ("app_power",))
    sure = replace(plain, power_threshold=0.3)
    a, b = plain.fit(images), sure.fit(images)
    rows = np.vstack([r for _, r in images])
    p, q = a.p_power(rows), b.p_power(rows)
    assert np.array_equal(q >= 0.5, p >= 0.3) and (q >= p).all()
    assert np.array_equal(a.p_holding(rows), b.p_holding(rows))
    for label, r in images:
        ha, ca = learnt.image_answer(a, r)
        hb, cb = learnt.image_answer(b, r)
        assert ha == hb and (cb == "precision") <= (ca == "precision")     # fewer precision answers, never more
    with pytest.raises(PerceptionError, match="threshold 1.5"):
        replace(plain, power_threshold=1.5).fit(images)
    est = learnt.learnt_estimate(0.9, float(q[0]), {c: 0.0 for c in ("PoS", "PoL", "PoP", "PrS", "PrL", "Rest")})
    assert (est.grasp_class.value == "power") == (q[0] >= 0.5)


def test_class_balance_is_a_choice():
    images = [(label, r) for label, r in _images(5) if label.holding is False or label.file.endswith(("_0.jpg", "_2.jpg"))]
    _, y = learnt.training_hands(images, "holding", "largest")
    assert 0 < y.sum() <= len(y) / 3                                # few holders
    bal = learnt.fit_learnt(images, ("app_hold",), ("app_power",), holding_balanced=True, power_kind="logistic")
    raw = learnt.fit_learnt(images, ("app_hold",), ("app_power",), holding_balanced=False)
    assert bal.holding.intercept > raw.holding.intercept           # balancing raises the rare class
    with pytest.raises(PerceptionError, match="kind 'forest'"):
        learnt.fit_learnt(images, ("app_hold",), ("app_power",), holding_kind="forest")


def test_the_logistic_fit_is_scikit_learns_optimum():
    from sklearn.linear_model import LogisticRegression
    from sklearn.preprocessing import StandardScaler

    from perception_plugins.realhands.holding import HoldingModel
    rng = np.random.default_rng(0)
    for k in range(12):
        n, f = 30 + 15 * k, 1 + k % 5
        x = rng.normal(size=(n, f)) * rng.uniform(0.1, 30, size=f) + rng.normal(size=f) * 5
        y = (x[:, 0] * (1 if k % 2 else -1) + rng.normal(size=n) * 2 * x[:, 0].std() > 0).astype(int)
        for balanced in (True, False):
            model = HoldingModel.fit(x, y, tuple(f"c{i}" for i in range(f)), C=0.5 + k % 2, balanced=balanced)
            scaler = StandardScaler().fit(x)
            lr = LogisticRegression(class_weight="balanced" if balanced else None, C=0.5 + k % 2, tol=1e-12,
                                    max_iter=10000).fit(scaler.transform(x), y)
            assert np.allclose(model.mean, scaler.mean_) and np.allclose(model.scale, scaler.scale_)
            assert np.abs(model.coef - lr.coef_[0]).max() < 1e-6 and abs(model.intercept - lr.intercept_[0]) < 1e-6
    with pytest.raises(PerceptionError, match="both labels"):
        HoldingModel.fit(np.zeros((4, 1)), [1, 1, 1, 1], ("a",))
    const = HoldingModel.fit(np.c_[np.ones(6), np.arange(6)], [0, 0, 0, 1, 1, 1], ("a", "b"))
    assert const.scale[0] == 1.0 and np.isfinite(const.coef).all()              # a constant cue: scale 1, as the scaler
