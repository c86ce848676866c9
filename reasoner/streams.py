"""Reading and writing observation streams: triplet text, JSONL and CSV, visual-sentence JSONL, plans.

Every reader validates each record and raises one ``ValidationError``/``ParseError`` naming the
file, the line and the field; nothing is returned for a file with a bad record.
"""
from __future__ import annotations

import csv
import io
import itertools
import json
import sys
from collections.abc import Iterable, Iterator
from pathlib import Path

from .errors import MirrorError, ParseError, ValidationError
from .fileio import TextBlocks, atomic_write, read_text, stdin_blocks, text_blocks
from .observations import (
    Command,
    Plan,
    Triplet,
    VisualSentence,
    _construct,
    parse_observation,
    visual_sentence_from_json,
)

__all__ = [
    "iter_triplets",
    "iter_triplets_from_blocks",
    "iter_triplets_from_text",
    "iter_visual_sentences",
    "iter_visual_sentences_from_blocks",
    "load_json",
    "parse_triplet_line",
    "path_blocks",
    "read_observations",
    "read_plan",
    "read_triplets",
    "read_visual_sentences",
    "sniff_format",
    "triplets_from_text",
    "write_jsonl",
]


def parse_triplet_line(line: str, *, source: str | None = None, lineno: int | None = None,
                       index: int | None = None) -> Triplet:
    """``LeftHand Grasp Knife`` (optionally followed by ``start end``) as a Triplet."""
    parts = line.split()
    if len(parts) not in (3, 5):
        raise ParseError(f"expected 'Subject Action Patient' (optionally followed by 'start end'), got {len(parts)} fields",
                         source=source, line=lineno, column=1, text=None)
    start = end = None
    if len(parts) == 5:
        try:
            start, end = int(parts[3]), int(parts[4])
        except ValueError:
            raise ParseError(f"start and end must be integers, got {parts[3]!r} {parts[4]!r}",
                             source=source, line=lineno) from None
    elif index is not None:
        start = end = index
    key = (parts[0], parts[1], parts[2])
    template = _VALIDATED.get(key)
    if template is None:
        try:
            triplet = Triplet(subject=parts[0], action=parts[1], patient=parts[2], start=start, end=end)
        except ValidationError as exc:
            raise ValidationError(exc.message, source=source, line=lineno) from None
        if len(parts) == 3:
            if len(_VALIDATED) >= 4096:
                _VALIDATED.clear()
            _VALIDATED[key] = triplet
        return triplet
    if len(parts) == 5:   # a span read from the line: validated with the triplet
        try:
            return Triplet(subject=parts[0], action=parts[1], patient=parts[2], start=start, end=end)
        except ValidationError as exc:
            raise ValidationError(exc.message, source=source, line=lineno) from None
    # the same three names validated before (a stream repeats its entities and actions): a copy
    # with this line's span (an observation index, or none) skips validating them again
    return _with_span(template, start, end) if template.start != start else template


def _with_span(t: Triplet, start: int | None, end: int | None) -> Triplet:
    """A copy of the validated ``t`` with another span, set as pydantic's ``model_construct`` sets
    a model's state (``model_copy(update=...)`` costs 3x as much, for the same value)."""
    state = t.__dict__.copy()
    state["start"], state["end"] = start, end
    return _construct(Triplet, state, set(t.__pydantic_fields_set__))


# (subject, action, patient) of text lines -> the Triplet they validated to (bounded)
_VALIDATED: dict[tuple[str, str, str], Triplet] = {}


def sniff_format(text: str) -> str:
    """``jsonl``, ``csv`` or ``text`` by the first non-comment line."""
    return _sniff_lines(_lines(text, 1 << 16)) or "text"   # the lines up to that one (not a list of all)


def _sniff_lines(lines: Iterable[str]) -> str | None:
    """``sniff_format`` of the first non-comment line of ``lines``; None when there is none."""
    for line in lines:
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        if s.startswith("{"):
            return "jsonl"
        if "," in s and not s.startswith("Grasp_") and "(" not in s:
            return "csv"
        return "text"
    return None


