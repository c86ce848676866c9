"""The fuzz target of the ASP boundary (issue 21): names, variables and meanings through plan/deduce.

An input is up to five lines, each fed to the reasoner as a user's text would be::

    objects (comma-separated)      ->  World/plan objects (``mirror plan --objects``, ``Mind.plan``)
    goal formula                   ->  World.holds (the REPL's ``holds``) and plan (``--goal``)
    meaning of one action          ->  compile_action (a lexicon entry's meaning)
    axiom                          ->  read_axioms (an ``--axioms`` file's line)
    initial facts ('a & b')        ->  World/plan init (``--init``)

Each object is also observed being grasped (a triplet ``LeftHand Grasp <object>``), so the
triplet reader's names reach deduction too. Beyond the harness's invariant (a result or a
``MirrorError``), the target raises ``Escape`` when text got into ASP as syntax: a generated
program clingo cannot parse or ground (a syntax error there means something reached clingo
unescaped), a directive other than the reasoner's own (``#include``, ``#script``, ``#const``,
``#external``, ...) or a call of an ``@``-function other than ``@feasible``. Programs are
inspected by wrapping ``clingo.Control`` while the input runs; the shipped encodings are left
out of the inspection (they are code).
"""
from __future__ import annotations

from contextlib import contextmanager

import clingo
from clingo import ast

#: The directives the reasoner's generated programs use (anything else came from user text).
_ALLOWED = {ast.ASTType.Rule, ast.ASTType.Program, ast.ASTType.ShowSignature, ast.ASTType.Minimize, ast.ASTType.Defined,
            getattr(ast.ASTType, "Comment", ast.ASTType.Rule)}


class Escape(AssertionError):
    """User text reached clingo as ASP syntax (never a ``MirrorError``: the harness reports it)."""


def _shipped() -> list[str]:
    from reasoner.axioms.asp import ENCODINGS, encoding
    return sorted((encoding(n) for n in ENCODINGS), key=len, reverse=True)


def _walk(node, found: list[str]) -> None:
    if isinstance(node, ast.AST):
        if node.ast_type == ast.ASTType.Function and getattr(node, "external", 0):
            found.append(node.name)
        for key in node.child_keys:
            _walk(getattr(node, key), found)
    elif isinstance(node, (list, tuple, ast.ASTSequence)):
        for x in node:
            _walk(x, found)


