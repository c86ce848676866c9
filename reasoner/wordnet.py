"""WordNet 3.0 for the whole project: a reader of the wndb(5WN) database files.

Reads the Princeton database as Debian's ``wordnet-base`` installs it (``/usr/share/wordnet``;
``$MIRROR_WORDNET`` or the ``root`` argument point elsewhere). Synsets are immutable values
named as NLTK names them (``cut.v.01`` = first lemma, part of speech, sense number of that
lemma); the :class:`WordNet` reader answers lookups, relations, closures, morphology
(``slicing`` → ``slice``) and path similarity. NLTK's ``WordNetCorpusReader`` is the test oracle.

Unknown words are not errors: :meth:`WordNet.synsets` returns an empty tuple and
:meth:`WordNet.morphy` returns ``None``. A malformed synset *name* or missing database files
raise :class:`WordNetError`.
"""
from __future__ import annotations

import functools
import os
import re
from bisect import bisect_left
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Iterator

from .errors import MirrorError

DEFAULT_ROOT = "/usr/share/wordnet"
NOUN, VERB, ADJ, ADJ_SAT, ADV = "n", "v", "a", "s", "r"
POS_LIST = (NOUN, VERB, ADJ, ADV)
_FILE_POS = {NOUN: "noun", VERB: "verb", ADJ: "adj", ADJ_SAT: "adj", ADV: "adv"}
_INDEX_POS = {NOUN: NOUN, VERB: VERB, ADJ: ADJ, ADJ_SAT: ADJ, ADV: ADV}

# Pointer symbols of wndb(5WN) by name (semantic and lexical share a symbol).
HYPERNYM, INSTANCE_HYPERNYM, HYPONYM, INSTANCE_HYPONYM = "@", "@i", "~", "~i"
MEMBER_HOLONYM, SUBSTANCE_HOLONYM, PART_HOLONYM = "#m", "#s", "#p"
MEMBER_MERONYM, SUBSTANCE_MERONYM, PART_MERONYM = "%m", "%s", "%p"
ENTAILMENT, CAUSE, ALSO_SEE, VERB_GROUP, SIMILAR_TO, ATTRIBUTE = "*", ">", "^", "$", "&", "="
ANTONYM, DERIVATION = "!", "+"

# Inflectional detachment rules of morphy(7WN), applied after the exception lists.
_DETACHMENT = {
    NOUN: (("s", ""), ("ses", "s"), ("ves", "f"), ("xes", "x"), ("zes", "z"), ("ches", "ch"),
           ("shes", "sh"), ("men", "man"), ("ies", "y")),
    VERB: (("s", ""), ("ies", "y"), ("es", "e"), ("es", ""), ("ed", "e"), ("ed", ""),
           ("ing", "e"), ("ing", "")),
    ADJ: (("er", ""), ("est", ""), ("er", "e"), ("est", "e")),
    ADV: (),
}
_DETACHMENT[ADJ_SAT] = _DETACHMENT[ADJ]
_QUOTED = re.compile(r'"([^"]*)"')
_QUOTED_SPAN = re.compile(r'["].*?["]')


class WordNetError(MirrorError):
    """Missing or malformed WordNet database files, or a synset name that does not exist."""


@dataclass(frozen=True, order=True)
class Pointer:
    """One pointer of a synset: ``symbol`` to the synset at (``pos``, ``offset``).

    ``source``/``target`` are 1-based word numbers for a lexical pointer, 0 for a semantic one.
    """
    symbol: str
    pos: str
    offset: int
    source: int = 0
    target: int = 0

    @property
    def semantic(self) -> bool:
        return self.source == 0 and self.target == 0


