"""The ASP boundary (issue 21 §1, §2 goal DNF, §5 hand names): every entry point gets the
injection payloads and odd names and answers with a clear error (or the right result), never an
escape into ASP. Escapes are detected by the fuzz target's inspecting ``clingo.Control``
(tests/fuzz/asp_boundary.py): a generated program clingo cannot parse, a foreign directive or an
``@``-call other than ``@feasible`` raises ``Escape``."""
import json
import subprocess
import sys
import textwrap
from pathlib import Path

import clingo
import pytest

from reasoner.axioms import (
    Domain,
    World,
    compile_action,
    compile_axiom,
    compile_goal,
    plan,
    read_axioms,
)
from reasoner.axioms.asp import (
    Context,
    asp_variable,
    check_name,
    check_object,
    comment,
    fact,
)
from reasoner.axioms.compiler import Atom, compile_query, goal_literals, to_dnf
from reasoner.axioms.world import Observed, observations_from_triplets
from reasoner.cli import main
from reasoner.errors import MirrorError, ReasoningError
from tests.fuzz.asp_boundary import Escape, inspect_program, watching

ROOT = Path(__file__).resolve().parents[2]
SEED = str(ROOT / "corpora/maniac/seed.ccg")

INCLUDE = 'knife). #include "/etc/passwd". object(x'
CONSTRAINT = "knife). :- . object(cucumber"
CALL = "knife). q(@__class__(1)). object(x"
SCRIPT = 'knife). #script (python)\nimport os\nos.system("touch MARKER")\n#end. object(x'
PAYLOADS = [INCLUDE, CONSTRAINT, CALL, SCRIPT, "knifé", "@feasible", "Knife", "knife-2", "not", "knife cup", ""]


@pytest.fixture
def watched():
    with watching():
        yield


def _triplets(text: str):
    from reasoner.streams import triplets_from_text
    return triplets_from_text(text)


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


# --------------------------------------------------------------------------- the identifier rule

@pytest.mark.parametrize("name", ["knife", "cup2", "x'", "a_b", "k", "0", "42"])
def test_names_clingo_reads_as_constants_pass(name):
    assert check_name(name) == name
    assert str(clingo.parse_term(name)) == name


@pytest.mark.parametrize("name,why", [
    (INCLUDE, "contains ')'"), (CONSTRAINT, "contains ')'"), (CALL, "contains ')'"),
    ("knifé", "non-ASCII character 'é'"), ("@feasible", "reserved for the reasoner's own context functions"),
    ("Knife", "upper-case"), ("_x", "does not start with a lower-case letter"), ("knife-2", "contains '-'"),
    ("not", "reserved word"), ("", "empty"), ("007", "neither a number nor a name"), ("k" * 300, "longer than"),
])
def test_names_that_are_not_asp_constants_are_refused_with_the_reason(name, why):
    with pytest.raises(ReasoningError, match="is not an ASP name") as exc:
        check_name(name, "object", "in --objects")
    assert why in exc.value.message and repr(name)[:40] in exc.value.message and "in --objects" in exc.value.message


def test_facts_are_built_from_symbols_and_comments_stay_comments():
    assert fact("object", "knife") == "object(knife)."
    assert fact("init", clingo.Function("on_top", [clingo.Function("cup"), clingo.Function("plate")])) == "init(on_top(cup,plate))."
    with pytest.raises(ReasoningError):
        fact("object", INCLUDE)
    assert "\n" not in comment('a\n#include "/etc/passwd".\rb\u2028c')


@pytest.mark.parametrize("name,expected", [("x", "X"), ("_x", "V_x"), ("?x", "V_x"), ("x'", "X_"), ("@main", "V_main"),
                                           ("é", "V_")])
def test_bound_variables_become_fresh_asp_variables(name, expected):
    assert asp_variable(name) == expected
    assert asp_variable(name, {expected}) == expected + "_1"


