import math
from pathlib import Path

import pytest

from reasoner import logic
from reasoner.ccg import (Lexicon, build_chart, derivations, expected_features, layout, parse,
                          tree)
from reasoner.ccg import semantics as S
from reasoner.errors import CCGParseError

SEED = Path(__file__).resolve().parents[2] / "corpora" / "maniac" / "seed.ccg"


@pytest.fixture(scope="module")
def seed():
    return Lexicon.load(SEED)


def same(term, text):
    return S.key(term) == S.key(S.normalize(logic.parse(text)))


def meanings(text, sentence, rules):
    lex = Lexicon.from_text(text)
    return [p.semantics for p in parse(lex, sentence, k=None, rules=rules)]


# ------------------------------------------------------------------ combinators

@pytest.mark.parametrize("rule, entries, sentence, expected", [
    (">", "f := X/Y : \\y.f(y)\na := Y : a", "f a", "f(a)"),
    ("<", "a := Y : a\nf := X\\Y : \\y.f(y)", "a f", "f(a)"),
    (">B", "f := X/Y : \\y.f(y)\ng := Y/Z : \\z.g(z)", "f g", "\\z.f(g(z))"),
    ("<B", "g := Y\\Z : \\z.g(z)\nf := X\\Y : \\y.f(y)", "g f", "\\z.f(g(z))"),
    (">Bx", "f := X/Y : \\y.f(y)\ng := Y\\Z : \\z.g(z)", "f g", "\\z.f(g(z))"),
    ("<Bx", "g := Y/Z : \\z.g(z)\nf := X\\Y : \\y.f(y)", "g f", "\\z.f(g(z))"),
    (">S", "f := (X/Y)/Z : \\z y.f(z,y)\ng := Y/Z : \\z.g(z)", "f g", "\\z.f(z,g(z))"),
    ("<Sx", "g := Y/Z : \\z.g(z)\nf := (X\\Y)/Z : \\z y.f(z,y)", "g f", "\\z.f(z,g(z))"),
])
def test_binary_combinator_semantics(rule, entries, sentence, expected):
    got = meanings(entries, sentence, [rule])
    assert len(got) == 1 and same(got[0], expected)
    others = [r for r in (">", "<", ">B", "<B", ">Bx", "<Bx", ">S", "<Sx") if r != rule]
    assert meanings(entries, sentence, others) == []   # no other rule derives it


def test_type_raising():
    lex = Lexicon.from_text("a := NP : a\nv := (S\\NP)/NP : \\y x.v(x,y)\nb := NP : b\n"
                            "w := (S/NP)/NP : \\y x.w(x,y)\n")
    ch = build_chart(lex, "a v", rules=[">T"], prune=False)
    raised = [it for it in ch.cell(0, 1) if str(it.cat) == "S/(S\\NP)"]
    assert len(raised) == 1 and same(raised[0].sem, "\\F.F(a)")
    ch = build_chart(lex, "w b", rules=["<T"], prune=False)
    raised = [it for it in ch.cell(1, 2) if str(it.cat) == "S\\(S/NP)"]
    assert len(raised) == 1 and same(raised[0].sem, "\\F.F(b)")
    # raising + composition + application gives the application meaning
    got = meanings("type NP : e\ntype S : t\nstart S\na := NP : a\nv := (S\\NP)/NP : \\y x.v(x,y)\n"
                   "b := NP : b\n", "a v b", [">", ">B", ">T"])
    assert len(got) == 1 and same(got[0], "v(a,b)")


def test_unary_rules():
    text = ("type N : e\ntype NP : e\ntype AP : t\nstart AP\nunary N => NP\n"
            "unary AP => Q : \\p.-p @ -1\n"
            "knife := N : knife\ncut := (AP\\NP)/NP : \\y x.cut(x,y)\n")
    lex = Lexicon.from_text(text)
    (p,) = parse(lex, "knife cut knife")
    assert same(p.semantics, "cut(knife,knife)")
    lex2 = Lexicon.from_text(text.replace("start AP", "start Q"))
    (q,) = parse(lex2, "knife cut knife")
    assert same(q.semantics, "-cut(knife,knife)") and q.derivation.rule == "AP=>Q"


def test_ill_typed_combinations_are_rejected():
    lex = Lexicon.from_text("a := S/NP : \\x.p(x)\nb := NP : p\n")
    ch = build_chart(lex, "a b", rules=[">"])
    assert parse(lex, "a b") == [] and ch.rejected == 1


def test_modes_block_rules():
    lex = Lexicon.from_text("f := X/,Y : \\y.f(y)\ng := Y/Z : \\z.g(z)\n")
    assert parse(lex, "f g", rules=[">B"]) == []


# ------------------------------------------------------------------ the seed lexicon