@dataclass(frozen=True)
class Synset:
    """A WordNet synset as a value: name, part of speech, byte offset, lemmas, gloss, pointers."""
    name: str
    pos: str
    offset: int
    lexname: str
    lemmas: tuple[str, ...]
    definition: str
    examples: tuple[str, ...]
    pointers: tuple[Pointer, ...]

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Synset) and (self.pos, self.offset) == (other.pos, other.offset)

    def __hash__(self) -> int:
        return hash((self.pos, self.offset))

    def __lt__(self, other: "Synset") -> bool:
        return self.name < other.name

    def __str__(self) -> str:
        return self.name

    def __repr__(self) -> str:
        return f"Synset({self.name!r})"

    @property
    def lemma_names(self) -> tuple[str, ...]:
        """Lemmas as written in the database (multi-word lemmas joined by ``_``)."""
        return self.lemmas

    @property
    def key(self) -> str:
        """``pos:offset``, stable across readers of the same database."""
        return f"{self.pos}:{self.offset:08d}"


def _require(path: Path) -> Path:
    if not path.is_file():
        raise WordNetError(
            f"WordNet database file {path} is missing; install the Debian packages wordnet-base and "
            "wordnet-sense-index (apt-get install wordnet-base wordnet-sense-index) or set "
            "$MIRROR_WORDNET to a folder with the WordNet 3.0 dict files")
    return path


def _lexnames() -> tuple[str, ...]:
    text = (Path(__file__).with_name("wordnet_lexnames.tsv")).read_text(encoding="utf-8")
    return tuple(line.split("\t")[1] for line in text.splitlines() if line.strip())