def _sniff_blocks(blocks: Iterable[str]) -> tuple[str, Iterator[str]]:
    """``sniff_format`` of a text given in blocks, and the blocks again (those read to decide
    kept, the rest still to be read)."""
    it, seen = iter(blocks), []
    for part in it:
        seen.append(part)
        fmt = _sniff_lines(part.splitlines())
        if fmt is not None:
            return fmt, itertools.chain(seen, it)
    return "text", iter(seen)


def path_blocks(path: str | Path, block: int | None = None) -> tuple[TextBlocks, str]:
    """The text of the file ``path`` (``-``: standard input) streamed in blocks of lines
    (``fileio.text_blocks``/``stdin_blocks``: their checks and messages), and its source name."""
    if str(path) == "-":
        return stdin_blocks(block=block), "<stdin>"
    return text_blocks(path, block), str(path)


def load_json(text: str, source: str | None = None, *, line: int | None = None, full_text: str | None = None,
              error: type[MirrorError] = ParseError, what: str = "not valid JSON",
              long_integers: bool | None = None):
    """``json.loads`` whose every failure is one ``error`` naming the source, line and column:
    a syntax error, nesting too deep (``RecursionError``) or an integer past Python's digit limit
    (a ``ValueError``). ``line``: the line ``text`` starts on in ``full_text`` (JSONL records).

    orjson reads it when it can (5x faster on belief records); whatever orjson refuses (bad JSON,
    NaN, 1e400, lone surrogates, deep nesting) is read by ``json.loads``, and so is any text
    with a run of 19 digits or more (orjson reads an integer past 64 bits as a float), so the
    values and the errors are ``json``'s. ``long_integers=False``: the caller found no such run
    in a text holding this one (``_long_integer`` of a whole block of JSONL lines)."""
    if _orjson_loads is not None and not (_long_integer(text) if long_integers is None else long_integers):
        try:
            return _orjson_loads(text)
        except ValueError:  # orjson.JSONDecodeError
            pass
    try:
        return json.loads(text)
    except RecursionError:
        raise error(f"{what}: nested too deeply", source=source, line=line) from None
    except json.JSONDecodeError as exc:
        where = exc.lineno if line is None else line + exc.lineno - 1
        raise error(f"{what}: {exc.msg}", source=source, line=where, column=exc.colno,
                    text=full_text if full_text is not None else text) from None
    except ValueError:  # int('1555…') past sys.get_int_max_str_digits()
        raise error(f"{what}: a number has more than {sys.get_int_max_str_digits()} digits",
                    source=source, line=line) from None


try:
    from orjson import loads as _orjson_loads
except ImportError:  # pragma: no cover - orjson is a dependency; json alone gives the same values
    _orjson_loads = None
# an integer literal of 19 digits or more, which orjson might read as a float (past 64 bits),
# found in the text's shape: each digit a '0', '.' a '.', 'e'/'E' an 'e', any other byte a space
# (bytes.translate: a table look-up per byte). Such a literal starts the text (after blanks or a
# '-') or follows a space, ':', ',', '[' or '-', all spaces in the shape, so it shows as a space
# and 19 zeros or as 19 zeros at the start; a fraction's digits follow '.' or a digit, an
# exponent's an 'e' (after 'e+'/'e-' they are a space: read by json, harmlessly). Digits in a
# string cost only the fast path. (The two regular expressions this replaced were slower than
# orjson's whole parse of a belief record: the search stops at every ':' and ',' of it.)
_SHAPE = bytes(48 if 48 <= b <= 57 else 46 if b == 46 else 101 if b in (69, 101) else 32 for b in range(256))
_LONG_RUN = b" " + b"0" * 19


def _long_integer(text: str) -> bool:
    shape = text.encode("utf-8", "surrogatepass").translate(_SHAPE)
    return _LONG_RUN in shape or shape.startswith(_LONG_RUN[1:])


def _blocks(text: str, block: int = 1 << 20) -> Iterator[str]:
    """``text`` in blocks of about ``block`` characters cut after a '\n' (so a '\r\n' stays
    whole and every block but the last ends a line): their ``splitlines()`` are the text's."""
    start, n = 0, len(text)
    while start < n:
        end = text.find("\n", start + block)
        end = n if end < 0 else end + 1
        yield text[start:end]
        start = end


def _lines(text: str, block: int = 1 << 20) -> Iterator[str]:
    """``text.splitlines()`` one line at a time (a block at a time: see ``_blocks``)."""
    for part in _blocks(text, block):
        yield from part.splitlines()


