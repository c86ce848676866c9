"""``mirror repl``: compose and try lexicon entries interactively, then reason with them.

Type an entry ``Cut := (AP\\NP)/NP : \\y.\\x.cut(x,y) -> divided(y)`` to parse, type-check and
add it; ``help`` lists the commands. The same commands run from a pipe
(``mirror repl < script.txt``): each line is echoed as ``> line``, and the first error stops the
script with exit status 2. A line ending in ``\\`` (or with an unclosed parenthesis) continues on
the next. A failed command prints only its error (on stderr). State changes (entries added, removed, reweighted, loaded, learned) can be undone.
"""
from __future__ import annotations

import argparse
import os
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

from .errors import MirrorError, ValidationError

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_LEXICON = ROOT / "corpora" / "maniac" / "seed.ccg"
HISTORY = Path(os.environ.get("MIRROR_HISTORY", Path.home() / ".mirror_history"))

HELP = """\
Entries     Word := Category : semantics [@ weight]   add an entry (type-checked)
parse W...  the best parses of the tokens with their derivation
normalize T β-normal form of a λ-term          type T     its type (and the constants')
unify A ; B higher-order pattern unification (free variables of A are the unknowns)
lexicon [P] entries whose word matches the regex P
remove W [N]  remove W's entries (or its N-th)  weight W N X  set the N-th entry's weight
learn FILE  learn from a training JSONL, starting from the current lexicon
observe FILE  read a triplet stream; deduce  its final state with hidden facts
why FACT    the reason of a fact in the final state   holds F   bindings that make F true
plan GOAL [with o1,o2,...]   a shortest plan for the goal formula
save [FILE]  load FILE  undo  help  quit"""

COMMANDS = ["parse", "normalize", "type", "unify", "lexicon", "remove", "weight", "learn", "observe",
            "deduce", "why", "holds", "plan", "save", "load", "undo", "help", "quit", "exit"]
_ENTRY = re.compile(r"^\s*\S.*?:=")


@dataclass
class Session:
    """The REPL's state: the lexicon (with an undo stack), the last episode and its world."""
    lexicon: object = None
    path: Path | None = None
    undo_stack: list = field(default_factory=list)
    triplets: list = field(default_factory=list)
    world: object = None
    generalize: bool = True   # False: ignore the lexicon's 'generalize' directive

    @classmethod
    def start(cls, lexicon_path: str | None = None, generalize: bool = True) -> "Session":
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
        handler = getattr(self, f"cmd_{word}", None)
        if handler is None:
            import difflib
            near = difflib.get_close_matches(word, COMMANDS, n=3)
            hint = f" (did you mean {', '.join(near)}?)" if near else ""
            raise ValidationError(f"unknown command {word!r}{hint}; an entry needs ':=' — type 'help'")
        return handler(rest.strip())

    def _change(self, lexicon) -> None:
        self.undo_stack.append(self.lexicon)
        self.lexicon = lexicon

    # ------------------------------------------------------------------ lexicon
    def add_entry(self, text: str) -> str:
        from .ccg import Lexicon
        one = Lexicon.from_text(text, source="<repl>", notation="ccg")
        if not one.entries:
            raise ValidationError("no entry found in the line")
        from dataclasses import replace
        # re-check each entry against this lexicon's atom types (NP : e, AP : t, ...)
        new = self.lexicon.with_entries(*(replace(e, semantic_type=None) for e in one.entries))
        self._change(new)
        return "\n".join(f"added {e}" for e in one.entries)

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
        self._change(self.lexicon.without_entries(lambda e: id(e) in ids))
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
        if value != value or value in (float("inf"), float("-inf")):
            raise ValidationError(f"weight must be finite, got {parts[2]!r}")
        self._change(self.lexicon.with_weights({entry: value}))
        return f"weight of {entry.word} #{parts[1]} = {value}"

    def cmd_undo(self, rest: str) -> str:
        if not self.undo_stack:
            return "nothing to undo"
        self.lexicon = self.undo_stack.pop()
        return f"undone ({len(self.lexicon.entries)} entries)"

    def cmd_save(self, rest: str) -> str:
        path = Path(rest) if rest else self.path
        if path is None:
            raise ValidationError("usage: save FILE (no file loaded yet)")
        self.lexicon.save(path)
        self.path = path
        return f"saved {len(self.lexicon.entries)} entries to {path}"

    def cmd_load(self, rest: str) -> str:
        from .ccg import Lexicon
        if not rest:
            raise ValidationError("usage: load FILE")
        lexicon = Lexicon.load(rest)
        self._change(lexicon)
        self.path = Path(rest)
        return f"loaded {len(lexicon.entries)} entries from {rest}"

    def cmd_learn(self, rest: str) -> str:
        from . import ccg
        if not hasattr(ccg, "learn"):
            raise MirrorError("the lexicon learner is not built yet")
        from .ccg.training import read_examples
        examples = read_examples(rest)
        learned = ccg.learn(examples, self.lexicon)
        self._change(learned)
        return f"learned from {len(examples)} examples: {len(learned.entries)} entries"

    # ------------------------------------------------------------------ logic
    def cmd_normalize(self, rest: str) -> str:
        from .logic import normalize, parse
        return str(normalize(parse(rest, source="<repl>")))

    def cmd_type(self, rest: str) -> str:
        from .logic import infer_types, parse
        result = infer_types(parse(rest, source="<repl>"))
        consts = ", ".join(f"{k}: {v}" for k, v in sorted(result.constants.items()))
        return f"{result.type}" + (f"   where {consts}" if consts else "")

    def cmd_unify(self, rest: str) -> str:
        from .logic import parse, unify_pattern
        if ";" not in rest:
            raise ValidationError("usage: unify PATTERN ; TERM")
        a, b = (s.strip() for s in rest.split(";", 1))
        solution = unify_pattern(parse(a, source="<repl>"), parse(b, source="<repl>"), ground_args="abstract")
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
        return "\n".join(out)

    # ------------------------------------------------------------------ reasoning
    def cmd_observe(self, rest: str) -> str:
        from .streams import read_triplets
        if not rest:
            raise ValidationError("usage: observe FILE")
        triplets = read_triplets(rest)
        from .axioms import Domain, World
        world = World.from_triplets(triplets, self.parsing_lexicon, domain=Domain.from_lexicon(self.lexicon))
        self.triplets, self.world = triplets, world
        return f"observed {len(triplets)} triplets, {world.steps} actions with meanings"

    def _need_world(self):
        if self.world is None:
            raise ValidationError("observe a sequence first (observe FILE)")
        return self.world

    def cmd_deduce(self, rest: str) -> str:
        state = self._need_world().final
        lines = [f"  {f}" for f in state.facts]
        return f"final state after {state.time} actions:\n" + ("\n".join(lines) or "  (nothing holds)")

    def cmd_why(self, rest: str) -> str:
        from .logic import parse
        state = self._need_world().final
        wanted = str(parse(rest, source="<repl>"))
        for f in state.facts:
            if f.fact.replace(" ", "") == wanted.replace(" ", ""):
                return str(f)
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
        result = plan(Domain.from_lexicon(self.lexicon), goal.strip(), init=init, objects=objects, time_limit=30)
        return "\n".join(f"{i + 1}. {c}" for i, c in enumerate(result.plan.commands)) or "(the goal already holds)"

    def cmd_help(self, rest: str) -> str:
        return HELP

    def cmd_quit(self, rest: str) -> str:
        raise EOFError

    cmd_exit = cmd_quit


