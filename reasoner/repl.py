"""``mirror repl``: compose and try lexicon entries interactively, then reason with them.

Type an entry ``Cut := (AP\\NP)/NP : \\y.\\x.cut(x,y) -> divided(y)`` to parse, type-check and
add it; ``help`` lists the commands. The same commands run from a pipe
(``mirror repl < script.txt``): each line is echoed as ``> line``, and the first error stops the
script with exit status 2. A line ending in ``\\`` (or with an unclosed parenthesis) continues on
the next; an empty line ends the entry as it stands (Ctrl-C at the terminal cancels it). A failed
command prints only its error (on stderr). State changes (entries added, removed, reweighted,
loaded, learned) can be undone. At the terminal Ctrl-C cancels the current input and Ctrl-D on an
empty line quits, asking first when the lexicon has unsaved changes.

λ-terms typed at the REPL (``normalize``, ``type``, ``unify``, ``why``) read the way entries do:
a binder's body extends as far right as it can (``\\x.p(x) -> q(x)`` is one λ-term), the
``scope="wide"`` of :func:`reasoner.logic.parse`.
"""
from __future__ import annotations

import math
import os
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

from .cli import Stopped
from .errors import MirrorError, ValidationError

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_LEXICON = ROOT / "corpora" / "maniac" / "seed.ccg"
HISTORY = Path(os.environ.get("MIRROR_HISTORY", Path.home() / ".mirror_history"))

HELP = """\
Entries     Word := Category : semantics [@ weight]   add an entry (type-checked)
            word => Category {semantics}             ... in NLTK's notation
parse W...  the best parses of the tokens with their derivation
normalize T β-normal form of a λ-term          type T     its type (and the constants')
unify A ; B higher-order pattern unification (free variables of A are the unknowns)
lexicon [P] entries whose word matches the regex P
remove W [N]  remove W's entries (or its N-th)  weight W N X  set the N-th entry's weight
learn FILE  learn from a training JSONL, starting from the current lexicon
observe FILE  read a triplet stream   observe S A P [; S A P ...]  add typed triplets to it
deduce      the final state with hidden facts     why FACT  the reason of a fact (facts are lower case)
holds F     bindings that make F true             plan GOAL [with o1,o2,...]  a shortest plan
instruct TEXT [| o1,o2,...]  read an English instruction (its readings and probabilities), plan it
save [FILE.ccg | FILE.json]  a lexicon, or a Mind configuration (Mind.load reads it)
load FILE   undo (says what it undid)  help  quit
λ-terms read with wide binder scope, as entries do: \\x.p(x) -> q(x) is one λ-term.
Ctrl-C cancels the current input (an unfinished '(' too; or end it with an empty line);
Ctrl-D on an empty line quits (asking first when there are unsaved changes)."""

COMMANDS = ["parse", "normalize", "type", "unify", "lexicon", "remove", "weight", "learn", "observe",
            "deduce", "why", "holds", "plan", "instruct", "save", "load", "undo", "help", "quit", "exit"]
_ENTRY = re.compile(r"^\s*\S.*?:=")
_NLTK_ENTRY = re.compile(r"^\s*[^\s:=-]+\s*=>")   # NLTK's ``word => Category {semantics}``
_FILE_COMMANDS = ("save", "load", "learn", "observe")   # their argument is a path (tab-completed)
_LOWER_CASE_HINT = "facts are lower case"