class WordNet:
    """A reader of one WordNet database folder; synsets are parsed lazily and memoised."""

    def __init__(self, root: str | os.PathLike | None = None):
        self.root = Path(root or os.environ.get("MIRROR_WORDNET") or DEFAULT_ROOT)
        if not self.root.is_dir():
            _require(self.root / "index.noun")
        self._lexnames = _lexnames()
        self._data: dict[str, bytes] = {}
        self._index: dict[str, dict[str, tuple[int, ...]]] | None = None
        self._index_lines: dict[str, tuple[list[bytes], list[bytes], int]] = {}
        self._satellites: frozenset[int] | None = None
        self._exceptions: dict[str, dict[str, tuple[str, ...]]] | None = None
        self._cache: dict[tuple[str, int], Synset] = {}
        self._tags: dict[tuple[str, str], int] | None = None
        self._related: dict[tuple[str, int, tuple[str, ...]], tuple[Synset, ...]] = {}
        for pos in POS_LIST:  # fail early and clearly when the install is incomplete
            _require(self.root / f"index.{_FILE_POS[pos]}")
            _require(self.root / f"data.{_FILE_POS[pos]}")

    # -- raw files -------------------------------------------------------------------------
    def _data_bytes(self, pos: str) -> bytes:
        name = _FILE_POS[pos]
        if name not in self._data:
            self._data[name] = _require(self.root / f"data.{name}").read_bytes()
        return self._data[name]

    @property
    def index(self) -> dict[str, dict[str, tuple[int, ...]]]:
        """``lemma → {pos → synset offsets in sense order}`` from the index files."""
        if self._index is None:
            table: dict[str, dict[str, tuple[int, ...]]] = {}
            for pos in POS_LIST:
                path = _require(self.root / f"index.{_FILE_POS[pos]}")
                for lineno, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
                    if not line or line.startswith(" "):
                        continue
                    lemma, offsets = _parse_index_line(line, path, lineno)
                    table.setdefault(lemma, {})[pos] = offsets
            satellites = self._satellite_offsets()
            for entry in table.values():  # satellites are numbered among satellites, as NLTK does
                if ADJ in entry:
                    entry[ADJ_SAT] = tuple(o for o in entry[ADJ] if o in satellites)
            self._index = table
        return self._index

    def _offsets(self, lemma: str, pos: str) -> tuple[int, ...]:
        """Synset offsets of ``lemma`` as ``pos``, in sense order: from the whole index once it is
        read, else by binary search of the sorted ``index.<pos>`` file (a lookup then costs the
        one file's split, not the parse of all four index files)."""
        if self._index is not None:
            return self._index.get(lemma, {}).get(pos, ())
        name = _FILE_POS[pos]
        if name not in self._index_lines:
            path = _require(self.root / f"index.{name}")
            raw = path.read_bytes().split(b"\n")
            header = next((i for i, line in enumerate(raw) if line and not line.startswith(b" ")), len(raw))
            lines = [line for line in raw[header:] if line and not line.startswith(b" ")]
            self._index_lines[name] = ([line[: line.find(b" ")] for line in lines], lines, header)
        keys, lines, header = self._index_lines[name]
        key = lemma.encode("utf-8")
        i = bisect_left(keys, key)
        if i == len(keys) or keys[i] != key:
            return ()
        _, offsets = _parse_index_line(lines[i].decode("utf-8"), self.root / f"index.{name}", header + i + 1)
        if pos == ADJ_SAT:
            if self._satellites is None:
                self._satellites = self._satellite_offsets()
            offsets = tuple(o for o in offsets if o in self._satellites)
        return offsets

    def _satellite_offsets(self) -> frozenset[int]:
        data = self._data_bytes(ADJ)
        return frozenset(int(line[:8]) for line in data.split(b"\n") if line[9:].split(b" ", 2)[1:2] == [b"s"])

    @property
    def exceptions(self) -> dict[str, dict[str, tuple[str, ...]]]:
        """``pos → {inflected form → base forms}`` from the ``*.exc`` files."""
        if self._exceptions is None:
            table: dict[str, dict[str, tuple[str, ...]]] = {}
            for pos in POS_LIST:
                path = self.root / f"{_FILE_POS[pos]}.exc"
                entries: dict[str, tuple[str, ...]] = {}
                if path.is_file():
                    for line in path.read_text(encoding="utf-8").splitlines():
                        parts = line.split()
                        if len(parts) >= 2:
                            entries[parts[0]] = tuple(parts[1:])
                table[pos] = entries
            table[ADJ_SAT] = table[ADJ]
            self._exceptions = table
        return self._exceptions

    def tag_count(self, lemma: str, pos: str) -> int:
        """Times ``lemma`` was sense-tagged as ``pos`` in the semantic concordances (index.sense).

        A frequency prior for telling a noun use from a verb use; 0 when ``index.sense``
        (Debian ``wordnet-sense-index``) is absent or the lemma was never tagged.
        """
        if self._tags is None:
            tags: dict[tuple[str, str], int] = {}
            path = self.root / "index.sense"
            if path.is_file():
                ss_types = {"1": NOUN, "2": VERB, "3": ADJ, "4": ADV, "5": ADJ}
                for line in path.read_text(encoding="utf-8").splitlines():
                    key, _, rest = line.partition(" ")
                    name, _, lex = key.partition("%")
                    fields = rest.split()
                    if len(fields) == 3 and lex[:1] in ss_types and fields[2].isdigit():
                        k = (name, ss_types[lex[:1]])
                        tags[k] = tags.get(k, 0) + int(fields[2])
            self._tags = tags
        return self._tags.get((lemma.lower().replace(" ", "_"), _INDEX_POS[pos]), 0)

    # -- synsets ---------------------------------------------------------------------------
    def synset_at(self, pos: str, offset: int) -> Synset:
        """The synset at byte ``offset`` of ``data.<pos>``."""
        if pos not in _FILE_POS:
            raise WordNetError(f"unknown part of speech {pos!r} (known: n, v, a, s, r)")
        key = (_INDEX_POS[pos], offset)
        if key not in self._cache:
            data = self._data_bytes(pos)
            end = data.find(b"\n", offset)
            line = data[offset: end if end >= 0 else len(data)].decode("utf-8")
            if not line.startswith(f"{offset:08d} "):
                raise WordNetError(f"no synset at offset {offset}", source=str(self.root / f"data.{_FILE_POS[pos]}"))
            self._cache[key] = self._parse_data_line(line)
        return self._cache[key]

    def synset(self, name: str) -> Synset:
        """The synset called ``name`` (``lemma.pos.NN``, e.g. ``cut.v.01``)."""
        parts = name.rsplit(".", 2)
        if len(parts) != 3 or not parts[2].isdigit() or parts[1] not in _FILE_POS or not parts[0]:
            raise WordNetError(f"malformed synset name {name!r} (expected lemma.pos.NN, e.g. cut.v.01)")
        lemma, pos, number = parts[0].lower(), parts[1], int(parts[2])
        offsets = self._offsets(lemma, pos)
        if not 1 <= number <= len(offsets):
            raise WordNetError(f"no synset {name!r}: {lemma!r} has {len(offsets)} sense(s) as pos {pos!r}")
        return self.synset_at(pos, offsets[number - 1])

    def synsets(self, word: str, pos: str | None = None) -> tuple[Synset, ...]:
        """Synsets of ``word`` (any inflected form) in sense order; empty when WordNet lacks it."""
        word = word.strip().lower().replace(" ", "_")
        result: list[Synset] = []
        for p in (POS_LIST if pos is None else (pos,)):
            for form in self.base_forms(word, p):
                for offset in self._offsets(form, p):
                    result.append(self.synset_at(p, offset))
        return tuple(result)

    def all_synsets(self, pos: str | None = None) -> Iterator[Synset]:
        """Every synset of ``pos`` (or of all parts of speech) in file order."""
        for p in (POS_LIST if pos is None else (_INDEX_POS[pos],)):
            data = self._data_bytes(p)
            start = 0
            while start < len(data):
                end = data.find(b"\n", start)
                end = len(data) if end < 0 else end
                if data[start:start + 1] != b" " and end > start:
                    offset = int(data[start:start + 8])
                    synset = self.synset_at(p, offset)
                    if pos is None or pos == synset.pos or pos == ADJ:
                        yield synset
                start = end + 1

    def glosses(self, pos: str | None = None) -> Iterator[tuple[str, tuple[str, ...], str, tuple[str, ...]]]:
        """(pos, lemmas, definition, examples) of every synset, fast and without building synsets."""
        for p in (POS_LIST if pos is None else (_INDEX_POS[pos],)):
            for raw in self._data_bytes(p).split(b"\n"):
                if not raw or raw[:1] == b" ":
                    continue
                line = raw.decode("utf-8")
                head, _, gloss = line.partition(" | ")
                fields = head.split(" ", 4 + 2 * int(line[14:16], 16))
                words = tuple(w[: w.index("(")] if w.endswith(")") and "(" in w else w for w in fields[4:-1:2])
                gloss = gloss.strip()
                yield (fields[2], words, _QUOTED_SPAN.sub("", gloss).strip().strip("; "),
                       tuple(_QUOTED.findall(gloss)))

    def _parse_data_line(self, line: str) -> Synset:
        head, _, gloss = line.partition(" | ")
        fields = head.split()
        try:
            offset, lexnum, pos = int(fields[0]), int(fields[1]), fields[2]
            count = int(fields[3], 16)
            words, i = [], 4
            for _ in range(count):
                word = fields[i]
                if pos in (ADJ, ADJ_SAT) and word.endswith(")") and "(" in word:
                    word = word[: word.index("(")]
                words.append(word)
                i += 2
            pointers, n_ptr = [], int(fields[i])
            i += 1
            for _ in range(n_ptr):
                symbol, target, tpos, st = fields[i], int(fields[i + 1]), fields[i + 2], fields[i + 3]
                pointers.append(Pointer(symbol, tpos, target, int(st[:2], 16), int(st[2:], 16)))
                i += 4
        except (IndexError, ValueError) as exc:
            raise WordNetError(f"malformed synset line ({exc})", text=line, line=1, column=1) from None
        gloss = gloss.strip()
        examples = _QUOTED.findall(gloss)  # examples are the quoted parts of the gloss
        definition = _QUOTED_SPAN.sub("", gloss).strip().strip("; ")
        first = words[0].lower()
        senses = self._offsets(first, pos)
        number = senses.index(offset) + 1 if offset in senses else 0
        return Synset(name=f"{first}.{pos}.{number:02d}", pos=pos, offset=offset,
                      lexname=self._lexnames[lexnum] if lexnum < len(self._lexnames) else str(lexnum),
                      lemmas=tuple(words), definition=definition, examples=tuple(examples),
                      pointers=tuple(pointers))

    # -- relations -------------------------------------------------------------------------
    def related(self, synset: Synset, *symbols: str) -> tuple[Synset, ...]:
        """Synsets reached by semantic pointers with any of ``symbols``, sorted by name."""
        key = (synset.pos, synset.offset, symbols)
        found = self._related.get(key)
        if found is None:
            found = self._related[key] = tuple(sorted(
                {self.synset_at(p.pos, p.offset) for p in synset.pointers if p.symbol in symbols and p.semantic}))
        return found

    def hypernyms(self, synset: Synset) -> tuple[Synset, ...]:
        return self.related(synset, HYPERNYM)

    def instance_hypernyms(self, synset: Synset) -> tuple[Synset, ...]:
        return self.related(synset, INSTANCE_HYPERNYM)

    def hyponyms(self, synset: Synset) -> tuple[Synset, ...]:
        return self.related(synset, HYPONYM)

    def instance_hyponyms(self, synset: Synset) -> tuple[Synset, ...]:
        return self.related(synset, INSTANCE_HYPONYM)

    def closure(self, synset: Synset, symbols: Iterable[str], depth: int | None = None) -> tuple[Synset, ...]:
        """Breadth-first transitive closure over ``symbols`` up to ``depth`` steps (``synset`` excluded)."""
        symbols = tuple(symbols)
        seen, order, frontier, level = {synset}, [], [synset], 0
        while frontier and (depth is None or level < depth):
            nxt = []
            for s in frontier:
                for r in self.related(s, *symbols):
                    if r not in seen:
                        seen.add(r)
                        order.append(r)
                        nxt.append(r)
            frontier, level = nxt, level + 1
        return tuple(order)

    def hyponyms_to_depth(self, synset: Synset, depth: int = 3) -> tuple[Synset, ...]:
        """Hyponyms and instance hyponyms down to ``depth`` levels, breadth first."""
        return self.closure(synset, (HYPONYM, INSTANCE_HYPONYM), depth)

    def hypernym_paths(self, synset: Synset) -> list[list[Synset]]:
        """Every path from a root to ``synset`` over hypernym and instance-hypernym pointers."""
        ups = self.hypernyms(synset) + self.instance_hypernyms(synset)
        if not ups:
            return [[synset]]
        return [path + [synset] for up in ups for path in self.hypernym_paths(up)]

    def is_under(self, synset: Synset, ancestor: Synset) -> bool:
        """True when ``ancestor`` is ``synset`` or one of its (instance) hypernyms, transitively."""
        return synset == ancestor or ancestor in self.closure(synset, (HYPERNYM, INSTANCE_HYPERNYM))

    def _depths(self, synset: Synset, simulate_root: bool) -> dict[object, int]:
        depth, queue = {}, deque([(synset, 0)])
        while queue:
            s, d = queue.popleft()
            if s in depth:
                continue
            depth[s] = d
            queue.extend((h, d + 1) for h in self.hypernyms(s) + self.instance_hypernyms(s))
        if simulate_root:
            depth["*ROOT*"] = max(depth.values()) + 1
        return depth

    def shortest_path_distance(self, a: Synset, b: Synset, simulate_root: bool = False) -> int | None:
        """Edges on the shortest hypernym path joining ``a`` and ``b`` (``None`` when none)."""
        if a == b:
            return 0
        da, db = self._depths(a, simulate_root), self._depths(b, simulate_root)
        common = [da[s] + db[s] for s in da if s in db]
        return min(common) if common else None

    def path_similarity(self, a: Synset, b: Synset, simulate_root: bool = True) -> float | None:
        """1 / (1 + shortest path length); verbs get a simulated common root, as in NLTK."""
        needs_root = simulate_root and (a.pos == VERB or b.pos == VERB)
        distance = self.shortest_path_distance(a, b, simulate_root=needs_root)
        return None if distance is None else 1.0 / (distance + 1)

    def lowest_common_hypernyms(self, a: Synset, b: Synset) -> tuple[Synset, ...]:
        """The deepest synsets that are hypernyms (or self) of both."""
        ups_a = set(self.closure(a, (HYPERNYM, INSTANCE_HYPERNYM))) | {a}
        ups_b = set(self.closure(b, (HYPERNYM, INSTANCE_HYPERNYM))) | {b}
        common = ups_a & ups_b
        if not common:
            return ()
        depth = {s: max(len(p) for p in self.hypernym_paths(s)) - 1 for s in common}
        deepest = max(depth.values())
        return tuple(sorted(s for s in common if depth[s] == deepest))

    # -- word-level conveniences (for the learner's generalisation) -----------------------
    def synonyms(self, word: str, pos: str | None = None) -> tuple[str, ...]:
        """Lemma names sharing a synset with any sense of ``word`` (sorted, ``word`` excluded)."""
        base = {f for p in (POS_LIST if pos is None else (pos,)) for f in self.base_forms(word, p)}
        names = {l.lower() for s in self.synsets(word, pos) for l in s.lemmas}
        return tuple(sorted(names - base - {word.lower()}))

    def word_is_a(self, word: str, ancestor: str | Synset, pos: str | None = None) -> bool:
        """True when some sense of ``word`` is ``ancestor`` or lies under it (``slicing`` is a ``cut.v.01``)."""
        target = self.synset(ancestor) if isinstance(ancestor, str) else ancestor
        return any(self.is_under(s, target) for s in self.synsets(word, pos or target.pos))

    def word_similarity(self, a: str, b: str, pos: str | None = None) -> float:
        """Largest path similarity over the senses of two words (0.0 when unrelated or unknown)."""
        best = 0.0
        for sa in self.synsets(a, pos):
            for sb in self.synsets(b, pos or sa.pos):
                if sa.pos == sb.pos or {sa.pos, sb.pos} <= {ADJ, ADJ_SAT}:
                    best = max(best, self.path_similarity(sa, sb) or 0.0)
        return best

    # -- morphology ------------------------------------------------------------------------
    def base_forms(self, form: str, pos: str) -> tuple[str, ...]:
        """Lemmas of WordNet that ``form`` may inflect (morphy(7WN)); empty when none."""
        form = form.lower().replace(" ", "_")
        index_pos = _INDEX_POS[pos]

        def known(forms: Iterable[str]) -> list[str]:
            out: list[str] = []
            for f in forms:
                if self._offsets(f, index_pos) and f not in out:
                    out.append(f)
            return out

        def detach(forms: Iterable[str]) -> list[str]:
            return [f[: len(f) - len(old)] + new for f in forms for old, new in _DETACHMENT[pos] if f.endswith(old)]

        exceptions = self.exceptions[pos]
        if form in exceptions:
            return tuple(known((form, *exceptions[form])))
        forms = detach([form])
        found = known([form, *forms])
        while not found and forms:
            forms = detach(forms)
            found = known(forms)
        return tuple(found)

    def morphy(self, form: str, pos: str | None = None) -> str | None:
        """The first base form of ``form`` (trying n, v, a, r when ``pos`` is None), or ``None``."""
        for p in (POS_LIST if pos is None else (pos,)):
            forms = self.base_forms(form, p)
            if forms:
                return forms[0]
        return None


def _parse_index_line(line: str, path: Path, lineno: int) -> tuple[str, tuple[int, ...]]:
    fields = line.split()
    try:
        n_synsets, n_ptrs = int(fields[2]), int(fields[3])
        offsets = fields[6 + n_ptrs:]
        if len(offsets) != n_synsets:
            raise ValueError(f"{n_synsets} synsets announced, {len(offsets)} listed")
        return fields[0], tuple(int(o) for o in offsets)
    except (IndexError, ValueError) as exc:
        raise WordNetError(f"malformed index line ({exc})", source=str(path), line=lineno) from None


@functools.lru_cache(maxsize=4)
def _open(root: str) -> WordNet:
    return WordNet(root)


def open_wordnet(root: str | os.PathLike | None = None) -> WordNet:
    """The shared reader of ``root`` (default ``$MIRROR_WORDNET`` or ``/usr/share/wordnet``)."""
    return _open(str(Path(root or os.environ.get("MIRROR_WORDNET") or DEFAULT_ROOT)))