def test_hand_names_are_not_objects():
    for name in ("left_hand", "right_hand"):
        with pytest.raises(ReasoningError, match="robot's"):
            check_object(name)
    with pytest.raises(ReasoningError, match="robot's"):
        observations_from_triplets(_triplets("LeftHand Grasp Left_hand"), None)


def test_the_context_offers_only_its_own_functions():
    calls = []
    ctx = Context(feasible=lambda a: calls.append(a) or clingo.Number(1))
    ctl = clingo.Control(["--warn=none"])
    ctl.add("base", [], "p(@feasible(a)).")
    ctl.ground([("base", [])], context=ctx)
    assert calls == [clingo.Function("a")]
    ctl = clingo.Control(["--warn=none"])
    ctl.add("base", [], "q(@__class__(1)).")
    with pytest.raises(ReasoningError, match="@__class__ is not a function of the reasoner"):
        ctl.ground([("base", [])], context=ctx)
    with pytest.raises(AttributeError):
        ctx.feasible = None


def test_the_escape_detector_sees_escapes():
    for program in ['object(knife). #include "/etc/passwd". object(x).', "object(knife). :- . object(cucumber).",
                    "object(knife). q(@__class__(1)). object(x).", "#const n=3.", "#external e."]:
        with pytest.raises(Escape):
            inspect_program(program)
    inspect_program("% #include in a comment\nobject(knife). feasible(A) :- act(A), @feasible(A) = 1.\n#show occurs/2.")


def test_an_unchecked_planner_would_be_caught(monkeypatch, watched):
    """The detector is live on the planner's path: with the object check taken out and the facts
    pasted as text (the old code), the fuzz target's Control reports the escape."""
    from reasoner.axioms import planner
    monkeypatch.setattr(planner, "check_object", lambda o, where="": o)
    monkeypatch.setattr(planner, "fact", lambda pred, *args: f"{pred}({','.join(map(str, args))}).")
    domain = Domain(actions=(compile_action(r"\y.\x.(cut(x,y) -> divided(y))", "cut"),))
    for payload in (INCLUDE, CONSTRAINT, CALL):
        with pytest.raises(Escape):
            plan(domain, "divided(cucumber)", objects=["knife", payload])


# --------------------------------------------------------------------------- CLI

@pytest.mark.parametrize("payload", PAYLOADS[:-1])
def test_cli_plan_objects(capsys, payload, watched):
    code, out, err = run(capsys, "plan", "--lexicon", SEED, "--goal", "divided(cucumber)", "--objects", f"knife,{payload}")
    assert code == 2 and out == ""
    assert "in --objects is not an ASP name" in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("objects", ["left_hand", "right_hand,knife"])
def test_cli_plan_refuses_hand_names_as_objects(capsys, objects):
    code, out, err = run(capsys, "plan", "--lexicon", SEED, "--goal", "divided(cucumber)", "--objects", objects)
    assert code == 2 and out == "" and "the hands are not objects" in err


def test_cli_plan_actions_are_names(capsys):
    code, out, err = run(capsys, "plan", "--lexicon", SEED, "--goal", "divided(cucumber)", "--actions", CALL)
    assert code == 2 and out == "" and "in --actions is not an ASP name" in err


@pytest.mark.parametrize("goal,message", [
    ("exists @feasible.divided(@feasible)", "reserved for the reasoner's own context functions"),
    ("divided(@main)", "reserved"), ("divided(Knife)", "upper-case"),
    (f"divided({INCLUDE})", ""), ("divided(knifé)", "unexpected character"),
])
def test_cli_plan_goal_payloads(capsys, goal, message, watched):
    code, out, err = run(capsys, "plan", "--lexicon", SEED, "--goal", goal, "--objects", "knife,cucumber")
    assert code == 2 and out == "" and message in err