@dataclass
class Session:
    """The REPL's state: the lexicon (with an undo stack), the last episode and its world."""
    lexicon: object = None
    path: Path | None = None
    undo_stack: list = field(default_factory=list)
    triplets: list = field(default_factory=list)
    world: object = None
    generalize: bool = True   # False: ignore the lexicon's 'generalize' directive
    saved: object = None   # the lexicon as last loaded or saved (unsaved changes: lexicon is not saved)

    def __post_init__(self):
        if self.saved is None:
            self.saved = self.lexicon

    @classmethod
    def start(cls, lexicon_path: str | None = None, generalize: bool = True) -> Session:
        from .ccg import Lexicon
        path = Path(lexicon_path) if lexicon_path else (DEFAULT_LEXICON if DEFAULT_LEXICON.exists() else None)
        lexicon = Lexicon.load(path) if path else Lexicon()
        return cls(lexicon=lexicon, path=path if lexicon_path else None, generalize=generalize)

    @property
    def parsing_lexicon(self):
        """The lexicon parsing uses: the session's, without its 'generalize' directive when
        generalisation is off."""
        return self.lexicon if self.generalize else self.lexicon.with_generalize(None)

    # ------------------------------------------------------------------ dispatch
    def run(self, line: str) -> str:
        """Execute one command line and return what it prints; errors raise ``MirrorError``."""
        line = line.strip()
        if not line or line.startswith("#"):
            return ""
        if _ENTRY.match(line):
            return self.add_entry(line)
        word, _, rest = line.partition(" ")
        if word not in COMMANDS and _NLTK_ENTRY.match(line):
            return self.add_entry(line, notation="nltk")
        handler = getattr(self, f"cmd_{word}", None)
        if handler is None:
            import difflib
            near = difflib.get_close_matches(word, COMMANDS, n=3)
            hint = f" (did you mean {', '.join(near)}?)" if near else ""
            raise ValidationError(f"unknown command {word!r}{hint}; an entry needs ':=' — type 'help'")
        return handler(rest.strip())

    def _change(self, lexicon, what: str) -> None:
        """Make ``lexicon`` current; ``what`` (``added Slice := ...``) is what ``undo`` undoes."""
        self.undo_stack.append((self.lexicon, what))
        self.lexicon = lexicon

    @property
    def unsaved(self) -> list[str]:
        """What changed since the lexicon was last loaded or saved (oldest first)."""
        if self.lexicon is self.saved:
            return []
        pending = []
        for previous, what in reversed(self.undo_stack):
            pending.append(what)
            if previous is self.saved:
                break
        return pending[::-1]

    # ------------------------------------------------------------------ lexicon
    def add_entry(self, text: str, notation: str = "ccg") -> str:
        """Add the entry of one line (``.ccg`` notation, or NLTK's ``word => Cat {sem}``)."""
        one = _read_nltk_entry(text) if notation == "nltk" else _read_entry(text)
        if not one.entries:
            raise ValidationError("no entry found in the line")
        from dataclasses import replace
        # re-check each entry against this lexicon's atom types (NP : e, AP : t, ...)
        new = self.lexicon.with_entries(*(replace(e, semantic_type=None) for e in one.entries))
        warnings = self._unknown_atoms(one.entries)
        self._change(new, "added " + "; ".join(str(e) for e in one.entries))
        return "\n".join([f"added {e}" for e in one.entries] + warnings)

    def _unknown_atoms(self, entries) -> list[str]:
        """Warnings for atomic categories that no entry, ``type`` or ``start`` line knows."""
        from .ccg.category import atoms
        known = set(dict(self.lexicon.atom_types))
        for e in self.lexicon.entries:
            known |= atoms(e.category)
        for c in self.lexicon.starts:
            known |= atoms(c)
        for rule in (*self.lexicon.unary, *self.lexicon.generators):
            known |= atoms(rule.category) if hasattr(rule, "category") else atoms(rule.source) | atoms(rule.target)
        import difflib
        out = []
        for e in entries:
            for name in sorted(atoms(e.category) - known):
                near = [k for k in sorted(known) if k.casefold() == name.casefold()] or \
                    difflib.get_close_matches(name, sorted(known), n=1)
                hint = f" (did you mean {near[0]}?)" if near else ""
                out.append(f"warning: the atomic category {name!r} in {e.word}'s entry is new: no "
                           f"entry or 'type' line of the lexicon uses it{hint}")
        return out

    def cmd_lexicon(self, pattern: str) -> str:
        try:
            rx = re.compile(pattern) if pattern else None
        except re.error as exc:
            raise ValidationError(f"bad pattern {pattern!r}: {exc}") from None
        lines = [str(e) for e in self.lexicon.entries if rx is None or rx.search(e.word)]
        return "\n".join(lines) if lines else "(no entries)"

    def _entries(self, word: str):
        found = [e for e in self.lexicon.entries if e.word == word]
        if not found:
            raise ValidationError(f"no entries for {word!r}")
        return found

    def cmd_remove(self, rest: str) -> str:
        parts = rest.split()
        if not parts or len(parts) > 2:
            raise ValidationError("usage: remove WORD [N]")
        found = self._entries(parts[0])
        victims = found if len(parts) == 1 else [found[self._index(parts[1], found)]]
        ids = {id(e) for e in victims}
        self._change(self.lexicon.without_entries(lambda e: id(e) in ids),
                     "removed " + "; ".join(str(e) for e in victims))
        return "\n".join(f"removed {e}" for e in victims)

    @staticmethod
    def _index(text: str, found: list) -> int:
        try:
            n = int(text)
        except ValueError:
            raise ValidationError(f"entry number must be an integer, got {text!r}") from None
        if not 1 <= n <= len(found):
            raise ValidationError(f"entry number {n} out of range 1..{len(found)}")
        return n - 1

    def cmd_weight(self, rest: str) -> str:
        parts = rest.split()
        if len(parts) != 3:
            raise ValidationError("usage: weight WORD N VALUE")
        found = self._entries(parts[0])
        entry = found[self._index(parts[1], found)]
        try:
            value = float(parts[2])
        except ValueError:
            raise ValidationError(f"weight must be a number, got {parts[2]!r}") from None
        if not math.isfinite(value):
            raise ValidationError(f"weight must be finite, got {parts[2]!r}")
        self._change(self.lexicon.with_weights({entry: value}),
                     f"weight of {entry.word} #{parts[1]} {entry.weight} -> {value}")
        return f"weight of {entry.word} #{parts[1]} = {value}"

    def cmd_undo(self, rest: str) -> str:
        if not self.undo_stack:
            return "nothing to undo"
        self.lexicon, what = self.undo_stack.pop()
        return f"undid: {what} (now {len(self.lexicon.entries)} entries)"

    def cmd_save(self, rest: str) -> str:
        path = Path(rest) if rest else self.path
        if path is None:
            raise ValidationError("usage: save FILE.ccg (a lexicon) or FILE.json (a Mind configuration); "
                                  "no file loaded yet")
        suffix = path.suffix.lower()
        if suffix == ".json":  # what Mind.load reads: the configuration with this lexicon
            from .mind import Mind
            Mind(self.lexicon).save(path)
            what = "as a Mind configuration: Mind.load reads it"
        elif suffix == ".ccg":
            self.lexicon.save(path)
            what = "as a .ccg lexicon"
        else:
            raise ValidationError(f"save writes FILE.ccg (a lexicon) or FILE.json (a Mind configuration), "
                                  f"not {path.name!r}: the suffix says the format")
        self.path, self.saved = path, self.lexicon
        return f"saved {len(self.lexicon.entries)} entries to {path} {what}"

    def cmd_load(self, rest: str) -> str:
        from .ccg import Lexicon
        if not rest:
            raise ValidationError("usage: load FILE")
        if Path(rest).suffix.lower() == ".json":
            from .mind import Mind
            lexicon = Mind.load(rest).lexicon
        else:
            lexicon = Lexicon.load(rest)
        self._change(lexicon, f"load {rest} ({len(self.lexicon.entries)} entries before)")
        self.path, self.saved = Path(rest), lexicon
        return f"loaded {len(lexicon.entries)} entries from {rest}"

    def cmd_learn(self, rest: str) -> str:
        from . import ccg
        if not hasattr(ccg, "learn"):
            raise MirrorError("the lexicon learner is not built yet")
        from .ccg.training import read_examples
        examples = read_examples(rest)
        learned = ccg.learn(examples, self.lexicon)
        self._change(learned, f"learn {rest} ({len(self.lexicon.entries)} entries before)")
        return f"learned from {len(examples)} examples: {len(learned.entries)} entries"

    # ------------------------------------------------------------------ logic
    def cmd_normalize(self, rest: str) -> str:
        from .logic import normalize
        return str(normalize(_term(rest)))

    def cmd_type(self, rest: str) -> str:
        from .logic import infer_types
        result = infer_types(_term(rest))
        consts = ", ".join(f"{k}: {v}" for k, v in sorted(result.constants.items()))
        return f"{result.type}" + (f"   where {consts}" if consts else "")

    def cmd_unify(self, rest: str) -> str:
        from .logic import unify_pattern
        if ";" not in rest:
            raise ValidationError("usage: unify PATTERN ; TERM")
        a, b = (s.strip() for s in rest.split(";", 1))
        solution = unify_pattern(_term(a), _term(b), ground_args="abstract")
        return "\n".join(f"{k} := {v}" for k, v in sorted(solution.items(), key=lambda kv: str(kv[0]))) or "(identical)"

    def cmd_parse(self, rest: str) -> str:
        from .ccg import parse
        from .ccg.derivation import layout
        if not rest:
            raise ValidationError("usage: parse TOKEN...")
        parses = parse(self.parsing_lexicon, rest, k=3)
        if not parses:
            return f"no parse for {rest!r}"
        best = parses[0]
        out = [layout(best.derivation), ""]
        for p in parses:
            out.append(f"{p.probability:.4f}  {p.semantics}")
            out.extend(f"        {e.word}: {e.provenance} ({e})" for e in p.generalised)
        out.extend(_generated_notes(best.derivation))
        return "\n".join(out)

    # ------------------------------------------------------------------ reasoning
    def cmd_observe(self, rest: str) -> str:
        triplets = self._observed(rest)
        from .axioms import Domain, World
        world = World.from_triplets(triplets, self.parsing_lexicon, domain=Domain.from_lexicon(self.lexicon))
        self.triplets, self.world = triplets, world
        return f"observed {len(triplets)} triplets, {world.steps} actions with meanings"

    def _observed(self, rest: str) -> list:
        """``observe FILE`` (a new sequence) or ``observe S A P [; S A P ...]`` (triplets typed
        at the prompt, appended to the current sequence)."""
        from .streams import parse_triplet_line, read_triplets
        if not rest:
            raise ValidationError("usage: observe FILE, or observe SUBJECT ACTION PATIENT [; ...]")
        if Path(rest).exists() or len(rest.split()) == 1:
            return read_triplets(rest)
        typed = [parse_triplet_line(part, source="<repl>", index=len(self.triplets) + i)
                 for i, part in enumerate(p for p in rest.split(";") if p.strip())]
        return [*self.triplets, *typed]

    def _need_world(self):
        if self.world is None:
            raise ValidationError("observe a sequence first (observe FILE)")
        return self.world

    def cmd_deduce(self, rest: str) -> str:
        state = self._need_world().final
        lines = [f"  {f}" for f in state.facts]
        return f"final state after {state.time} actions:\n" + ("\n".join(lines) or "  (nothing holds)")

    def cmd_why(self, rest: str) -> str:
        state = self._need_world().final
        wanted = str(_term(rest))
        for f in state.facts:
            if f.fact.replace(" ", "") == wanted.replace(" ", ""):
                return str(f)
        if wanted != wanted.lower():
            lower = [f for f in state.facts if f.fact.replace(" ", "") == wanted.lower().replace(" ", "")]
            hint = f"; {_LOWER_CASE_HINT}: {lower[0]}" if lower else \
                f" ({_LOWER_CASE_HINT}: try why {wanted.lower()})"
            return f"{wanted} does not hold in the final state{hint}"
        return f"{wanted} does not hold in the final state"

    def cmd_holds(self, rest: str) -> str:
        answers = self._need_world().holds(rest)
        if not answers:
            return "no"
        if answers == [{}]:
            return "yes"
        return "\n".join(", ".join(f"{k} = {v}" for k, v in sorted(a.items())) for a in answers)

    def cmd_plan(self, rest: str) -> str:
        from .axioms import Domain, plan
        goal, objects = rest, []
        m = re.match(r"^(.*)\bwith\s+([\w,\s]+)$", rest)
        if m:
            goal, objects = m.group(1), [o.strip() for o in m.group(2).split(",") if o.strip()]
        if not goal.strip():
            raise ValidationError("usage: plan GOAL [with obj1,obj2,...]")
        init = self.world.final.all if self.world is not None else ()
        warnings = self._check_plan_objects(goal.strip(), objects, init)
        result = plan(Domain.from_lexicon(self.lexicon), goal.strip(), init=init, objects=objects, time_limit=30)
        steps = [f"{i + 1}. {c}" for i, c in enumerate(result.plan.commands)] or ["(the goal already holds)"]
        return "\n".join(warnings + steps)

    def _check_plan_objects(self, goal: str, objects: list[str], init) -> list[str]:
        """What ``mirror plan`` checks (``axioms.diagnose.check_plan_objects``, its one home): a
        goal object neither the lexicon knows nor 'with'/the observed state declares is refused;
        a 'with' object the lexicon does not know is planned with, with a warning (returned)."""
        from .axioms.diagnose import check_plan_objects
        source = f"the lexicon {self.path}" if self.path else "the lexicon"
        found = check_plan_objects(self.lexicon, goal, objects, init, source=source, what="with",
                                   declare="'plan GOAL with OBJECT,...' (or observe a stream in which it is)")
        return [f"warning: {w}" for w in found]

    def cmd_instruct(self, rest: str) -> str:
        """Read an instruction with the instruction grammar (reasoner/instruct.py) and plan it;
        after '|' the objects present besides those it names."""
        from .instruct import describe, instruct
        from .mind import Mind
        text, _, objects = rest.partition("|")
        if not text.strip():
            raise ValidationError("usage: instruct TEXT [| obj1,obj2,...]")
        mind = Mind(self.lexicon, generalize=self.generalize)
        out = instruct(mind, text.strip(), [o.strip() for o in objects.split(",") if o.strip()], time_limit=30)
        lines = [describe(out.instruction)]
        for goal, step in zip(out.instruction.goals, out.steps):
            lines.append(f"goal: {goal}")
            lines += [f"  {i + 1}. {c}" for i, c in enumerate(step.plan.commands)] or ["  (it already holds)"]
        return "\n".join(lines)

    def cmd_help(self, rest: str) -> str:
        return HELP

    def cmd_quit(self, rest: str) -> str:
        raise EOFError

    cmd_exit = cmd_quit


