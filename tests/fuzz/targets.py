"""One fuzz target per text format mirror reads.

A target is ``check(text) -> None``: it feeds the text to the format's reader and, when the
reader succeeds and the format has a printer, checks that the printed value reads back equal.
The invariant the runner and the smoke test enforce: the reader returns or raises a
``MirrorError`` subclass; any other exception (``RecursionError`` included), a failed
round-trip, or a run past ``TIME_BOUND`` seconds is a crash.
"""
from __future__ import annotations

import json
import tempfile
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CORPUS = ROOT / "tests" / "corpus"

#: Seconds one input may take before it counts as a hang (on a loaded shared machine; the
#: first input of a target, which pays for imports, is run before the clock starts).
TIME_BOUND = 10.0


class RoundTripError(AssertionError):
    """A value that read back different from what was printed."""


def _same(a, b, what: str) -> None:
    if a != b:
        raise RoundTripError(f"{what} round-trip changed the value:\n  {a!r}\n  {b!r}")


# --------------------------------------------------------------------------- targets

def logic_term(text: str) -> None:
    from reasoner.logic import alpha_equivalent, parse
    t = parse(text)
    _same(parse(str(t)), t, "ASCII λ-term")
    u = parse(t.unicode())
    if not alpha_equivalent(u, t):
        raise RoundTripError(f"Unicode λ-term round-trip: {t.unicode()!r}")


def logic_type(text: str) -> None:
    from reasoner.logic import parse_type
    ty = parse_type(text)
    _same(parse_type(str(ty)), ty, "type")


def logic_normalize(text: str) -> None:
    """Parse, then β-normalise and type-check (bounded: NormalizationError/LogicTypeError)."""
    from reasoner.logic import infer_types, normalize, parse
    t = normalize(parse(text))
    infer_types(t)


def category(text: str) -> None:
    from reasoner.ccg import parse_category
    c = parse_category(text)
    _same(parse_category(str(c)), c, "category")


def _lexicon(text: str, notation: str | None) -> None:
    from reasoner.ccg import Lexicon
    with tempfile.TemporaryDirectory() as base:   # `include` lines resolve in an empty folder
        lex = Lexicon.from_text(text, notation=notation, base=base)
    _same(Lexicon.from_text(lex.to_text(), notation="ccg", base=base).to_text(), lex.to_text(), "lexicon")


def ccg_lexicon(text: str) -> None:
    _lexicon(text, "ccg")


def nltk_lexicon(text: str) -> None:
    _lexicon(text, "nltk")


def ccg_parse(text: str) -> None:
    """Tokens of one sentence parsed with the seed lexicon (chart bounded)."""
    from reasoner import ccg
    ccg.parse(_seed_lexicon(), text.split()[:40])


@lru_cache(maxsize=1)
def _seed_lexicon():
    from reasoner.ccg import Lexicon
    return Lexicon.load(ROOT / "corpora" / "maniac" / "seed.ccg")


def training_jsonl(text: str) -> None:
    from reasoner.ccg.training import parse_examples
    examples = parse_examples(text)
    back = parse_examples("".join(json.dumps(e.to_dict()) + "\n" for e in examples))
    _same([(e.id, e.tokens, e.semantics) for e in back], [(e.id, e.tokens, e.semantics) for e in examples],
          "training JSONL")


def macfg_grammar(text: str) -> None:
    from reasoner.macfg import parse_grammar
    g = parse_grammar(text)   # the printer groups rules by left-hand side: compare as multisets
    _same(sorted(parse_grammar(str(g)).rules, key=repr), sorted(g.rules, key=repr), "grammar")


def penn_forest(text: str) -> None:
    from reasoner.macfg import parse_forest
    f = parse_forest(text)
    _same(parse_forest(f.to_penn(ids=True)), f, "forest")


def triplets(text: str) -> None:
    from reasoner.streams import triplets_from_text
    ts = triplets_from_text(text)
    back = triplets_from_text("".join(t.model_dump_json() + "\n" for t in ts), fmt="jsonl")
    _same(back, ts, "triplets")


def triplets_online(text: str) -> None:
    """A triplet stream through the on-line MACFG parser (its errors are reported, not raised)."""
    from reasoner.macfg import parse_triplets
    from reasoner.streams import triplets_from_text
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        parse_triplets(triplets_from_text(text)[:200])