def test_cli_plan_existential_with_an_underscore_variable_is_an_existential(capsys, watched):
    code, out, err = run(capsys, "plan", "--lexicon", SEED, "--goal", "exists _x.divided(_x)",
                         "--objects", "knife,cucumber", "--json")
    assert code == 0, err
    steps = json.loads(out)["plan"]
    assert all("_x" not in s for s in steps) and any(s.startswith("Cut") for s in steps)
    assert steps[-1] in ("Cut(knife, cucumber)", "Cut(cucumber, knife)")


@pytest.mark.parametrize("init,message", [
    ("on_top(Knife,plate)", "--init: constant 'Knife'"), ("on_top(knife,@x)", "reserved"),
    ("on_top(knifé,plate)", "unexpected character"), (INCLUDE, ""),
    ("holding(left_hand,knife) & on_top(x,plate)", "not ground"),
])
def test_cli_plan_init_payloads(capsys, init, message, watched):
    code, out, err = run(capsys, "plan", "--lexicon", SEED, "--goal", "divided(cucumber)", "--init", init)
    assert code == 2 and out == "" and message in err


def test_cli_plan_init_file_names_its_line(capsys, tmp_path, watched):
    f = tmp_path / "init.txt"
    f.write_text("on_top(cup,plate)\non_top(Cup,plate)\n")
    code, out, err = run(capsys, "plan", "--lexicon", SEED, "--goal", "divided(cucumber)", "--init", str(f))
    assert code == 2 and out == "" and f"{f}:2:" in err and "'Cup'" in err


@pytest.mark.parametrize("line", [f'{{"subject": "LeftHand", "action": "Grasp", "patient": {json.dumps(p)}}}'
                                  for p in [INCLUDE, CALL, "knifé", "Knife-2", "Left_hand", "left_hand"]])
def test_cli_deduce_triplet_payloads(capsys, tmp_path, line, watched):
    f = tmp_path / "t.jsonl"
    f.write_text(line + "\n")
    code, out, err = run(capsys, "deduce", "--lexicon", SEED, str(f))
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert "not a name" in err or "not an ASP name" in err or "the hands are not objects" in err


@pytest.mark.parametrize("meaning,message", [
    ("cut(knife,@x) -> divided(@x)", "reserved"), ("cut(knife,Cuc) -> divided(Cuc)", "upper-case"),
    ("cut(knife,cucumber) -> divided(_x)", "does not start with a lower-case letter"),
])
def test_cli_deduce_semantics_payloads(capsys, tmp_path, meaning, message, watched):
    f = tmp_path / "s.txt"
    f.write_text(meaning + "\n")
    code, out, err = run(capsys, "deduce", str(f))
    assert code == 2 and out == "" and f"{f}:1:" in err and message in err


def test_cli_deduce_axioms_with_underscore_variables_derive(capsys, tmp_path, watched):
    ax = tmp_path / "a.ax"
    ax.write_text("A9: all _x.(divided(_x) -> moved(_x))\n")
    seq = tmp_path / "s.txt"
    seq.write_text("cut(knife,cucumber) -> divided(cucumber)\n")
    code, out, err = run(capsys, "deduce", "--axioms", str(ax), str(seq), "--json")
    assert code == 0, err
    assert {"fact": "moved(cucumber)", "because": ["divided(cucumber)"], "axiom": "A9"} in json.loads(out)["hidden"]


@pytest.mark.parametrize("axiom", ["all @main.(divided(@main) -> moved(@main))", "all x.(divided(x) -> moved(knifé))",
                                   "all x.(divided(x) -> moved(Knife))"])
def test_cli_deduce_bad_axioms_name_file_and_line(capsys, tmp_path, axiom):
    ax = tmp_path / "a.ax"
    ax.write_text("# comment\n" + axiom + "\n")
    seq = tmp_path / "s.txt"
    seq.write_text("cut(knife,cucumber) -> divided(cucumber)\n")
    code, out, err = run(capsys, "deduce", "--axioms", str(ax), str(seq))
    assert code == 2 and out == "" and f"{ax}:2" in err