# ---------------------------------------------------------------------- front ends

def _term(text: str):
    """A λ-term typed at the REPL, read as entries are (wide binder scope)."""
    from .logic import parse
    return parse(text, source="<repl>", scope="wide")


def _read_entry(text: str):
    from .ccg import Lexicon
    return Lexicon.from_text(text, source="<repl>", notation="ccg")


def _read_nltk_entry(text: str):
    """NLTK's ``peeling => (AP\\NP)/NP {\\y.\\x.peel(x,y)}`` as lexicon files read it; the atoms
    it names are declared primitives (an atom new to the lexicon gets a warning instead)."""
    from .ccg import Lexicon
    rest = text.partition(">")[2]
    names = sorted(set(re.findall(r"[A-Za-z][A-Za-z0-9_]*", rest.split("{", 1)[0])) - {"var"})
    prefix = f":- {', '.join(names)}\n" if names else ""
    try:
        return Lexicon.from_text(prefix + text, source="<repl>", notation="nltk")
    except MirrorError as exc:
        if not prefix or exc.line is None or exc.line < 2 or type(exc).__init__ is not MirrorError.__init__:
            raise
        raise type(exc)(exc.message, source="<repl>", line=exc.line - 1, column=exc.column,
                        text=text) from None


def _generated_notes(derivation) -> list[str]:
    """Notes for the words of a parse that no written entry supplied (a generator made them)."""
    from .ccg.cli import generated_words
    return [f"note: {n}" for n in generated_words(derivation, "a misspelling? 'lexicon' lists the words")]