def test_knife_cut_cucumber(seed):
    best = parse(seed, "knife cut cucumber", k=5)[0]
    assert str(best.semantics) == "cut(knife,cucumber) -> divided(cucumber)"
    assert best.probability == pytest.approx(1.0)
    assert str(best.category) == "AP" and best.derivation.words == ("knife", "cut", "cucumber")
    text = layout(best.derivation)
    assert "knife" in text.splitlines()[0] and "(AP\\NP)/NP" in text.splitlines()[1]
    assert "<" in text and "AP : cut(knife,cucumber) -> divided(cucumber)" in text
    assert "[<]" in tree(best.derivation)


@pytest.mark.parametrize("sentence, expected", [
    ("cleaver chopping carrot", "chopping(cleaver,carrot) -> divided(carrot)"),
    ("spoon stirring bucket", "stirring(spoon,bucket)"),
    ("cup take_down bucket", "take_down(cup,bucket) -> (-connected(cup,bucket) & moved(cup))"),
    ("cup put_on_top bowl", "put_on_top(cup,bowl) -> (on_top(cup,bowl) & moved(cup))"),
    ("bucket hiding ball", "hiding(bucket,ball) -> (contained(bucket,ball) & moved(bucket))"),
    ("hand pushing box", "pushing(hand,box) -> moved(box)"),
    ("box uncover apple", "uncover(box,apple) -> (appear(apple) & moved(box))"),
    ("Knife Cut Cucumber", "cut(knife,cucumber) -> divided(cucumber)"),
    ("object_014 chopping object_011", "chopping(object_014,object_011) -> divided(object_011)"),
])
def test_table_6_1(seed, sentence, expected):
    assert same(parse(seed, sentence, k=1)[0].semantics, expected)


def test_quantifier(seed):
    best = parse(seed, "knife cut every tomato", k=1)[0]
    assert same(best.semantics, "all y.((tomato(y) & cut(knife,y)) -> divided(y))")
    some = parse(seed, "hand pushing some box", k=1)[0]
    assert same(some.semantics, "exists y.(box(y) & (pushing(hand,y) -> moved(y)))")


def test_before(seed):
    (p,) = parse(seed, "knife cut cucumber before spoon stir bowl", k=5)
    assert same(p.semantics, "before(cut(knife,cucumber) -> divided(cucumber), stir(spoon,bowl))")
    ps = parse(seed, "knife cut cucumber before spoon stir bowl then hand push box", k=5)
    assert {S.key(p.semantics) for p in ps} == {
        S.key(S.normalize(logic.parse(t))) for t in [
            "before(before(cut(knife,cucumber) -> divided(cucumber), stir(spoon,bowl)), push(hand,box) -> moved(box))",
            "before(cut(knife,cucumber) -> divided(cucumber), before(stir(spoon,bowl), push(hand,box) -> moved(box)))"]}
    assert sum(p.probability for p in ps) == pytest.approx(1.0)


def test_unknown_words(seed):
    (p,) = parse(seed, "knife slice mango", k=3)
    assert same(p.semantics, "slice(knife,mango)")
    gens = {leaf.word: leaf.entry.generator for leaf in p.derivation.leaves()}
    assert gens["knife"] is None and gens["slice"] is not None and gens["mango"] is not None
    assert p.derivation.leaves()[1].entry.weight == -3.0
    lex = Lexicon.from_text("type N : e\nknife := N : knife\n")
    with pytest.raises(CCGParseError, match="no lexical entry for 'knif'.*knife"):
        parse(lex, "knif")


# ------------------------------------------------------------------ the PCCG

WEIGHTED = """
combinators > < >B <B >T <T
type N : e
type NP : e
type AP : t
start AP
unary N => NP @ 0.1
rule >T @ -0.7
rule >B @ 0.3
knife := N : knife @ 0.2
cucumber := N : cucumber
spoon := N : spoon @ -0.4
cut := (AP\\NP)/NP : \\y.\\x.(cut(x,y) -> divided(y)) @ 0.5
cut := (AP\\NP)/NP : \\y.\\x.slice(x,y) @ -0.2
cut := (AP\\NP)/NP : \\y.\\x.cut(y,x) @ -1.1
before := (AP\\AP)/AP : \\g.\\f.before(f,g) @ 0.05
"""


def _brute_force(lex, sentence, target=None):
    """Enumerate every derivation: P(L) and feature expectations by definition."""
    ch = build_chart(lex, sentence)
    rw = lex.rule_weight
    unary = {u.name: u.weight for u in lex.unary}
    rows = []
    for root in ch.roots():
        for d in derivations(ch, root, limit=1_000_000):
            feats: dict = {}
            score = 0.0
            stack = [d]
            while stack:
                n = stack.pop()
                if n.rule == "lex":
                    feats[n.entry] = feats.get(n.entry, 0) + 1
                    score += n.entry.weight
                else:
                    feats[("rule", n.rule)] = feats.get(("rule", n.rule), 0) + 1
                    score += rw.get(n.rule, unary.get(n.rule, 0.0))
                stack.extend(n.children)
            rows.append((S.key(root.sem), score, feats))
    return rows