def _via_file(text: str, reader, suffix: str = ".txt"):
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / f"input{suffix}"
        p.write_text(text, encoding="utf-8", errors="surrogatepass")
        return reader(p)


def visual_sentences(text: str) -> None:
    from reasoner.streams import read_visual_sentences
    vs = _via_file(text, read_visual_sentences, ".jsonl")
    back = _via_file("".join(v.model_dump_json(exclude={"type"}) + "\n" for v in vs), read_visual_sentences)
    _same(back, vs, "visual sentences")


def observations(text: str) -> None:
    from reasoner.streams import read_observations
    obs = _via_file(text, read_observations, ".jsonl")
    _same(_via_file("".join(o.model_dump_json() + "\n" for o in obs), read_observations), obs, "observations")


def treebank(text: str) -> None:
    from reasoner.macfg.treebank import format_treebank, parse_treebank
    bank = parse_treebank(text)
    _same(parse_treebank(format_treebank(bank)), bank, "tree bank")


@lru_cache(maxsize=1)
def _query_bank():
    from reasoner.batch import TreeBankDB
    db = TreeBankDB(":memory:")
    obs = [{"type": "triplet", "subject": "LeftHand", "action": "Grasp", "patient": "Knife", "start": 0, "end": 1},
           {"type": "triplet", "subject": "Knife", "action": "Cut", "patient": "Cucumber", "start": 1, "end": 2}]
    db.add_many([({"mirror_batch": 1, "key": f"e{i}", "plugin": "replay", "observations": obs,
                   "episode": {"trees": [], "semantics": [], "hidden": [],
                               "final": ["divided(cucumber)", "cut(knife,cucumber)", f"on(cucumber,plate{i})"]}},
                  f"e{i}.txt") for i in range(2)])
    return db


def treebank_query(text: str) -> None:
    """A tree-bank question (``mirror query treebank``) over a small in-memory bank."""
    _query_bank().query(text, limit=20)


def batch_index(text: str) -> None:
    """A batch output directory's ``index.json`` (``mirror batch store``), results absent."""
    from reasoner.batch import TreeBankDB
    from reasoner.batch.observe import read_index
    with tempfile.TemporaryDirectory() as d:
        (Path(d) / "index.json").write_text(text, encoding="utf-8", errors="surrogatepass")
        index = read_index(d)
        with TreeBankDB(Path(d) / "tb.sqlite") as db:
            db.add_directory(d, index)


def episode(text: str) -> None:
    """An episode for ``mirror deduce`` / ``plan --init``: parsed semantics or a triplet stream."""
    from reasoner.axioms.cli import read_sequence
    read_sequence(text, "<fuzz>", _seed_lexicon())


def mind_config(text: str) -> None:
    """A saved ``Mind`` configuration; what loads saves and reloads equal."""
    from reasoner.mind import Mind
    mind = _via_file(text, Mind.load, ".json")
    with tempfile.TemporaryDirectory() as d:
        back = Mind.load(mind.save(Path(d) / "mind.json"))
    _same((back.lexicon.to_text(), back.axioms, back.thesis, back.commonsense),
          (mind.lexicon.to_text(), mind.axioms, mind.thesis, mind.commonsense), "mind configuration")


def plan_file(text: str) -> None:
    from reasoner.streams import read_plan
    plan = _via_file(text, read_plan)
    _same(_via_file(str(plan), read_plan).commands, plan.commands, "plan")


def command(text: str) -> None:
    from reasoner.observations import Command
    c = Command.parse(text)
    _same(Command.parse(str(c)), c, "command")


def axioms(text: str) -> None:
    from reasoner.axioms import read_axioms
    read_axioms(text)


def goal(text: str) -> None:
    from reasoner.axioms import compile_goal
    compile_goal(text)


def asp_boundary(text: str) -> None:
    """Names, variables and meanings through plan/deduce; an escape into ASP is a crash
    (issue 21, ``asp_boundary.py``)."""
    from .asp_boundary import check
    check(text)


def scene(text: str) -> None:
    from executors.baxter.scene import load_scene
    _via_file(text, load_scene, ".json")


_SPF_TYPES = "(\n(i e)\n(n e)\n(lo e)\n(s lo)\n(c lo)\n(r lo)\n)\n"


@lru_cache(maxsize=1)
def _hierarchy():
    from reasoner.spf import TypeHierarchy
    return TypeHierarchy.parse(_SPF_TYPES)


