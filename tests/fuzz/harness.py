"""The invariant check of one input, a deterministic mutator, and near-valid token alphabets.

``check_input(target, text)`` returns ``None`` when the target held the invariant (it returned,
or raised a ``MirrorError``) and a one-line crash description otherwise: another exception,
``RecursionError``, a failed round-trip, or a run longer than ``TIME_BOUND`` seconds.
"""
from __future__ import annotations

import random
import signal
import traceback
import warnings

from reasoner.errors import MirrorError

from .asp_boundary import TOKENS as ASP_TOKENS
from .targets import TIME_BOUND, Target


class Hang(BaseException):
    """Raised by the alarm when an input runs past the time bound."""


def _alarm(signum, frame):
    raise Hang()


_WARM: set[str] = set()


def warm_up(target: Target) -> None:
    """Run the target's seeds once, unbounded, so that imports are not charged to an input."""
    if target.name not in _WARM:
        _WARM.add(target.name)
        for seed in target.seeds:
            check_input(target, seed, bound=600)


def check_input(target: Target, text: str, bound: float = TIME_BOUND) -> str | None:
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, bound)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            target.check(text)
        return None
    except MirrorError:
        return None
    except Hang:
        return f"hang: more than {bound:g} s"
    except RecursionError:
        return "RecursionError"
    except Exception as exc:  # the invariant is broken: report where
        frames = traceback.extract_tb(exc.__traceback__)
        where = f"{frames[-1].filename.split('/main/')[-1]}:{frames[-1].lineno}" if frames else "?"
        return f"{type(exc).__name__} at {where}: {str(exc).splitlines()[0][:160] if str(exc) else ''}"
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


#: Tokens that make near-valid inputs: each format's punctuation and keywords.
TOKENS = {
    "logic_term": ["\\", "x", ".", "(", ")", ",", "->", "<->", "&", "|", "-", "!=", "=", "all ", "exists ",
                   "λ", "∀", "∃", "¬", "∧", "∨", "→", "↔", "f", "P", " ", "\\x.", "((", "))"],
    "logic_type": ["<", ">", ",", "e", "t", "->", "?a", "(", ")", " "],
    "logic_normalize": ["\\x.", "x(x)", "(", ")", "f(", ",", "a", "\\f.f(f(", " "],
    "category": ["(", ")", "/", "\\", "NP", "S", "[dcl]", "X", "AP", " ", "|"],
    "ccg_lexicon": [":=", ":", "@", "\n", "type ", "start ", "unary ", "=>", "combinators ", ">", "<", ">B",
                    "rule ", "include ", "(AP\\NP)/NP", "\\x.", "\"", "#", "1e309", "nan", "-0.5"],
    "nltk_lexicon": [":-", "::", "=>", "{", "}", "\\x.", "[", "]", ",", "\n", "S", "NP", "/", "\\", "var"],
    "ccg_parse": ["knife ", "cut ", "cucumber ", "chopping ", "LeftHand ", "the "],
    "training_jsonl": ["{", "}", "[", "]", "\"tokens\"", "\"semantics\"", ":", ",", "\"id\"", "null", "\n",
                       "\"chain\"", "1e999", "\"\\ud800\""],
    "macfg_grammar": ["->", "|", "@", "'", "start ", "sentence ", "\n", "[", "]", "0.5", "HP", "AP", "#"],
    "penn_forest": ["(", ")", ".", "1", "HP", "A", "O", "H", " ", "Grasp1"],
    "triplets": [" ", "\n", ",", "{", "}", "\"subject\"", ":", "LeftHand", "Grasp", "Knife", "-1", "99999999999999999999"],
    "triplets_online": ["LeftHand ", "RightHand ", "Grasp ", "Ungrasp ", "Cut ", "Knife ", "Bread ", "\n", "Knife "],
    "visual_sentences": ["{", "}", "\"action\"", ":", "0.5", "-1", "NaN", "\"PoS\"", ",", "[]", "null"],
    "observations": ["{", "}", "\"type\"", "\"consequence\"", "\"visual_sentence\"", ":", ",", "null", "[]"],
    "treebank": ["episode ", "end", "meta ", "=>", "start=", "!", "\"", "(", ")", "\n", "0 ", "HP.5"],
    "plan_file": [";", "(", ")", ",", "Grasp_", "PoS", "{", "}", "\"commands\"", ":", "[]", "\n"],
    "command": ["(", ")", ",", "Grasp_", "PoS", "LeftHand", "_", " "],
    "axioms": ["all x.", "(", ")", "->", "&", "-", ":", "#", "%", "\n", "p(x)", "exists y."],
    "goal": ["(", ")", "&", "|", "-", "exists x.", "all y.", "on(x,y)", "=", "->"],
    "asp_boundary": ASP_TOKENS,
    "episode": ["{", "}", "\"parses\"", "\"semantics\"", ":", "[", "]", "null", ",", "\"cut(knife,x)\"", "\n", "5"],
    "mind_config": ["{", "}", "\"mirror\"", "1", "true", "\"no\"", "\"lexicon\"", "\"axioms\"", "\"thesis\"", "[]",
                    ":", ",", "5", "null"],
    "scene": ["{", "}", "[", "]", "\"objects\"", "\"size\"", ":", "0", "-1", "1e400", "\"position\"", ","],
    "spf_types": ["(", ")", "\n", "e", "lo", "//", " "],
    "spf_logical_form": ["(", ")", "lambda ", "$0", ":e", ":<t*,t>", "and", "texas:s", ":<r,t>", " ", "argmax"],
    "spf_lexicon": [":-", ":", "NP", "N", "\n", "texas:s", "(", ")", "lambda $0:e "],
    "spf_examples": ["\n", "(", ")", "texas:s", "\n\n", "capital:<s,c>", "//"],
    "spf_ontology": ["(", ")", "\n", ":", "<r,t>", "texas", "//"],
    "repl": ["\n", "parse ", "normalize ", "type ", "unify ", " ; ", "lexicon ", "remove ", "weight ",
             "undo", ":=", "(", "[", "*", "\\x.", "nan", "inf", "1e999", "-0"],
}