def test_marginal_sums_spurious_derivations():
    lex = Lexicon.from_text(WEIGHTED)
    sentence = "knife cut cucumber before spoon cut knife"
    rows = _brute_force(lex, sentence)
    assert len(rows) > len({r[0] for r in rows}) * 2  # spurious ambiguity is present
    z = sum(math.exp(s) for _, s, _ in rows)
    ps = parse(lex, sentence, k=None)
    assert len(ps) == 9 and len({r[0] for r in rows}) == 9
    for p in ps:
        want = sum(math.exp(s) for k, s, _ in rows if k == S.key(p.semantics)) / z
        assert p.probability == pytest.approx(want, rel=1e-9)
        assert p.derivation_count == sum(1 for k, _, _ in rows if k == S.key(p.semantics))
    probs = [p.probability for p in ps]
    assert probs == sorted(probs, reverse=True) and sum(probs) == pytest.approx(1.0)
    assert [str(p.semantics) for p in parse(lex, sentence, k=3)] == [str(p.semantics) for p in ps[:3]]


def test_expected_features_match_enumeration():
    lex = Lexicon.from_text(WEIGHTED)
    sentence = "knife cut cucumber before spoon cut knife"
    rows = _brute_force(lex, sentence)
    z = sum(math.exp(s) for _, s, _ in rows)
    target = "before(cut(knife,cucumber) -> divided(cucumber), slice(spoon,knife))"
    tkey = S.key(S.normalize(logic.parse(target)))
    zt = sum(math.exp(s) for k, s, _ in rows if k == tkey)
    ex = expected_features(lex, sentence, target=target)
    assert ex.log_z == pytest.approx(math.log(z)) and ex.log_z_target == pytest.approx(math.log(zt))
    assert ex.log_probability == pytest.approx(math.log(zt / z))
    feats = {f for _, _, fs in rows for f in fs}
    for f in feats:
        want = sum(math.exp(s) * fs.get(f, 0) for _, s, fs in rows) / z
        want_t = sum(math.exp(s) * fs.get(f, 0) for k, s, fs in rows if k == tkey) / zt
        assert ex.expected.get(f, 0.0) == pytest.approx(want, abs=1e-12)
        assert ex.expected_target.get(f, 0.0) == pytest.approx(want_t, abs=1e-12)
    grad = ex.gradient()
    assert all(math.isfinite(v) for v in grad.values())


def test_long_chain_does_not_underflow():
    text = ("type N : e\ntype NP : e\ntype AP : t\ntype Seq : t\nstart Seq\nunary N => NP\n"
            "unary AP => Seq\n"
            "knife := N : knife @ -20\ncucumber := N : cucumber @ -20\n"
            "cut := (AP\\NP)/NP : \\y.\\x.cut(x,y) @ -20\nthen := (Seq\\AP)/Seq : \\g.\\f.before(f,g) @ -20\n")
    lex = Lexicon.from_text(text)
    n = 15
    tokens = " then ".join(["knife cut cucumber"] * n).split()
    (p,) = parse(lex, tokens, k=3)
    ex = expected_features(lex, tokens)
    assert p.probability == pytest.approx(1.0) and p.log_probability == pytest.approx(0.0, abs=1e-9)
    assert ex.log_z == pytest.approx(-20 * len(tokens))   # exp() of it is 0.0 in floating point
    assert math.exp(ex.log_z) == 0.0


def test_unary_source_made_after_its_target_counts():
    """A unary rule's source made after an equal target already in the span (``knife := NP``
    listed before ``knife := N`` with ``N => NP``): the target's derivation through the rule
    is counted whatever the order of the entries (it was dropped when NP came first)."""
    head = "type N : e\ntype NP : e\ntype S : t\nunary N => NP @ 0.3\nfell := S\\NP : \\x.fell(x)\n"
    np_ = "knife := NP : knife @ 0.5\nknife := NP : blade @ -0.2\n"
    n = "knife := N : knife @ 0.1\n"
    first, second = Lexicon.from_text(head + np_ + n), Lexicon.from_text(head + n + np_)
    got = [[(str(p.semantics), round(p.probability, 12), p.derivation_count)
            for p in parse(lex, "knife fell")] for lex in (first, second)]
    assert got[0] == got[1]
    assert {s: c for s, _, c in got[0]} == {"fell(knife)": 2, "fell(blade)": 1}
    # P(fell(knife)) sums both derivations: exp(0.5) + exp(0.1 + 0.3) against exp(-0.2)
    import math
    z = math.exp(0.5) + math.exp(0.4) + math.exp(-0.2)
    p_knife = {s: p for s, p, _ in got[0]}["fell(knife)"]
    assert p_knife == pytest.approx((math.exp(0.5) + math.exp(0.4)) / z)