# ---------------------------------------------------------------------- front ends

def _incomplete(text: str) -> bool:
    return text.endswith("\\") or text.count("(") > text.count(")")


def _logical_lines(lines):
    """Join continuation lines (trailing backslash or unclosed parenthesis)."""
    buf = ""
    for raw in lines:
        line = raw.rstrip("\n")
        if buf:
            buf = (buf[:-1] if buf.endswith("\\") else buf).rstrip() + " " + line.strip()
        else:
            buf = line
        if _incomplete(buf):
            continue
        yield buf
        buf = ""
    if buf:
        yield buf


def run_script(session: Session, lines, out=None) -> int:
    """Run commands non-interactively; stop at the first error (exit status 2)."""
    out = sys.stdout if out is None else out  # looked up per call: sys.stdout may be replaced
    for n, line in enumerate(_logical_lines(lines), 1):
        if not line.strip() or line.strip().startswith("#"):
            continue
        try:
            result = session.run(line)
        except EOFError:
            return 0
        except MirrorError as exc:  # a failed command prints nothing on stdout, only the error
            print(f"mirror repl: error in command {n}: {exc}", file=sys.stderr)
            return 2
        print(f"> {line}", file=out)
        if result:
            print(result, file=out)
    return 0


def _completer(session: Session):
    from prompt_toolkit.completion import Completer, Completion

    class _C(Completer):
        def get_completions(self, document, complete_event):
            word = document.get_word_before_cursor(WORD=True)
            before = document.text_before_cursor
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
    print("mirror lexicon REPL — 'help' for commands, Ctrl-D to quit")
    while True:
        try:
            text = prompt.prompt("mirror> ")
            while _incomplete(text):
                more = prompt.prompt("   ...> ")
                text = (text[:-1] if text.endswith("\\") else text) + " " + more
        except (EOFError, KeyboardInterrupt):
            print()
            return 0
        try:
            result = session.run(text)
        except EOFError:
            return 0
        except MirrorError as exc:
            print(f"error: {exc}")
            continue
        if result:
            print(result)


def cmd_repl(args) -> int:
    session = Session.start(args.lexicon, generalize=not args.no_generalize)
    if args.script:
        from .fileio import read_text
        return run_script(session, read_text(args.script).splitlines(keepends=True))
    if not sys.stdin.isatty():
        return run_script(session, sys.stdin)
    return interactive(session)


def register(sub) -> None:
    p = sub.add_parser("repl", help="compose lexicon entries interactively (or run a REPL script from stdin)")
    p.add_argument("--lexicon", help="start from this lexicon (default: corpora/maniac/seed.ccg)")
    p.add_argument("--script", help="run the commands of this file and exit")
    p.add_argument("--no-generalize", action="store_true",
                   help="ignore the lexicon's 'generalize' directive: a word with no entry is an error")
    p.set_defaults(func=cmd_repl)
