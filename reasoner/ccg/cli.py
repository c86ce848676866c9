"""``mirror parse``: parse action token sequences into typed λ-terms with a CCG lexicon."""
from __future__ import annotations

import json
import re
import sys

from ..errors import MirrorError, ResourceLimitError
from ..logic.cli import emit


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "parse", help="parse tokens into meanings with a weighted CCG lexicon",
        description="Parse a token sequence (e.g. 'knife cut cucumber') into its most probable "
                    "meanings. Without TEXT, each line of stdin is parsed and its result printed "
                    "at once; a line that fails (a token with no entry, not UTF-8, a bound "
                    "passed) is reported on stderr as '<stdin>:LINE: ...' ('<stdin>:LINE:COLUMN: "
                    "...' for a byte that is not UTF-8, and for a token with no entry, then the "
                    "line and a caret under the token), the other lines are still parsed, and "
                    "the exit status is 1. A word with no entry gets one by "
                    "the lexicon's 'generalize' directive when it has one ('generalize "
                    "wordnet', written by 'mirror learn': an unseen verb borrows the entry of "
                    "its nearest known WordNet relative at a lower weight); such entries are "
                    "listed under the meaning as 'generalised ...'.",
        epilog="Tokens starting with '-' go after '--', which ends the options: "
               "%(prog)s --lexicon L -- -x cut y. An error in the lexicon prints its message, "
               "then the offending line and a caret under the bad character.")
    p.add_argument("text", nargs="*", help="the tokens (one sentence); read stdin lines when absent")
    p.add_argument("--lexicon", "-l", required=True, help="a .ccg or NLTK-notation lexicon file")
    p.add_argument("-k", type=int, default=1, help="how many meanings to report (default 1)")
    p.add_argument("--json", action="store_true", help="machine output: one JSON object per sentence")
    p.add_argument("--tree", action="store_true", help="print derivations as trees, not the CCG layout")
    p.add_argument("--no-derivation", action="store_true", help="print meanings only")
    p.add_argument("--rules", help="override the lexicon's combinators (e.g. 'nltk' or '> < >B <B')")
    p.add_argument("--no-generalize", action="store_true",
                   help="ignore the lexicon's 'generalize' directive: a word with no entry is an error")
    p.set_defaults(func=cmd_parse)


def _render(tokens, parses, args) -> str:
    from . import layout, tree
    if args.json:
        return json.dumps({"tokens": list(tokens),
                           "parses": [p.to_dict(derivation=not args.no_derivation) for p in parses]})
    if not parses:
        return f"no parse: {' '.join(tokens)}"
    out = []
    for rank, p in enumerate(parses, 1):
        out.append(f"{rank}. {p.semantics if p.semantics is not None else p.category}"
                   f"   P={p.probability:.6g}  ({p.derivation_count} derivation"
                   f"{'s' if p.derivation_count != 1 else ''}, {p.category})")
        for e in p.generalised:
            out.append(f"   {e.word}: {e.provenance}: {e}")
        if not args.no_derivation:
            out.append(tree(p.derivation) if args.tree else layout(p.derivation))
    return "\n".join(out)


_HINT = "print the CCG layout (no --tree)"


def generated_words(derivation, hint: str = "a misspelling?") -> list[str]:
    """What to tell of each word of a parse that no written entry supplied (a generator of the
    lexicon made its entry: a misspelt word parses so): ``'cutt' has no entry: generator /RE/
    supplied CATEGORY : SEMANTICS (a misspelling?)`` (``hint`` in the parentheses).
    ``mirror parse`` prints them as warnings, the REPL as notes."""
    out = []
    for leaf in derivation.leaves():
        pattern = getattr(leaf.entry, "generator", None)
        if pattern is not None:
            out.append(f"{leaf.word!r} has no entry: generator /{pattern}/ supplied "
                       f"{leaf.category} : {leaf.semantics} ({hint})")
    return out


def _warn_generated(parses, where: str = "") -> None:
    """``mirror: warning: [<stdin>:LINE: ]'cutt' has no entry: ...`` on stderr for the generated
    words of the parses (each once)."""
    from ..cli import warning_line
    seen = []
    for p in parses:
        seen += [n for n in generated_words(p.derivation) if n not in seen]
    for n in seen:
        sys.stderr.write(warning_line(where + n))


_SOURCE = "<stdin>"