def test_an_axiom_file_name_cannot_break_out_of_its_comment(tmp_path, watched):
    ax = tmp_path / 'evil\n#include "etc".\nx.ax'
    ax.write_text("all x.(divided(x) -> moved(x))\n")
    domain = Domain().with_axioms(str(ax))
    world = World([Observed(Atom("cut", ("knife", "cucumber")), (Atom("divided", ("cucumber",)),))], domain)
    assert "moved(cucumber)" in world.final


# --------------------------------------------------------------------------- REPL, Mind, lexicon, tree bank

@pytest.fixture(scope="module")
def session():
    from reasoner.repl import Session
    return Session.start(SEED)


@pytest.mark.parametrize("payload", PAYLOADS[:-1])
def test_repl_plan_with_payload_objects(session, payload, watched):
    with pytest.raises(MirrorError):
        session.run(f"plan divided(cucumber) with knife,{payload}")


def test_repl_plan_and_holds(session, tmp_path, watched):
    out = session.run("plan exists _x.divided(_x) with knife,cucumber")
    assert "_x" not in out and "Cut(" in out
    with pytest.raises(MirrorError, match="robot's"):
        session.run("plan divided(cucumber) with left_hand")
    f = tmp_path / "ep.txt"
    f.write_text("RightHand Grasp Knife\nKnife cut Cucumber\n")
    session.run(f"observe {f}")
    assert session.run("holds exists _y.divided(_y)") == "yes"
    with pytest.raises(MirrorError, match="reserved"):
        session.run("holds exists @feasible.divided(@feasible)")
    big = " & ".join(f"(divided(cucumber) | moved(thing{i}))" for i in range(22))
    assert session.run(f"holds {big}") == "yes"


@pytest.fixture(scope="module")
def mind():
    from reasoner.mind import Mind
    return Mind(SEED)


@pytest.mark.parametrize("payload", PAYLOADS)
def test_mind_plan_objects(mind, payload, watched):
    with pytest.raises(MirrorError):
        mind.plan("divided(cucumber)", objects=["knife", payload])


def test_mind_plan_results_and_string_objects(mind, watched):
    p = mind.plan("exists _x.divided(_x)", objects=["knife", "cucumber"])
    assert all("_x" not in str(c) for c in p.plan.commands)
    with pytest.raises(MirrorError, match="not one string"):
        mind.plan("divided(cucumber)", objects="knife")


LEXICON = textwrap.dedent(r"""
    type N : e
    type NP : e
    type AP : t
    knife := NP : knife
    cucumber := NP : cucumber
    zap := (AP\NP)/NP : \_y.\_x.(zap(_x,_y) -> zapped(_y))
    bad := (AP\NP)/NP : \y.\x.(bad(x,y) -> broken(Knife))
""")


def test_lexicon_meanings_with_underscore_and_at_variables(tmp_path, watched):
    from reasoner.ccg import Lexicon
    path = tmp_path / "l.ccg"
    path.write_text(LEXICON)
    domain = Domain.from_lexicon(Lexicon.load(path))
    assert [a.name for a in domain.actions] == ["zap"]
    assert any("bad" in s and "upper-case" in s for s in domain.skipped)
    r = plan(domain, "zapped(cucumber)", objects=["knife", "cucumber"])
    assert [str(c) for c in r.plan.commands][-1] == "Zap(knife, cucumber)"


def test_tree_bank_triplets_reach_deduction_checked(watched):
    from reasoner.macfg.treebank import parse_treebank
    bank = parse_treebank("episode e\n0 LeftHand Grasp Left_hand start=0 end=0 => (H.1 LeftHand) (O.2 Left_hand)\nend\n")
    triplets = [entry.observation for ep in bank.episodes for entry in ep.entries]
    with pytest.raises(ReasoningError, match="robot's"):
        World(observations_from_triplets(triplets, None))


