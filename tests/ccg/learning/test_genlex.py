from reasoner import logic
from reasoner.ccg.genlex import MAX_PROPOSALS, genlex

P = logic.parse
CORRECT = r"\y.\x.(chopping(x,y) -> divided(y))"


def _has(entries, word, term):
    return any(e.word == word and logic.alpha_equivalent(e.semantics, P(term)) for e in entries)


def test_one_unknown_token(seed):
    r = genlex(seed, ["cleaver", "chopping", "carrot"], "chopping(cleaver,carrot) -> divided(carrot)")
    assert r.reason is None
    assert _has(r.entries, "chopping", CORRECT)
    assert all(str(e.category) == r"(AP\NP)/NP" for e in r.entries)
    # the carrot-specific candidates are proposed too (the learner must reject them)
    assert _has(r.entries, "chopping", r"\y.\x.(chopping(x,y) -> divided(carrot))")


def test_two_unknown_tokens_split(seed):
    r = genlex(seed, ["zork", "chopping", "carrot"], "chopping(zork,carrot) -> divided(carrot)")
    assert _has(r.entries, "zork", "zork") and _has(r.entries, "chopping", CORRECT)
    assert len(r.entries) <= MAX_PROPOSALS


def test_chained_sequence_splits_at_action_level(seed):
    r = genlex(seed, "cup put_on_top bowl then spoon stirring bowl".split(),
               "before(put_on_top(cup,bowl) -> on_top(cup,bowl) & moved(cup), stirring(spoon,bowl))")
    assert _has(r.entries, "stirring", r"\y.\x.stirring(x,y)")
    assert _has(r.entries, "put_on_top", r"\y.\x.(put_on_top(x,y) -> (on_top(x,y) & moved(x)))")


def test_no_solution_and_bounds(seed):
    r = genlex(seed, ["cleaver", "chopping", "carrot"], "moved(cup)")
    assert r.entries == () and "no meaning" in r.reason
    r = genlex(seed, ["foo", "bar", "baz"], "p(cup)")
    assert r.entries == () and "at most 2" in r.reason
    r = genlex(seed, ["cup", "bowl"], "p(cup)")
    assert r.entries == () and "no unknown" in r.reason