def _code(text: str) -> str:
    """``text`` without its strings and comments (what clingo reads as syntax)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if c == '"':
            i += 1
            while i < n and text[i] != '"':
                i += 2 if text[i] == "\\" else 1
            i += 1
            out.append('""')
        elif text.startswith("%*", i):
            end = text.find("*%", i + 2)
            i = n if end < 0 else end + 2
        elif c == "%":
            end = text.find("\n", i)
            i = n if end < 0 else end
        else:
            out.append(c)
            i += 1
    return "".join(out)


def inspect_program(text: str) -> None:
    """Raise ``Escape`` when a generated program has a foreign directive, an ``@``-call other
    than ``@feasible`` or an integrity constraint with an empty body (``:- .``)."""
    for enc in _shipped():
        text = text.replace(enc, "")
    code = _code(text)
    for word in ("#include", "#script"):   # checked before parsing: the parser would act on them
        if word in code:
            raise Escape(f"a generated program contains {word}")
    statements: list = []
    try:
        ast.parse_string(text, statements.append)
    except RuntimeError as exc:
        raise Escape(f"a generated program is not valid ASP ({exc}): {text[:300]!r}") from None
    for st in statements:
        if st.ast_type not in _ALLOWED:
            raise Escape(f"a generated program contains the directive {str(st)[:120]!r}")
        if st.ast_type == ast.ASTType.Rule and not st.body and st.head.ast_type == ast.ASTType.Literal \
                and st.head.atom.ast_type == ast.ASTType.BooleanConstant:
            raise Escape(f"a generated program contains the rule {str(st)!r}")
        calls: list[str] = []
        if "@" in code:   # no '@' outside strings and comments: no call to look for
            _walk(st, calls)
        if any(c != "feasible" for c in calls):
            raise Escape(f"a generated program calls @{calls[0]}: {str(st)[:120]!r}")


class _Watched(clingo.Control):
    """A Control whose programs are inspected and whose parse/ground failures are escapes."""

    def add(self, *args, **kw):
        program = kw.get("program", args[-1] if args else "")
        inspect_program(program)
        try:
            return super().add(*args, **kw)
        except RuntimeError as exc:
            raise Escape(f"clingo rejected a generated program: {exc}") from None

    def ground(self, *args, **kw):
        try:
            return super().ground(*args, **kw)
        except RuntimeError as exc:
            raise Escape(f"clingo could not ground a generated program: {exc}") from None


@contextmanager
def watching():
    """``clingo.Control`` is the inspecting one inside the block (the reasoner looks it up at call time)."""
    original = clingo.Control
    clingo.Control = _Watched
    try:
        yield
    finally:
        clingo.Control = original


_CUT = r"\y.\x.(cut(x,y) -> divided(y))"


def check(text: str) -> None:
    """One input through deduction, queries and planning (see the module's docstring). Each stage
    runs even when an earlier one refused its part (a ``MirrorError``), so one input reaches
    several entry points; the first refusal is raised at the end."""
    from reasoner.axioms import Domain, World, compile_action, plan, read_axioms
    from reasoner.axioms.compiler import ground_atom
    from reasoner.axioms.world import observations_from_triplets
    from reasoner.errors import MirrorError
    from reasoner.observations import Triplet

    lines = (text.split("\n") + [""] * 5)[:5]
    objects_line, goal, meaning, axiom, init = lines
    objects = [o.strip() for o in objects_line.split(",") if o.strip()][:6]
    refused: list[MirrorError] = []

    def stage(fn, default=None):
        try:
            return fn()
        except MirrorError as exc:
            refused.append(exc)
            return default

    with watching():
        actions = [compile_action(_CUT, "cut")]
        if meaning.strip():
            actions += stage(lambda: [compile_action(meaning, "zap")], [])
        rules = stage(lambda: tuple(read_axioms(axiom)), ()) if axiom.strip() else ()
        domain = Domain(actions=tuple(actions), axioms=rules)
        facts = stage(lambda: [str(ground_atom(p)) for p in init.split("&")], []) if init.strip() else []
        observed = []
        for o in objects[:3]:
            observed += stage(lambda o=o: observations_from_triplets([Triplet(subject="LeftHand", action="Grasp",
                                                                              patient=o)], None), [])
        world = stage(lambda: World(observed, domain, facts))
        if world is not None:
            stage(lambda: world.final)
            if goal.strip():
                stage(lambda: world.holds(goal))
        if goal.strip():
            stage(lambda: plan(domain, goal, init=facts, objects=objects, horizon=2, time_limit=3, tie_break=False))
        elif objects:
            stage(lambda: plan(domain, "exists x.divided(x)", objects=objects, horizon=2, time_limit=3,
                               tie_break=False))
    if refused:
        raise refused[0]


#: Seeds: valid inputs and the payloads of issue 21.
SEEDS = (
    "knife,cucumber\ndivided(cucumber)\n\\y.\\x.(zap(x,y) -> zapped(y))\nall x.(divided(x) -> moved(x))\non_top(cup,plate)",
    "knife,cucumber\nexists _x.divided(_x)\n\\_y.\\_x.zap(_x,_y)\nall _x.(zapped(_x) -> moved(_x))\n",
    'knife). #include "/etc/passwd". object(x\ndivided(cucumber)',
    "knife). :- . object(cucumber\ndivided(cucumber)",
    "knife). q(@__class__(1)). object(x\ndivided(cucumber)",
    "knifé\ndivided(knifé)",
    "knife,cucumber\nexists @feasible.divided(@feasible)\n\\@y.\\@x.zap(@x,@y)\nall @main.(divided(@main) -> moved(@main))",
    "Left_hand,left_hand\non_top(left_hand,plate)\n\n\nholding(left_hand,knife)",
    "knife,cucumber\n(divided(cucumber) | moved(cucumber)) & (divided(knife) | moved(knife)) & (pp <-> (qq <-> rr))",
)

#: Tokens the mutator splices in: ASP syntax, reserved names, variables and odd characters.
TOKENS = [")", "(", ".", ",", ":-", "#include \"/etc/passwd\"", "#script (python) import os #end", "#const n=1.",
          "#external e.", "@__class__(1)", "@feasible", "@main", "_x", "_", "'", "\"", "%", "%*", "X", "Knife",
          "left_hand", "LeftHand", "not", "0", "007", "é", "λ", "exists _x.", "all _y.", "\\_z.", "<->", "|", "&",
          "-", "=", "!=", "divided(", "on_top(", "zap(", "\n", " "]