def _incomplete(text: str) -> bool:
    return text.endswith("\\") or text.count("(") > text.count(")")


def _logical_lines(lines, source: str = "<script>"):
    """Join continuation lines (trailing backslash or unclosed parenthesis); an empty line ends
    an unfinished one as it stands (its error then says what is missing)."""
    return (text for _, text, _ in _numbered_lines(lines, source))


def _starts_command(line: str) -> bool:
    """Does a script line read as a command or an entry of its own (``why p(x)``, ``a := N``),
    not as the rest of an unclosed '(' (``-> q(x))``, ``load(x))``)?"""
    word = line.split(None, 1)[0] if line.strip() else ""
    return (word in COMMANDS and (line.strip() == word or line.lstrip()[len(word)].isspace())) \
        or bool(_ENTRY.match(line))


def _unclosed(parts: list[tuple[int, str]]) -> tuple[int, int]:
    """(line number, column) of the last '(' left open in the physical lines ``parts``."""
    stack = []
    for n, text in parts:
        for col, ch in enumerate(text, 1):
            if ch == "(":
                stack.append((n, col))
            elif ch == ")" and stack:
                stack.pop()
    return stack[-1]


def _numbered_lines(lines, source: str = "<script>"):
    """(number of its first script line, logical line, whether it is that one line as written)
    for each logical line of a script. A line left with an unclosed '(' whose next line starts a
    command of its own is an error naming the script line and column of that '(' (the next line
    is not swallowed as its continuation)."""
    buf, parts, seen = "", [], []
    for n, raw in enumerate(lines, 1):
        line = raw.rstrip("\n")
        seen.append(line)
        if buf and not line.strip():
            yield parts[0][0], buf.removesuffix("\\"), False
            buf, parts = "", []
            continue
        if buf and not buf.endswith("\\") and _starts_command(line):
            at, col = _unclosed(parts)
            raise ValidationError(f"unclosed '(' (line {n} starts a command of its own: "
                                  "close the '(' or end the line with '\\' to go on)",
                                  source=source, line=at, column=col, text="\n".join(seen))
        if buf:
            buf = buf.removesuffix("\\").rstrip() + " " + line.strip()
        else:
            buf = line
        parts.append((n, line))
        if _incomplete(buf):
            continue
        yield parts[0][0], buf, len(parts) == 1
        buf, parts = "", []
    if buf:
        yield parts[0][0], buf, False


