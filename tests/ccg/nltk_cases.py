"""The lexicons and sentences of NLTK's shipped CCG doctests, recorded by running them.

Each doctest example is executed with ``CCGChartParser`` and ``lexicon.fromstring`` wrapped,
so every (lexicon text, rule set, sentence) the doctests parse is captured, plus the sentences
the doctest lists under "Some other sentences to try".
"""
from __future__ import annotations

import contextlib
import doctest
import io
import re
from dataclasses import dataclass
from pathlib import Path

# NLTK rule names → the equivalent set of ours (NLTK's >B and <B include the crossed forms).
RULE_MAP = {">": (">",), "<": ("<",), ">B": (">B", ">Bx"), "<B": ("<B", "<Bx"), "<Bx": ("<Bx",),
            ">S": (">S",), "<Sx": ("<Sx",), ">T": (">T",), "<T": ("<T",)}


@dataclass(frozen=True)
class Case:
    doctest: str
    lexicon: str
    semantics: bool
    nltk_rules: tuple
    tokens: tuple


def nltk_text(c) -> str:
    """Our category ``c`` as NLTK prints one (every functor parenthesised)."""
    if c.is_atom:
        return c.name + (f"[{','.join(c.features)}]" if c.features else "")
    if c.is_var:
        return "var"
    return f"({nltk_text(c.result)}{c.slash}{c.modes}{nltk_text(c.arg)})"


def nltk_clean(text: str) -> str:
    """An NLTK category as printed, in ``nltk_text``'s form (NLTK quotes features and numbers
    each variable ``_varN``)."""
    return re.sub(r"_var\d+", "var", text.replace("'", ""))


def doctest_path(name: str) -> Path | None:
    try:
        import nltk
    except ImportError:
        return None
    p = Path(nltk.__file__).parent / "test" / name
    return p if p.exists() else None


def our_rules(nltk_rules) -> tuple[str, ...]:
    out: list = []
    for r in nltk_rules:
        for ours in RULE_MAP[str(r)]:
            if ours not in out:
                out.append(ours)
    return tuple(out)


def record(name: str) -> list[Case]:
    from nltk.ccg import chart, lexicon
    path = doctest_path(name)
    if path is None:
        return []
    text = path.read_text(encoding="utf-8")
    texts: dict[int, tuple[str, bool]] = {}
    cases: list[Case] = []
    real_fromstring = lexicon.fromstring
    real_parse = chart.CCGChartParser.parse

    def fromstring(lex_str, include_semantics=False, *a, **kw):
        lex = real_fromstring(lex_str, include_semantics, *a, **kw)
        texts[id(lex)] = (lex_str, bool(include_semantics))
        return lex

    def parse(self, tokens):
        tokens = tuple(tokens)
        src = texts.get(id(self._lexicon))
        if src is not None:
            cases.append(Case(name, src[0], src[1], tuple(self._rules), tokens))
        return real_parse(self, tokens)

    examples = doctest.DocTestParser().get_examples(text)
    ns: dict = {}
    lexicon.fromstring = fromstring
    chart.CCGChartParser.parse = parse
    try:
        for ex in examples:
            with contextlib.redirect_stdout(io.StringIO()):
                try:
                    exec(compile(ex.source, name, "exec"), ns)
                except Exception:
                    pass  # examples that expect an exception
    finally:
        lexicon.fromstring = real_fromstring
        chart.CCGChartParser.parse = real_parse
    # the doctest's extra sentences ("Some other sentences to try"), with the first lexicon
    m = re.search(r"Some other sentences to try:\n((?:\"[^\"]+\"\n)+)", text)
    if m and cases:
        first = cases[0]
        for sent in re.findall(r"\"([^\"]+)\"", m.group(1)):
            cases.append(Case(name, first.lexicon, first.semantics, first.nltk_rules, tuple(sent.split())))
    unique: list = []
    seen = set()
    for c in cases:
        k = (c.lexicon, c.nltk_rules, c.tokens)
        if k not in seen:
            seen.add(k)
            unique.append(c)
    return unique