def _jsonl_records(blocks: Iterable[str], source: str) -> Iterator[tuple[int, dict]]:
    """``(line number, object)`` of each JSONL record of a text given in blocks of whole lines
    (``_blocks``, ``fileio.text_blocks``)."""
    lineno = 0
    for part in blocks:
        # one look for a 19-digit integer over the block: a line holding one shows it in the
        # block's shape too (its separators are all spaces there), so a block without is read by
        # orjson line by line unchecked
        long_integers = None if _long_integer(part) else False
        for line in part.splitlines():
            lineno += 1
            s = line.strip()
            if not s or s.startswith("#"):
                continue
            try:
                record = load_json(s, source, line=lineno, long_integers=long_integers)
            except ParseError as exc:
                raise _shown_on(exc, line, len(line) - len(line.lstrip())) from None
            if not isinstance(record, dict):
                raise ParseError(f"expected a JSON object, got {type(record).__name__}", source=source, line=lineno)
            yield lineno, record


def _shown_on(exc: ParseError, line: str, indent: int = 0) -> ParseError:
    """``exc`` (of one JSONL record, read with its leading ``indent`` characters stripped) with
    its column counted in ``line``, the record's line as the text has it, and its caret under it
    there (the whole text is not kept: the error's text is that line at its line number)."""
    if exc.line is None or exc.column is None:
        return exc
    return type(exc)(exc.message, source=exc.source, line=exc.line, column=exc.column + indent,
                     text="\n" * (exc.line - 1) + line)


def triplets_from_text(text: str, source: str = "<text>", fmt: str | None = None) -> list[Triplet]:
    """Triplets from text in any of the three formats (``fmt`` sniffed when not given)."""
    return list(iter_triplets_from_text(text, source, fmt))


def iter_triplets_from_text(text: str, source: str = "<text>", fmt: str | None = None) -> Iterator[Triplet]:
    """``triplets_from_text`` one at a time (a long stream is never held as a list of triplets)."""
    return iter_triplets_from_blocks(_blocks(text), source, fmt or sniff_format(text))


def iter_triplets_from_blocks(blocks: Iterable[str], source: str = "<text>", fmt: str | None = None) -> Iterator[Triplet]:
    """``iter_triplets_from_text`` of a text given in blocks of whole lines (``path_blocks``):
    the same triplets and errors, with only a block of the text in memory at a time."""
    if fmt is None:
        fmt, blocks = _sniff_blocks(blocks)
    if fmt == "jsonl":
        for lineno, record in _jsonl_records(blocks, source):
            try:
                record = {"type": "triplet", **record}
                obs = parse_observation(record)
            except ValidationError as exc:
                raise ValidationError(exc.message, source=source, line=lineno) from None
            if not isinstance(obs, Triplet):
                raise ValidationError(f"expected a triplet record, got {obs.type}", source=source, line=lineno)
            yield obs
    elif fmt == "csv":
        # the lines io.StringIO(text) gives (cut after each '\n'), one block at a time
        reader = csv.reader(itertools.chain.from_iterable(map(io.StringIO, blocks)))

        def rows():
            while True:
                try:
                    yield next(reader)
                except StopIteration:
                    return
                except csv.Error as exc:
                    raise ParseError(f"malformed CSV: {exc}", source=source, line=reader.line_num) from None

        body = rows()
        first = next(body, None)
        header = [h.strip() for h in first] if first is not None else []
        has_header = {"subject", "action", "patient"} <= set(header)
        if not has_header and first is not None:
            body = itertools.chain([first], body)
        first_line = 2 if has_header else 1
        for offset, row in enumerate(body):
            lineno = first_line + offset
            if not row or all(not c.strip() for c in row) or row[0].strip().startswith("#"):
                continue
            if has_header:
                if len(row) != len(header):
                    raise ParseError(f"expected {len(header)} columns, got {len(row)}", source=source, line=lineno)
                record = {k: v.strip() for k, v in zip(header, row) if v.strip() != ""}
            else:
                if len(row) not in (3, 5):
                    raise ParseError(f"expected 3 or 5 columns (subject,action,patient[,start,end]), got {len(row)}",
                                     source=source, line=lineno)
                record = dict(zip(["subject", "action", "patient", "start", "end"], (c.strip() for c in row)))
            try:
                yield Triplet.model_validate(record)
            except ValidationError as exc:
                raise ValidationError(exc.message, source=source, line=lineno) from None
    else:
        index = 0
        for lineno, line in enumerate(itertools.chain.from_iterable(part.splitlines() for part in blocks), 1):
            s = line.split("#", 1)[0].strip()
            if not s:
                continue
            yield parse_triplet_line(s.rstrip(";"), source=source, lineno=lineno, index=index)
            index += 1


