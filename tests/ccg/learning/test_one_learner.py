"""One CCG stack (issue 24): the on-line perceptron learner runs through the same
``learner.train`` as the SGD learner, its lexicon is a ccg ``Lexicon`` of ``LexicalEntry``
values, and the exact chart parses the multi-word entries it learns."""
import pickle

import pytest

from reasoner.ccg import Lexicon, learn, parse
from reasoner.ccg.beam import SKIP, ChartPolicy
from reasoner.ccg.category import parse_category
from reasoner.ccg.chart import build_chart
from reasoner.ccg.learner import LearnConfig, train
from reasoner.ccg.lexicon import LexicalEntry
from reasoner.ccg.online import RULES, Model, Settings, predict
from reasoner.errors import LearningError
from reasoner.spf import (
    TypeHierarchy,
    read_examples,
    read_lexicon,
    read_logical_form,
    same_meaning,
)

H = TypeHierarchy.parse("(\n(i e)\n(lo e)\n(s lo)\n(c lo)\n(r lo)\n)")
SEED = """
what :- S/NP : (lambda $0:e $0)
is :- NP/NP : (lambda $0:e $0)
the :- NP/NP : (lambda $0:e $0)
of :- NP/NP : (lambda $0:e $0)
ohio :- NP : ohio:s
iowa :- NP : iowa:s
new amsterdam :- NP : new_amsterdam:c
"""
TRAIN = """what is the population of ohio
(population:<lo,i> ohio:s)

what is the population of new amsterdam
(population:<lo,i> new_amsterdam:c)

what is the area of iowa
(area:<lo,i> iowa:s)
"""


@pytest.fixture(scope="module")
def geo_seed():
    return Lexicon(rules=RULES).with_entries(*read_lexicon(SEED, H).items)


@pytest.fixture(scope="module")
def examples():
    return read_examples(TRAIN, H).items


@pytest.fixture(scope="module")
def result(geo_seed, examples):
    return train(examples, geo_seed, LearnConfig(update="perceptron", epochs=2, hierarchy=H,
                                             online=Settings(wordnet=False)))


def test_perceptron_update_learns_through_the_one_train(result, examples):
    assert isinstance(result.model, Model) and isinstance(result.lexicon, Lexicon)
    assert [s.epoch for s in result.epochs] == [1, 2] and result.epochs[-1].accuracy == 1.0
    assert result.proposed > 0 and result.underivable == ()
    assert result.lexicon.generalize == "wordnet"          # LearnConfig.generalize, as for SGD
    got = predict(result.model, ["what", "is", "the", "area", "of", "ohio"])
    assert got is not None and str(got.sem) == "area@Llo_iR(ohio@s)"
    learned = {e.word for e in result.lexicon.entries} - {e.word for e in read_lexicon(SEED, H).items}
    assert {"population", "area"} <= learned


def test_the_exact_chart_parses_the_learned_lexicon_multiword_entries_included(result):
    best = parse(result.lexicon, "what is the population of new amsterdam", k=1, generalize=False)
    assert best and same_meaning(best[0].semantics,
                                 read_logical_form("(population:<lo,i> new_amsterdam:c)", H))
    leaves = [d.word for d in best[0].derivation.leaves()]
    assert "new amsterdam" in leaves                     # one leaf over two tokens
    # learned entries say where they came from, but only generalisation marks a parse
    assert {d.entry.provenance for d in best[0].derivation.leaves()} & {"inverse", "template"}
    assert best[0].generalised == ()


def test_a_token_only_inside_a_phrase_needs_no_entry_of_its_own():
    np_ = parse_category("NP")
    lex = Lexicon().with_entries(LexicalEntry("new york", np_, read_logical_form("new_york:s", H)))
    assert [str(p.semantics) for p in parse(lex, "new york")] == ["new_york@s"]
    with pytest.raises(Exception, match="no lexical entry for 'york'"):
        parse(lex, "york")


def test_beam_policy_skips_at_the_skip_weight(geo_seed):
    chart = build_chart(geo_seed, ("what", "town", "iowa"), rules=RULES, weights={SKIP: -1.5},
                        policy=ChartPolicy(beam=10))
    top = chart.cell(0, 3)[0]
    assert str(top.sem) == "iowa@s" and top.features()[SKIP] == 1 and top.score == pytest.approx(-1.5)
    none = build_chart(geo_seed, ("what", "town", "iowa"), rules=RULES, policy=ChartPolicy(beam=10, skip=False))
    assert none.cell(0, 3) == []


def test_perceptron_settings_are_checked(geo_seed, examples):
    with pytest.raises(LearningError, match="unknown update 'adagrad'"):
        LearnConfig(update="adagrad")
    with pytest.raises(LearningError, match="distributed epochs"):
        train(examples, geo_seed, LearnConfig(update="perceptron", workers=2, hierarchy=H))
    with pytest.raises(LearningError, match="distributed epochs"):
        train(examples, geo_seed, LearnConfig(update="perceptron", hierarchy=H),
              map_fn=lambda *a: None)
    assert learn(examples, geo_seed, update="perceptron", epochs=1, hierarchy=H,
                 online=Settings(wordnet=False)).entries


def test_the_learned_lexicon_and_model_pickle(result):
    back = pickle.loads(pickle.dumps(result))
    assert back.lexicon == result.lexicon
    assert str(predict(back.model, ("what", "is", "the", "area", "of", "iowa")).sem) == \
        str(predict(result.model, ("what", "is", "the", "area", "of", "iowa")).sem)


def test_perceptron_learns_maniac_actions_from_the_syntax_only_seed(small, seed):
    """The MANIAC seed's unary rule (N => NP) and start category (AP) serve the beam chart;
    the learned lexicon parses an action phrase with the exact chart."""
    lexicon = learn(small, seed, update="perceptron", epochs=2,
                    generalize=None)
    for ex in small:
        best = parse(lexicon, ex.tokens, k=1)
        assert best and same_meaning(best[0].semantics, ex.semantics), ex.id


def test_mirror_learn_update_perceptron(small, tmp_path, capsys):
    from reasoner.ccg.training import write_examples
    from reasoner.cli import main

    from .conftest import CORPUS
    data = tmp_path / "train.jsonl"
    write_examples(data, small)
    out = tmp_path / "learned.ccg"
    assert main(["learn", str(data), "--seed-lexicon", str(CORPUS / "seed-syntax.ccg"), "-o",
                 str(out), "--epochs", "2", "--update", "perceptron", "--no-generalize"]) == 0
    cap = capsys.readouterr()
    assert "epoch 2/2" in cap.err and "accuracy 100.0%" in cap.err and "log-likelihood" not in cap.err
    ex = small[0]
    best = parse(Lexicon.load(out), ex.tokens, k=1)
    assert best and same_meaning(best[0].semantics, ex.semantics)
