"""Issue 24: ``Mind.learn`` on the GeoQuery training folds gives the benchmark's model (the
same lexicon and every feature weight), with the benchmark's settings. Small (the first 15
pairs of the folds, 2 epochs); skipped when the GPL data is absent."""
import sys
from pathlib import Path

import pytest

from reasoner import Mind
from reasoner.ccg.online import Settings

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT.parent / "shared" / "geoquery"
N, EPOCHS = 15, 2

pytestmark = pytest.mark.skipif(not (DATA / "geo.types").exists(),
                                reason=f"GeoQuery data (GPL, not in the repository) absent at {DATA}")


@pytest.fixture(scope="module")
def bench():
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        import geoquery
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    return geoquery


def test_mind_learn_gives_the_benchmarks_model(bench):
    h, seed, train_ex, _, _ = bench.load(DATA, False)
    train_ex = train_ex[:N]
    settings = Settings(genlex="inverse+template", epochs=EPOCHS)
    model, _, _, _ = bench.run("inverse", settings, h, seed, train_ex, [], False)
    config = bench.learn_config(settings, h)
    mind = Mind(bench.seed_lexicon(seed))
    lexicon = mind.learn(train_ex, **{f: getattr(config, f) for f in config.__dataclass_fields__})
    got = mind.learned.model
    assert got.log == model.log and got.log[0]["added"] > 0
    assert list(got.lexicon.entries) == list(model.lexicon.entries)
    assert got.weights == model.weights
    assert lexicon is mind.lexicon and len(lexicon.entries) == len(model.lexicon.entries)
    # the Mind's lexicon holds each entry at the model's weight for it
    for e in model.lexicon.entries[-5:]:
        want = round(sum(model.weights.get(f, 0.0) for f in e.feats), 6)
        assert [x.weight for x in lexicon.entries
                if (x.word, x.category, x.semantics) == (e.word, e.category, e.semantics)] == [want]