def run_script(session: Session, lines, out=None, source: str = "<stdin>") -> int:
    """Run commands non-interactively; stop at the first error (exit status 2)."""
    out = sys.stdout if out is None else out  # looked up per call: sys.stdout may be replaced
    commands = _numbered_lines(lines, source)
    while True:
        try:
            first, line, whole = next(commands)
        except StopIteration:
            return 0
        except MirrorError as exc:  # a script line that cannot be a command (an unclosed '(')
            print(f"mirror repl: error: {exc}", file=sys.stderr)
            return 2
        if not line.strip() or line.strip().startswith("#"):
            continue
        try:
            result = session.run(line)
        except EOFError:
            return 0
        except MirrorError as exc:  # a failed command prints nothing on stdout, only the error
            print(f"mirror repl: error: {_in_script(exc, line, first, whole, source)}", file=sys.stderr)
            return 2
        print(f"> {line}", file=out)
        if result:
            print(result, file=out)


def _in_script(exc: MirrorError, line: str, first: int, whole: bool, source: str) -> MirrorError:
    """``exc``, raised by the command ``line`` of a script (its first line ``first``; ``whole``:
    it is that one line as written), placed in the script: ``SOURCE:LINE:COLUMN`` with the caret
    under the script line when it points into the command's own text (``<repl>:1:4`` of the
    argument of ``type NP : e`` is ``<stdin>:1:9``), else ``SOURCE:LINE:`` before the message
    (which keeps a file's own location: ``load``)."""
    inner = exc.text.splitlines()[exc.line - 1] if exc.source == "<repl>" and exc.text and exc.line \
        and exc.column and 1 <= exc.line <= len(exc.text.splitlines()) else None
    at = line.find(inner) if inner else -1
    if whole and at >= 0:
        return MirrorError(exc.message, source=source, line=first, column=exc.column + at,
                           text="\n" * (first - 1) + line)
    message = exc.message if exc.source == "<repl>" else str(exc)
    return MirrorError(message, source=source, line=first)