def mutate(rng: random.Random, text: str, tokens: list[str], others: list[str]) -> str:
    """A near-valid variant of ``text``: a few token, byte and splice edits."""
    for _ in range(rng.randint(1, 4)):
        n = len(text)
        op = rng.randrange(9)
        i, j = sorted((rng.randint(0, n), rng.randint(0, n)))
        if op <= 2:
            text = text[:i] + rng.choice(tokens) + text[i:]
        elif op == 3:
            text = text[:i] + text[j:]
        elif op == 4:
            text = text[:j] + text[i:j] + text[j:]
        elif op == 5 and n:
            k = rng.randrange(n)
            text = text[:k] + chr(rng.choice([0, 9, 10, 13, 32, 0x7f, 0xa0, 0x3bb, 0x2200, 0xfeff,
                                              rng.randrange(32, 127), rng.randrange(0x80, 0x3000)])) + text[k + 1:]
        elif op == 6 and others:
            other = rng.choice(others)
            k = rng.randint(0, len(other))
            text = text[:i] + other[k:k + rng.randint(1, 80)] + text[j:]
        elif op == 7:   # deep nesting or long repetition (recursion and size bounds)
            tok = rng.choice(tokens)
            text = text[:i] + tok * rng.choice([50, 500, 3000]) + text[i:]
        else:
            text = text[:i] + text[i:j].upper() + text[j:]
    return text


def inputs(target: Target, count: int, seed: int = 2015):
    """``count`` deterministic inputs: the seeds, then mutants of seeds and of earlier mutants."""
    rng = random.Random(f"{target.name}:{seed}")
    tokens = TOKENS.get(target.name, ["(", ")", " "])
    pool = list(target.seeds) or [""]
    yield from pool[:count]
    for k in range(max(0, count - len(pool))):
        base = rng.choice(pool)
        text = mutate(rng, base, tokens, pool)[:20000]
        if k % 7 == 0 and len(pool) < 400:
            pool.append(text)
        yield text