def spf_types(text: str) -> None:
    from reasoner.spf import TypeHierarchy
    TypeHierarchy.parse(text)


def spf_logical_form(text: str) -> None:
    from reasoner.spf import read_logical_form, same_meaning, write_logical_form
    t = read_logical_form(text, _hierarchy())
    if not same_meaning(read_logical_form(write_logical_form(t), _hierarchy()), t):
        raise RoundTripError(f"SPF logical form round-trip: {write_logical_form(t)!r}")


def spf_lexicon(text: str) -> None:
    from reasoner.spf import read_lexicon
    read_lexicon(text, _hierarchy())


def spf_examples(text: str) -> None:
    from reasoner.spf import read_examples
    read_examples(text, _hierarchy())


def spf_ontology(text: str) -> None:
    from reasoner.spf import read_ontology
    read_ontology(text, _hierarchy())


#: REPL commands that run a solver or touch files: the fuzzer sees their argument parsing only
#: through the dedicated targets above (goal, axioms, triplets, training JSONL).
_REPL_SKIP = ("plan", "deduce", "learn", "save", "load", "observe", "quit", "exit", "why", "holds")


def repl(text: str) -> None:
    """REPL lines; whatever state they leave, the session's lexicon saves and reloads equal."""
    from reasoner.ccg import Lexicon
    from reasoner.errors import MirrorError
    from reasoner.repl import Session
    session, error = Session(lexicon=_seed_lexicon()), None
    try:
        for line in text.splitlines()[:8]:
            if line.strip().split(" ", 1)[0] not in _REPL_SKIP:
                session.run(line)
    except MirrorError as exc:
        error = exc
    if session.lexicon is not _seed_lexicon():   # the seed itself round-trips (ccg_lexicon target)
        saved = session.lexicon.to_text()
        try:
            back = Lexicon.from_text(saved, notation="ccg").to_text()
        except MirrorError as exc:
            raise RoundTripError(f"the REPL's lexicon does not reload: {exc}") from None
        _same(back, saved, "REPL lexicon")
    if error is not None:
        raise error


# --------------------------------------------------------------------------- registry

@dataclass(frozen=True)
class Target:
    name: str
    check: object
    seeds: tuple[str, ...]


def _file(rel: str, limit: int = 4000) -> str:
    """The first whole lines (at most ``limit`` characters) of a shipped file."""
    p = ROOT / rel
    if not p.exists():
        return ""
    text, out = p.read_text(encoding="utf-8"), []
    for line in text.splitlines(keepends=True):
        if sum(map(len, out)) + len(line) > limit:
            break
        out.append(line)
    return "".join(out)


def _asp_boundary_seeds() -> tuple[str, ...]:
    from .asp_boundary import SEEDS
    return SEEDS