def _completer(session: Session):
    from prompt_toolkit.completion import Completer, Completion, PathCompleter
    from prompt_toolkit.document import Document
    paths = PathCompleter(expanduser=True)

    class _C(Completer):
        def get_completions(self, document, complete_event):
            word = document.get_word_before_cursor(WORD=True)
            before = document.text_before_cursor
            command, _, arg = before.lstrip().partition(" ")
            if command in _FILE_COMMANDS and " " in before.lstrip():  # a file path
                arg = arg.lstrip()
                yield from paths.get_completions(Document(arg, len(arg)), complete_event)
                return
            pool = set(COMMANDS) if " " not in before.strip() else set()
            pool |= set(session.lexicon.words)
            for e in session.lexicon.entries:
                pool.add(str(e.category))
                if e.semantics is not None:
                    from .logic import constants
                    pool |= {c.name if hasattr(c, "name") else str(c) for c in constants(e.semantics)}
            for cand in sorted(pool):
                if cand.startswith(word) and cand != word:
                    yield Completion(cand, start_position=-len(word))
    return _C()


def interactive(session: Session) -> int:
    """The prompt_toolkit loop: history across runs, tab completion, multi-line entries."""
    from prompt_toolkit import PromptSession
    from prompt_toolkit.history import FileHistory
    try:
        history = FileHistory(str(HISTORY))
    except OSError:
        history = None
    prompt = PromptSession(history=history, completer=_completer(session), complete_while_typing=False)
    print("mirror lexicon REPL — 'help' for commands, Ctrl-C cancels the input, Ctrl-D quits")
    hinted = False
    while True:
        try:
            text = prompt.prompt("mirror> ")
            while _incomplete(text):
                if not hinted:
                    print("(unfinished: go on on the next line; an empty line ends it, Ctrl-C cancels it)")
                    hinted = True
                more = prompt.prompt("   ...> ")
                if not more.strip():
                    text = text.removesuffix("\\")
                    break
                text = text.removesuffix("\\") + " " + more
        except Stopped:            # SIGTERM/SIGHUP end the REPL (Ctrl-C only what it interrupts)
            raise
        except KeyboardInterrupt:  # cancels the current input, not the REPL
            print("(cancelled)")
            continue
        except EOFError:
            if _may_quit(session, prompt):
                return 0
            continue
        try:
            result = session.run(text)
        except EOFError:
            if _may_quit(session, prompt):
                return 0
            continue
        except MirrorError as exc:
            print(f"error: {exc}")
            continue
        except Stopped:            # SIGTERM/SIGHUP end the REPL (Ctrl-C only what it interrupts)
            raise
        except KeyboardInterrupt:  # Ctrl-C during a long command (a plan, a parse): the REPL goes on
            print("(interrupted: the lexicon is as it was before the command)")
            continue
        if result:
            print(result)