def _stdin_lines(stream=None):
    """``(line number, text or None, error or None)`` for each line of standard input, read as
    bytes and decoded line by line, so that a line that is not UTF-8 is an error of its own
    (named ``<stdin>:LINE:COLUMN``, with its byte offset, as ``fileio.read_text`` names one) and
    the next lines are still read, and so that each line is given as soon as it arrives (the
    block readers of :mod:`reasoner.fileio`, ``stdin_blocks``/``stdin_lines``, stop at the first
    bad byte and wait for a whole block). From ``fileio`` too: a leading byte-order mark is
    dropped, and a line longer than its line bound stops the reading with its message."""
    from ..fileio import _BOM, MAX_LINE_BYTES, _not_utf8, _size, max_text_bytes
    stream = sys.stdin if stream is None else stream
    binary = getattr(stream, "buffer", None)
    limit = min(max_text_bytes(), MAX_LINE_BYTES)
    reader = binary if binary is not None else stream
    lineno = offset = 0
    while True:
        raw = reader.readline(limit + 1)
        if not raw:
            return
        lineno += 1
        if len(raw) > limit:
            raise ResourceLimitError(f"a line longer than the limit of {_size(limit)} for a line of text "
                                     f"(docs/limits.md)", source=_SOURCE, line=lineno)
        if lineno == 1:
            raw = raw.removeprefix(_BOM if binary is not None else "\ufeff")
        if binary is None:
            yield lineno, raw, None
            continue
        try:
            yield lineno, raw.decode("utf-8"), None
        except UnicodeDecodeError as exc:
            yield lineno, None, _not_utf8(raw, exc.start, _SOURCE, offset, lineno - 1)
        offset += len(raw)


def _located(exc: MirrorError, lineno: int, line: str) -> MirrorError:
    """A token with no entry, named ``<stdin>:LINE:COLUMN`` (the column of the token on the line,
    in characters, as ``tokenize`` split it) with the line and a caret under the token; any other
    error as it is."""
    from .chart import UnknownTokenError
    if not isinstance(exc, UnknownTokenError) or exc.index is None:
        return exc
    starts = [m.start() for m in re.finditer(r"\S+", line)]
    if exc.index >= len(starts):
        return exc
    text = "\n" * (lineno - 1) + line.rstrip("\r\n")     # (the caret is drawn under line LINE)
    return UnknownTokenError(exc.message, token=exc.token, index=exc.index, source=_SOURCE,
                             line=lineno, column=starts[exc.index] + 1, text=text)


def _stdin_error(lineno: int, exc: MirrorError) -> str:
    """The stderr line of a failed stdin line: the error's own location when it names this line
    (a byte that is not UTF-8: line and column), else ``<stdin>:LINE:`` before it."""
    if exc.source == _SOURCE and exc.line == lineno:
        return f"mirror: error: {exc}"
    return f"mirror: error: {_SOURCE}:{lineno}: {exc}"


def cmd_parse(args) -> int:
    from . import Lexicon, parse, tokenize
    if args.k < 1:
        raise MirrorError(f"-k must be at least 1, got {args.k}")
    lex = Lexicon.load(args.lexicon)
    if args.no_generalize:
        lex = lex.with_generalize(None)
    rules = args.rules.split() if args.rules else None
    if rules is not None:
        try:
            lex = lex.with_rules(rules)
        except ValueError as exc:
            raise MirrorError(str(exc)) from None
    if args.text:
        tokens = tokenize(" ".join(args.text))
        parses = parse(lex, tokens, k=args.k)
        _warn_generated(parses)
        emit(_render(tokens, parses, args), hint=_HINT if args.tree else "")
        return 0 if parses else 1
    status = 0
    for lineno, line, error in _stdin_lines():
        tokens = ()
        try:
            if error is not None:
                raise error
            if not line.strip():
                continue
            tokens = tokenize(line)
            parses = parse(lex, tokens, k=args.k)
            text = _render(tokens, parses, args)
        except MirrorError as exc:
            if line is not None:
                exc = _located(exc, lineno, line)
            print(_stdin_error(lineno, exc), file=sys.stderr, flush=True)
            status = 1
            if args.json:
                emit(json.dumps({"line": lineno, "tokens": list(tokens), "parses": [],
                                 "error": exc.message if exc.source == _SOURCE else str(exc)}))
            continue
        _warn_generated(parses, f"{_SOURCE}:{lineno}: ")
        emit(text, hint=_HINT if args.tree else "")
        sys.stdout.flush()
        if not parses:
            status = 1
    return status
