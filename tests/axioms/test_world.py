"""Deduction: each axiom alone and in chains, inertia, negative effects, inconsistency, queries."""
import pytest

from reasoner.axioms import Domain, World
from reasoner.errors import InconsistencyError, ReasoningError


def final(*meanings, **kw):
    return World.from_semantics(list(meanings), **kw).final


def hidden(state):
    return {h.fact: (h.axiom, h.because) for h in state.hidden}


def test_a1_on_top_of_container_is_on_top_of_content():
    s = final("hiding(bucket,ball) -> contained(bucket,ball)", "put_on_top(cup,bucket) -> on_top(cup,bucket)")
    assert hidden(s)["on_top(cup,ball)"] == ("A1", ("contained(bucket,ball)", "on_top(cup,bucket)"))


def test_a2_containment_is_transitive():
    s = final("hiding(box,bucket) -> contained(box,bucket)", "hiding(bucket,ball) -> contained(bucket,ball)")
    assert hidden(s)["contained(box,ball)"] == ("A2", ("contained(bucket,ball)", "contained(box,bucket)"))


def test_a3_cutting_a_container_divides_its_content():
    s = final("hiding(ham,bread) -> contained(ham,bread)", "cut(knife,ham) -> divided(ham)")
    assert hidden(s)["divided(bread)"] == ("A3", ("contained(ham,bread)", "divided(ham)"))
    assert s.observed == ("contained(ham,bread)", "divided(ham)")


def test_a4_content_is_on_what_the_container_is_on():
    s = final("hiding(bucket,ball) -> contained(bucket,ball)", "put_on_top(bucket,plate) -> on_top(bucket,plate)")
    assert hidden(s)["on_top(ball,plate)"] == ("A4", ("contained(bucket,ball)", "on_top(bucket,plate)"))


def test_thesis_axioms_can_be_switched_off():
    s = final("hiding(ham,bread) -> contained(ham,bread)", "cut(knife,ham) -> divided(ham)",
              domain=Domain(thesis=False))
    assert "divided(bread)" not in s


def test_on_top_connects():
    s = final("put_on_top(cup,bowl) -> on_top(cup,bowl) & moved(cup)")
    assert hidden(s)["connected(cup,bowl)"] == ("on_top_connects", ("on_top(cup,bowl)",))


def test_take_down_ends_on_top():
    w = World.from_semantics(["put_on_top(cup,bowl) -> on_top(cup,bowl) & moved(cup)",
                              "take_down(cup,bowl) -> -connected(cup,bowl) & moved(cup)"])
    assert "on_top(cup,bowl)" in w.state(1)
    assert "on_top(cup,bowl)" not in w.final and "connected(cup,bowl)" not in w.final
    assert "moved(cup)" in w.final.observed


def test_content_moves_with_container():
    w = World.from_semantics(["hiding(bucket,ball) -> contained(bucket,ball) & moved(bucket)",
                              "push(hand,bucket) -> moved(bucket)"])
    assert "moved(ball)" not in w.state(1)          # hiding moves the bucket over the ball, not the ball
    assert hidden(w.final)["moved(ball)"] == ("content_moves_with_container", ("contained(bucket,ball)", "moved(bucket)"))


def test_chain_containment_inside_containment_cut_as_one():
    s = final("hiding(bread,ham) -> contained(bread,ham)", "hiding(ham,cheese) -> contained(ham,cheese)",
              "cut(knife,bread) -> divided(bread)")
    h = hidden(s)
    assert h["divided(ham)"][0] == "A3" and h["divided(cheese)"][0] == "A3"
    assert h["contained(bread,cheese)"][0] == "A2"


def test_chain_stack_on_hidden_object():
    s = final("hiding(bowl,apple) -> contained(bowl,apple)", "hiding(apple,seed) -> contained(apple,seed)",
              "put_on_top(lid,bowl) -> on_top(lid,bowl)")
    h = hidden(s)
    assert {"on_top(lid,apple)", "on_top(lid,seed)", "connected(lid,seed)"} <= set(h)


def test_derived_facts_do_not_outlive_their_premises():
    w = World.from_semantics(["hiding(bucket,ball) -> contained(bucket,ball)",
                              "put_on_top(cup,bucket) -> on_top(cup,bucket)",
                              "take_down(cup,bucket) -> -connected(cup,bucket)"])
    assert "on_top(cup,ball)" in w.state(2)
    assert "on_top(cup,ball)" not in w.final


def test_inertia_and_negative_effects():
    w = World.from_semantics(["cut(knife,cucumber) -> divided(cucumber)", "stir(spoon,bowl)",
                              "attach(cup,lid) -> connected(cup,lid)", "detach(cup,lid) -> -connected(cup,lid)"])
    assert all("divided(cucumber)" in w.state(t) for t in range(1, 5))
    assert "connected(cup,lid)" in w.state(3) and "connected(cup,lid)" not in w.state(4)
    assert w.primitive(0) == frozenset()


