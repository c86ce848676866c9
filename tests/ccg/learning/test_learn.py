import pytest

from reasoner import logic
from reasoner.ccg import Lexicon, learn, parse
from reasoner.ccg.learner import LearnConfig, train
from reasoner.ccg.training import example
from reasoner.errors import LearningError

EXPECTED = {
    "chopping": r"\y.\x.(chopping(x,y) -> divided(y))",
    "cutting": r"\y.\x.(cutting(x,y) -> divided(y))",
    "stirring": r"\y.\x.stirring(x,y)",
    "take_down": r"\y.\x.(take_down(x,y) -> (-connected(x,y) & moved(x)))",
    "put_on_top": r"\y.\x.(put_on_top(x,y) -> (on_top(x,y) & moved(x)))",
    "hiding": r"\y.\x.(hiding(x,y) -> (contained(x,y) & moved(x)))",
    "pushing": r"\y.\x.(pushing(x,y) -> moved(y))",
    "uncover": r"\y.\x.(uncover(x,y) -> (appear(y) & moved(x)))",
}


@pytest.fixture(scope="module")
def result(small, seed):
    return train(small, seed, LearnConfig(epochs=4, seed=3))


def best(lexicon, word):
    return max((e for e in lexicon.entries if e.word == word), key=lambda e: e.weight)


def test_best_entry_per_action_is_the_lifted_pattern(result):
    for word, term in EXPECTED.items():
        assert logic.alpha_equivalent(best(result.lexicon, word).semantics, logic.parse(term)), word
    assert result.underivable == () and result.contradictions == ()
    lls = [s.log_likelihood for s in result.epochs]
    assert lls == sorted(lls)          # the log-likelihood rises epoch by epoch
    assert result.epochs[-1].accuracy == 1.0


def test_deterministic_under_a_seed_and_across_processes(small, seed, result):
    again = train(small, seed, LearnConfig(epochs=4, seed=3))
    assert again.lexicon.to_text() == result.lexicon.to_text()
    parallel = train(small, seed, LearnConfig(epochs=4, seed=3, workers=2))
    assert parallel.lexicon.to_text() == result.lexicon.to_text()
    other = train(small, seed, LearnConfig(epochs=4, seed=4))
    assert other.lexicon.to_text() != result.lexicon.to_text()   # the order matters to SGD


def test_package_api_and_reload(small, seed, tmp_path):
    lex = learn(small[:4], seed, epochs=2)
    path = lex.save(tmp_path / "l.ccg")
    again = Lexicon.load(path)
    assert again.to_text() == lex.to_text()
    top = parse(again, "knife chopping tomato", k=1)[0]
    assert str(top.semantics) == "chopping(knife,tomato) -> divided(tomato)"


def test_contradictions_kept_and_underivable_listed(seed):
    exs = [example("knife chopping tomato", "chopping(knife,tomato) -> divided(tomato)", "a"),
           example("knife chopping tomato", "chopping(knife,tomato) -> moved(tomato)", "b"),
           example("cup pushing box", "pushing(cup,box) -> moved(box)", "c"),
           example("foo bar baz", "p(cup)", "d")]
    r = train(exs, seed, LearnConfig(epochs=3))
    assert len(r.contradictions) == 1
    meanings = {m for m, n, p in r.contradictions[0].meanings}
    assert meanings == {"chopping(knife,tomato) -> divided(tomato)", "chopping(knife,tomato) -> moved(tomato)"}
    assert all(p > 0.1 for m, n, p in r.contradictions[0].meanings)
    assert [u.id for u in r.underivable] == ["d"] and "unknown" in r.underivable[0].reason


def test_bad_settings(seed):
    with pytest.raises(LearningError):
        LearnConfig(rate=0)
    with pytest.raises(LearningError):
        train([], seed)