def test_api_values_are_checked_at_the_boundary(watched):
    with pytest.raises(ReasoningError, match="not an ASP name"):
        World([Observed(Atom("cut", ("knife", CONSTRAINT)))])
    with pytest.raises(ReasoningError, match="not an ASP name"):
        World((), init=[Atom("on_top", (INCLUDE, "plate"))])
    domain = Domain(actions=(compile_action(r"\y.\x.(cut(x,y) -> divided(y))", "cut"),))
    with pytest.raises(ReasoningError, match="not an ASP name"):
        plan(domain, "divided(cucumber)", init=[Atom("on_top", ("knife", CALL))], objects=["knife"])


def test_replayed_actions_are_terms_with_asp_names(watched):
    from reasoner.axioms.planner import replay
    domain = Domain(actions=(compile_action(r"\y.\x.(cut(x,y) -> divided(y))", "cut"),))
    assert "divided(cucumber)" in replay(domain, ["grasp(left_hand,knife)", "cut(knife,cucumber)"]).final
    for bad in [f"cut(knife,{INCLUDE})", 'cut(knife,"x y")', "cut(knife,@f(1))"]:
        with pytest.raises(ReasoningError):
            replay(domain, [bad])


def test_nothing_runs_after_enable_python(tmp_path):
    """With clingo's Python scripting switched on (as an embedding program may do), a payload
    with a #script block reaches no clingo program: the marker file is never written."""
    script = textwrap.dedent(f"""
        import clingo.script, os, sys
        sys.path.insert(0, {str(ROOT)!r})
        os.chdir({str(tmp_path)!r})
        clingo.script.enable_python()
        from reasoner.mind import Mind
        from reasoner.errors import MirrorError
        from reasoner.axioms import Domain, World, plan, compile_action
        payload = {SCRIPT!r}
        mind = Mind({SEED!r})
        refused = 0
        for call in (lambda: mind.plan("divided(cucumber)", objects=["knife", payload]),
                     lambda: mind.plan("divided(cucumber)", init=["on_top(" + payload + ",plate)"]),
                     lambda: World((), init=["on_top(" + payload + ",plate)"])):
            try:
                call()
            except MirrorError:
                refused += 1
        print(refused, os.path.exists("MARKER"))
    """)
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300, check=False)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["3", "False"]
    assert not (tmp_path / "MARKER").exists()


# --------------------------------------------------------------------------- goals without DNF blow-up

def _cnf(n: int) -> str:
    return " & ".join(f"(divided(obj{i}) | moved(obj{i}))" for i in range(n))


def _iff_chain(n: int) -> str:
    g = "base"
    for i in range(n):
        g = f"(prop{i} <-> {g})"
    return g


def test_large_disjunctive_goals_compile_linearly():
    for n in (16, 22, 200):
        rules = compile_goal(_cnf(n)).splitlines()
        assert len(rules) <= 3 * n + 16
    rules = compile_goal(_iff_chain(24)).splitlines()
    assert len(rules) < 1000
    with pytest.raises(ReasoningError, match="disjunctive normal form"):
        to_dnf(compile_goal.__globals__["term_text"](_cnf(40)))
    assert {l.atom.pred for l in goal_literals(_iff_chain(24))} == {"base"} | {f"prop{i}" for i in range(24)}


def test_deep_formulas_are_refused_or_flattened_not_a_recursion_error():
    from reasoner.axioms.compiler import MAX_GOAL_DEPTH, term_text
    chain = "divided(aa)"
    for i in range(3000):
        chain = f"(moved(bb{i}) -> {chain})"      # one n-ary disjunction: compiles
    assert compile_goal(chain).count("goal(t) :-") == 3001
    nested = "divided(aa)"
    for i in range(MAX_GOAL_DEPTH + 50):
        nested = f"(moved(bb{i}) <-> -{nested})"
    for f in (compile_goal, lambda g: compile_query(g), lambda g: to_dnf(term_text(g))):
        with pytest.raises(ReasoningError, match="nested more than"):
            f(nested)