def _seeds() -> dict[str, tuple[str, ...]]:
    seed_ccg = _file("corpora/maniac/seed.ccg")
    return {
        "logic_term": ("\\x.\\y.(cut(x,y) -> divided(y))", "all x.(knife(x) -> exists y.cut(x,y))",
                       "λx.∀y.(p(x) ∧ ¬q(y) ∨ x = y)", "(\\x.x(x))(\\y.y(y))", "a != b <-> -c"),
        "logic_type": ("<e,<e,t>>", "e -> e -> t", "<<e,t>,t>", "<?a,t>"),
        "logic_normalize": ("(\\x.f(x))(a)", "(\\f.\\x.f(f(x)))(\\y.g(y))", "(\\x.x(x))(\\x.x(x))"),
        "category": ("(AP\\NP)/NP", "S[dcl]\\NP", "((S/NP)/(S/NP))\\X", "N"),
        "ccg_lexicon": (seed_ccg, "type NP : e\ncut := (AP\\NP)/NP : \\y.\\x.cut(x,y) @ 0.5\n"),
        "nltk_lexicon": (":- S, NP\nNP :: S\nI => NP\nlike => (S\\NP)/NP {\\y.\\x.like(x,y)}\n",
                         ":- S, N, NP\nDet :: NP/N\nthe => Det\ndog => N\n"),
        "ccg_parse": ("knife cut cucumber", "LeftHand grasp knife", "the the the the"),
        "training_jsonl": (_file("corpora/maniac/train.jsonl", 600),),
        "macfg_grammar": (_file("reasoner/macfg/macfg.macfg"), _file("reasoner/macfg/pmacfg.macfg")),
        "penn_forest": ("(HP.5 (H.1 LeftHand) (AP.4 (A.3 Grasp1) (O.2 Bread)))", "(HP (H RightHand) (AP (A Cut) (O Tofu)))"),
        "triplets": (_file("corpora/sequences/bread.txt"),
                     '{"subject": "LeftHand", "action": "Grasp", "patient": "Knife", "start": 0, "end": 3}\n',
                     "subject,action,patient,start,end\nLeftHand,Grasp,Knife,0,1\n"),
        "triplets_online": (_file("corpora/sequences/sandwich.txt"), _file("corpora/sequences/saw_plank.txt")),
        "visual_sentences": (_file("corpora/sequences/visual_sentences.jsonl", 700),),
        "observations": ('{"type": "triplet", "subject": "Knife", "action": "Cut", "patient": "Tofu"}\n',),
        "treebank": (_file("corpora/sequences/lab.treebank", 30000),),
        "episode": ('{"semantics": "cut(knife,cucumber)"}\n{"semantics": "divided(cucumber)"}\n',
                    '{"tokens": ["knife", "cut", "cucumber"], "parses": [{"semantics": "cut(knife,cucumber)"}]}\n',
                    "cut(knife,cucumber)\n", _file("corpora/sequences/eggplant.txt")),
        "mind_config": (json.dumps({"mirror": 1, "lexicon": "type NP : e\ncut := (AP\\NP)/NP : \\y.\\x.cut(x,y) @ 0.5\n",
                                    "axioms": [], "thesis": True, "commonsense": False}),),
        "treebank_query": ("exists x. divided(x)", "cut(knife, y) & divided(y) & on(y, z)",
                           "which episodes contain Cut", "what action usually follows Grasp of a knife?"),
        "batch_index": ('{"mirror_batch_index": 1, "plugin": "replay", "options": {}, "deduce": false, "clips": '
                        '[{"key": "ab12", "sources": ["a.txt"], "status": "done", "attempts": 1, "error": null, '
                        '"result": "results/ab12.json"}]}',),
        "plan_file": ("Grasp_PoS(LeftHand, Knife); Cut(Knife, Tofu)\n",
                      '{"commands": ["Grasp_PrS(RightHand, Tofu)", "Ungrasp(RightHand, Tofu)"], "source": "planned"}'),
        "command": ("Grasp_PoS(LeftHand, Knife)", "Cut(Knife, Tofu)", "Ungrasp(RightHand, Bowl)"),
        "axioms": ("A5: all x.(divided(x) -> -whole(x))\n", "all x.all y.(on(x,y) -> -on(y,x))  # comment\n"),
        "asp_boundary": _asp_boundary_seeds(),
        "goal": ("divided(cucumber)", "exists x.(on(x,plate) & divided(x))", "-whole(bread) | in(egg,bowl)"),
        "scene": (_file("executors/baxter/data/kitchen.json") or '{"objects": []}',),
        "spf_types": (_SPF_TYPES,),
        "spf_logical_form": ("(lambda $0:e (and:<t*,t> (river:<r,t> $0) (loc:<lo,<lo,t>> $0 ohio:s)))",
                             "(count:<<e,t>,i> (lambda $0:e (state:<s,t> $0)))"),
        "spf_lexicon": ("texas :- NP : texas:s\nrivers :- N : river:<r,t>\n",),
        "spf_examples": ("what is the capital of texas\n(capital:<s,c> texas:s)\n\n",),
        "spf_ontology": ("(\ntexas:s\nriver:<r,t>\n)\n",),
        "repl": ("normalize (\\x.f(x))(a)\ntype \\x.cut(x,y)\nparse knife cut cucumber",
                 "Cut := (AP\\NP)/NP : \\y.\\x.(cut(x,y) -> divided(y))\nundo\nlexicon cu",
                 "remove cut 1\nweight chop 1 0.5\nunify F(x) ; g(knife)"),
    }


def targets() -> dict[str, Target]:
    seeds = _seeds()
    found = {}
    for name, seed in seeds.items():
        found[name] = Target(name, globals()[name], tuple(s for s in seed if s))
    return found


def corpus_inputs(name: str) -> list[Path]:
    """The checked-in regression inputs of a target (``tests/corpus/<name>/*``)."""
    folder = CORPUS / name
    return sorted(p for p in folder.iterdir() if p.is_file()) if folder.is_dir() else []