def read_triplets(path: str | Path, fmt: str | None = None) -> list[Triplet]:
    """Read a triplet stream file (text lines, JSONL of Triplet, or CSV)."""
    return triplets_from_text(read_text(path), source=str(path), fmt=fmt)


def iter_triplets(lines: Iterable[str], source: str = "<stdin>") -> Iterator[Triplet]:
    """Triplets from text lines, one at a time (for streaming from stdin)."""
    for lineno, line in enumerate(lines, 1):
        s = line.split("#", 1)[0].strip()
        if s.startswith("{"):
            yield triplets_from_text(s, source=source, fmt="jsonl")[0]
        elif s:
            yield parse_triplet_line(s, source=source, lineno=lineno)


def read_visual_sentences(path: str | Path) -> list[VisualSentence]:
    """Read visual-sentence JSONL (``left_grasp``, ``left_object``, ``action``, ``right_grasp``, ``right_object``)."""
    return list(iter_visual_sentences(read_text(path), str(path)))


def iter_visual_sentences(text: str, source: str = "<text>") -> Iterator[VisualSentence]:
    """Visual sentences of JSONL ``text`` one at a time (a long file is never held as a list)."""
    return iter_visual_sentences_from_blocks(_blocks(text), source)


def iter_visual_sentences_from_blocks(blocks: Iterable[str], source: str = "<text>") -> Iterator[VisualSentence]:
    """``iter_visual_sentences`` of a text given in blocks of whole lines (``path_blocks``)."""
    for lineno, record in _jsonl_records(blocks, source):
        try:
            yield visual_sentence_from_json(record)
        except ValidationError as exc:
            raise ValidationError(exc.message, source=source, line=lineno) from None


def read_observations(path: str | Path) -> list:
    """Read a JSONL stream of mixed observations (each with a ``type`` field)."""
    text, source = read_text(path), str(path)
    out = []
    for lineno, record in _jsonl_records(_blocks(text), source):
        try:
            out.append(parse_observation(record))
        except ValidationError as exc:
            raise ValidationError(exc.message, source=source, line=lineno) from None
    return out


_PLAN_RESULT_KEYS = frozenset({"commands", "plan", "plans", "steps", "optimal"})


def read_plan(path: str | Path) -> Plan:
    """A plan file: JSON ``{"commands": ["Grasp_PoS(LeftHand, Knife)", ...], "source": ...}`` or text."""
    return plan_from_text(read_text(path), str(path))


def plan_from_text(text: str, source: str = "<text>") -> Plan:
    """A plan file's text (see ``read_plan``); errors name ``source``."""
    if not text.strip():
        raise ParseError("empty plan file", source=source)
    if text.lstrip().startswith("{"):
        data = load_json(text, source)
        if not isinstance(data, dict) or not isinstance(data.get("commands"), list):
            raise ValidationError("a plan file needs a 'commands' list", source=source)
        commands = []
        for i, c in enumerate(data["commands"]):
            try:
                commands.append(Command.parse(c) if isinstance(c, str) else Command.model_validate(c))
            except MirrorError as exc:
                raise ValidationError(f"command {i}: {exc.message}", source=source) from None
        try:   # a planner's result (mirror plan --json) is a plan file: its figures are read past
            return Plan(commands=tuple(commands), **{k: v for k, v in data.items() if k not in _PLAN_RESULT_KEYS})
        except ValidationError as exc:
            raise ValidationError(exc.message, source=source) from None
    try:
        return Plan.parse(text)
    except MirrorError as exc:
        raise type(exc)(exc.message, source=source) from None


def write_jsonl(path: str | Path, values: Iterable) -> Path:
    """Write values (pydantic models) as JSONL, atomically."""
    return atomic_write(path, "".join(v.model_dump_json() + "\n" for v in values))