def test_initial_facts_and_json_contract():
    w = World.from_semantics(["cut(knife,ham) -> divided(ham)"], init=["contained(ham,bread)"])
    js = w.final.to_json()
    assert set(js) == {"observed", "hidden", "final"}
    assert js["observed"] == ["divided(ham)"]
    assert js["hidden"] == [{"fact": "divided(bread)", "because": ["contained(ham,bread)", "divided(ham)"], "axiom": "A3"}]
    assert js["final"] == ["contained(ham,bread)", "divided(bread)", "divided(ham)"]
    assert w.final.initial == ("contained(ham,bread)",)


def test_chunked_timeline_equals_single_chunk():
    seq = [f"put_on_top(cup{i},cup{i + 1}) -> on_top(cup{i},cup{i + 1}) & moved(cup{i})" for i in range(9)]
    seq += ["hiding(cup9,gem) -> contained(cup9,gem)", "take_down(cup0,cup1) -> -connected(cup0,cup1)"]
    one, many = World.from_semantics(seq, chunk=1000), World.from_semantics(seq, chunk=3)
    for t in range(len(seq) + 1):
        assert one.state(t) == many.state(t)


def test_queries_with_bindings():
    w = World.from_semantics(["hiding(bucket,ball) -> contained(bucket,ball)",
                              "put_on_top(cup,bucket) -> on_top(cup,bucket)"])
    assert w.holds("on_top(x,y)") == [{"x": "cup", "y": "ball"}, {"x": "cup", "y": "bucket"}]
    assert w.holds("on_top(cup,ball)") == [{}]
    assert w.holds("on_top(ball,cup)") == []
    assert w.holds("contained(x,ball) & -on_top(x,cup)") == [{"x": "bucket"}]
    assert w.holds("on_top(cup,y) | contained(y,ball)", 1) == [{"y": "bucket"}]
    assert w.holds("exists y.on_top(x,y)", 0) == []
    with pytest.raises(ReasoningError, match="binds"):
        w.holds("-on_top(x,cup)")
    with pytest.raises(ReasoningError, match="outside"):
        w.holds("on_top(x,y)", 7)


def test_containment_cycle_is_explained():
    with pytest.raises(InconsistencyError) as info:
        World.from_semantics(["hiding(bucket,ball) -> contained(bucket,ball)",
                              "hiding(ball,bucket) -> contained(ball,bucket)"])
    text = "\n".join(info.value.explanation)
    assert "acyclic" in text or "irreflexive" in text
    assert "step 1: hiding(bucket,ball)" in text and "step 2: hiding(ball,bucket)" in text


def test_stack_cycle_is_explained():
    with pytest.raises(InconsistencyError) as info:
        World.from_semantics(["put_on_top(cup,bowl) -> on_top(cup,bowl)", "put_on_top(bowl,plate) -> on_top(bowl,plate)",
                              "put_on_top(plate,cup) -> on_top(plate,cup)"])
    exp = info.value.explanation
    assert exp[0].startswith("on_top is acyclic")
    assert sum("is an effect of step" in line for line in exp) == 3


def test_effect_contradicted_by_axioms_is_explained():
    with pytest.raises(InconsistencyError) as info:
        World.from_semantics(["hiding(bucket,ball) -> contained(bucket,ball)",
                              "put_on_top(cup,bucket) -> on_top(cup,bucket)", "lift(cup,ball) -> -on_top(cup,ball)"])
    exp = info.value.explanation
    assert "A1" in exp[1] and "step 3" in exp[-1]


def test_conflicting_effects_are_explained():
    with pytest.raises(InconsistencyError, match="conflicting effects"):
        World.from_semantics(["flip(cup,lid) -> connected(cup,lid) & -connected(cup,lid)"])


def test_bad_observations_are_refused():
    with pytest.raises(ReasoningError, match="free variables"):
        World.from_semantics(["cut(x,cucumber) -> divided(cucumber)"])
    with pytest.raises(ReasoningError, match="not ground"):
        World.from_semantics([r"\x.cut(x,cucumber)"])


def test_packed_independent_scenes_equal_the_plain_timeline():
    scenes = []
    for g in range(4):
        c, a, b, lid, knife = (f"pot{g}", f"ball{g}", f"bag{g}", f"lid{g}", f"knife{g}")
        scenes.append([f"hiding({b},{a}) -> contained({b},{a}) & moved({b})",
                       f"hiding({c},{b}) -> contained({c},{b}) & moved({c})",
                       f"put_on_top({lid},{c}) -> on_top({lid},{c}) & moved({lid})",
                       f"cut({knife},{c}) -> divided({c})",
                       f"take_down({lid},{c}) -> -connected({lid},{c}) & moved({lid})",
                       f"push({knife},{c}) -> moved({c})"])
    seq = [scenes[i % 4][i // 4] for i in range(24)]
    seq.insert(10, "hiding(pot1,pot2) -> contained(pot1,pot2) & moved(pot1)")  # joins two scenes
    packed, plain = World.from_semantics(seq, chunk=3), World.from_semantics(seq, pack=False)
    for t in range(len(seq) + 1):
        assert packed.state(t) == plain.state(t)
    assert "moved(ball2)" in {h.fact for h in packed.final.hidden}