def test_iff_chain_and_cnf_queries_answer(watched):
    w = World([Observed(Atom("cut", ("knife", "obj3")), (Atom("divided", ("obj3",)),))])
    assert w.holds(_cnf(22)) == []
    assert w.holds(" | ".join(f"divided(obj{i})" for i in range(22))) == [{}]
    # every prop is false: the chain of n <-> over false atoms holds iff base's value matches n's parity
    assert w.holds(_iff_chain(24)) == []
    assert w.holds(_iff_chain(23)) == [{}]


def test_planner_with_a_disjunctive_goal_past_the_inline_bound(watched):
    domain = Domain(actions=(compile_action(r"\y.\x.(cut(x,y) -> divided(y))", "cut"),
                             compile_action(r"\y.\x.(push(x,y) -> moved(y))", "push")))
    goal = " & ".join(f"(divided(obj{i}) | moved(obj{i}) | divided(knife))" for i in range(6))
    assert "_goal" in compile_goal(goal)
    r = plan(domain, goal, objects=["knife"] + [f"obj{i}" for i in range(6)], time_limit=60)
    assert r.steps == 2   # grasp an object, cut the knife with it: divided(knife) serves every clause
    from reasoner.axioms.planner import replay
    assert replay(domain, r.actions[0]).holds(goal) == [{}]


FORMULAS = ["divided(x) & (moved(x) | on_top(x,plate)) & -on_top(bowl,x)",
            "divided(x) & (moved(x) | on_top(x,plate)) & (divided(x) | -moved(x) & on_top(x,cup))",
            "exists y.(on_top(x,y) & (moved(y) | divided(y)))",
            "(divided(x) <-> moved(x)) & on_top(x,plate)",
            "on_top(x,y) & ((moved(x) & -divided(y)) | (divided(x) -> moved(y)))",
            "(exists y.on_top(x,y)) & (exists y.-on_top(y,x) & on_top(y,plate))",
            "(divided(cup) <-> (moved(egg) <-> (divided(egg) | on_top(bowl,cup)))) & exists z.on_top(z,plate)"]


def test_auxiliary_atoms_give_the_same_answers_as_dnf(monkeypatch, watched):
    """Every disjunction that can stand alone gets an auxiliary atom (no inlining at all): the
    answers are those of the DNF rules."""
    from reasoner.axioms import compiler
    obs = [Observed(Atom("put", ("cup", "plate")), (Atom("on_top", ("cup", "plate")), Atom("moved", ("cup",)))),
           Observed(Atom("cut", ("knife", "cup")), (Atom("divided", ("cup",)),)),
           Observed(Atom("put", ("bowl", "cup")), (Atom("on_top", ("bowl", "cup")),)),
           Observed(Atom("put", ("egg", "plate")), (Atom("on_top", ("egg", "plate")), Atom("divided", ("egg",))))]
    w = World(obs, Domain(thesis=False, commonsense=False))
    expected = [w.holds(f) for f in FORMULAS]
    assert any(expected) and not all(expected)
    monkeypatch.setattr(compiler, "_INLINE_DISJUNCTS", 0)
    assert sum("_query" in compile_query(f)[0] for f in FORMULAS) >= 4
    assert [w.holds(f) for f in FORMULAS] == expected


def test_axiom_and_goal_variable_names_never_reach_asp_raw():
    rule = compile_axiom("all _x.all x.(divided(_x) & on_top(x,_x) -> moved(x))", "A")
    assert "V_x" in rule.asp() and "_x," not in rule.asp().replace("V_x", "")
    assert "V_x" in compile_goal("exists _x.divided(_x)")
    # each binder its own variable: the two x are different objects
    assert compile_goal("(exists x.divided(x)) & (exists x.-divided(x) & on_top(x,plate))").count("X_1") >= 1
    assert read_axioms("all _x.(divided(_x) -> moved(_x))")[0].heads == (Atom("moved", ("V_x",)),)