def _may_quit(session: Session, prompt) -> bool:
    """Quit now? Asks first when the lexicon has unsaved changes (y or Ctrl-D: quit)."""
    pending = session.unsaved
    if not pending:
        print()
        return True
    shown = "; ".join(pending[-3:]) + (f" and {len(pending) - 3} more" if len(pending) > 3 else "")
    print(f"unsaved changes ({len(pending)}): {shown}")
    try:
        answer = prompt.prompt("quit without saving? [y/N] ", completer=None)
    except EOFError:
        answer = "y"
    except Stopped:            # SIGTERM/SIGHUP end the REPL (Ctrl-C only what it interrupts)
        raise
    except KeyboardInterrupt:
        answer = ""
    if answer.strip().lower() in ("y", "yes"):
        return True
    print("not quitting ('save FILE.ccg' keeps the changes)")
    return False


def cmd_repl(args) -> int:
    session = Session.start(args.lexicon, generalize=not args.no_generalize)
    if args.script:
        from .fileio import read_text
        return run_script(session, read_text(args.script).splitlines(keepends=True), source=args.script)
    if not sys.stdin.isatty():
        return run_script(session, sys.stdin)
    return interactive(session)


def register(sub) -> None:
    p = sub.add_parser("repl", help="compose lexicon entries interactively (or run a REPL script from stdin)",
                       description="An interactive session over a lexicon: add and try CCG entries (Word := "
                                   "CATEGORY : λ-term), parse, normalize, observe a triplet file, deduce, ask why a "
                                   "fact holds, plan a goal, read an instruction, save the lexicon ('help' in the "
                                   "REPL lists the commands). With --script or standard input that is not a "
                                   "terminal, the commands are run one per line; the first error stops it (exit 2).")
    p.add_argument("--lexicon", help="start from this lexicon (default: corpora/maniac/seed.ccg)")
    p.add_argument("--script", help="run the commands of this file and exit")
    p.add_argument("--no-generalize", action="store_true",
                   help="ignore the lexicon's 'generalize' directive: a word with no entry is an error")
    p.set_defaults(func=cmd_repl)
