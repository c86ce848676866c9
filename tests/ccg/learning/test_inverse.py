from reasoner import logic
from reasoner.ccg.inverse import MAX_CANDIDATES, canonical, inverse_left, inverse_right

P = logic.parse


def _ok(f, g, h):
    return logic.alpha_equivalent(logic.normalize(logic.App(P(f) if isinstance(f, str) else f, P(g) if isinstance(g, str) else g)), P(h))


def test_inverse_left_abstracts_the_argument():
    h = "chopping(cleaver,carrot) -> divided(carrot)"
    fs = inverse_left(h, "carrot")
    assert str(fs[0]) == r"\x.(chopping(cleaver,x) -> divided(x))"
    # the partial abstractions come after the most general one, all verified
    assert {str(f) for f in fs[1:]} == {r"\x.(chopping(cleaver,x) -> divided(carrot))",
                                        r"\x.(chopping(cleaver,carrot) -> divided(x))"}
    assert all(_ok(f, "carrot", h) for f in fs)


def test_inverse_left_under_a_lambda_gives_the_action_form():
    k = inverse_left("take_down(cup,bucket) -> -connected(cup,bucket) & moved(cup)", "cup")[0]
    f = inverse_left(k, "bucket")[0]
    assert logic.alpha_equivalent(f, P(r"\y.\x.(take_down(x,y) -> (-connected(x,y) & moved(x)))"))


def test_inverse_left_function_argument():
    # G is itself a function: F = \v.v(knife) style problems come from solve_function
    fs = inverse_left("cut(knife,tomato)", r"\x.cut(x,tomato)")
    assert fs and all(_ok(f, r"\x.cut(x,tomato)", "cut(knife,tomato)") for f in fs)


def test_inverse_left_no_solution():
    assert inverse_left("cut(knife,cucumber)", "tomato") == ()
    assert inverse_left("moved(cup)", r"\x.divided(x)") == ()


def test_inverse_left_bound():
    h = "p(apple,apple,apple,apple) & q(apple)"   # five occurrences: only the full abstraction (no subsets)
    fs = inverse_left(h, "apple")
    assert len(fs) == 1
    h4 = "p(apple,apple,apple,apple)"
    assert len(inverse_left(h4, "apple")) == MAX_CANDIDATES
    assert len(inverse_left(h4, "apple", limit=2)) == 2


def test_inverse_right():
    assert inverse_right(r"\x.cut(x,tomato)", r"\y.\x.cut(x,y)") == (P("tomato"),)
    g = inverse_right("cut(knife,cucumber) -> divided(cucumber)", r"\P.P(knife)")
    assert len(g) == 1 and str(g[0]) == r"\x.(cut(x,cucumber) -> divided(cucumber))"


def test_inverse_right_no_solution():
    assert inverse_right("moved(cup)", r"\x.divided(x)") == ()
    assert inverse_right("moved(cup)", r"\x.moved(box)") == ()     # F ignores its argument


def test_canonical_names():
    assert str(canonical(P(r"\a.\b.cut(b,a)"))) == r"\y x.cut(x,y)"
    t = P(r"\a.\b.(cut(b,a) & all x.p(x))")
    assert logic.alpha_equivalent(canonical(t), t)
