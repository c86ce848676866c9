"""The tree bank at scale: batch results in SQLite (default) or PostgreSQL (a DSN), one interface.

Tables: ``episodes`` (key, source, plugin), ``triplets`` (episode, idx, subject, action, object,
start, end, grasp), ``trees`` (episode, idx, forest text), ``semantics`` (episode, idx, term),
``facts`` (the final state: episode, pred, a1..a3, kind observed/hidden), ``consequences``
(episode, idx, kind, objects, start, end, score); indexed by action, object, predicate and
episode position. Queries (:func:`TreeBankDB.query`):

* a logic formula, e.g. ``exists x. divided(x)`` or ``cut(knife, y) & divided(y)``: a positive
  conjunction of atoms under optional leading ∃; the episodes whose final state satisfies it, with
  the bindings of the variables (a self-join over ``facts`` per group of ``JOIN_WIDTH`` atoms,
  the groups joined as sub-queries: no bound from SQLite's 64-table join limit);
* ``which episodes contain ACTION``: episodes with a triplet of that action;
* ``what action|object usually follows ACTION [of a OBJECT]``: the actions (or objects) of the
  next triplet after each such triplet, counted, most frequent first.

Names compare case-insensitively (perception writes ``Knife``, semantics ``knife``).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from lark import Lark
from lark.exceptions import UnexpectedInput

from ..errors import MirrorError, ParseError, ResourceLimitError, ValidationError
from ..fileio import regular_file

__all__ = ["TreeBankDB", "QueryAnswer", "open_treebank", "is_dsn", "BUSY_TIMEOUT", "MAX_CONJUNCTS"]

#: Seconds a SQLite writer waits for another writer's lock before a clear error (docs/limits.md).
BUSY_TIMEOUT = 10.0
#: Most conjuncts in a tree-bank formula query (docs/limits.md).
MAX_CONJUNCTS = 1000
#: Atoms per self-join (SQLite joins at most 64 tables).
JOIN_WIDTH = 32

SCHEMA = [
    "CREATE TABLE IF NOT EXISTS episodes (id {pk}, key TEXT UNIQUE NOT NULL, source TEXT, plugin TEXT)",
    "CREATE TABLE IF NOT EXISTS triplets (episode INTEGER NOT NULL, idx INTEGER NOT NULL, subject TEXT, "
    "action TEXT, object TEXT, t_start INTEGER, t_end INTEGER, grasp TEXT, PRIMARY KEY (episode, idx))",
    "CREATE TABLE IF NOT EXISTS trees (episode INTEGER NOT NULL, idx INTEGER NOT NULL, forest TEXT, PRIMARY KEY (episode, idx))",
    "CREATE TABLE IF NOT EXISTS semantics (episode INTEGER NOT NULL, idx INTEGER NOT NULL, term TEXT, PRIMARY KEY (episode, idx))",
    "CREATE TABLE IF NOT EXISTS facts (episode INTEGER NOT NULL, pred TEXT NOT NULL, arity INTEGER NOT NULL, "
    "a1 TEXT, a2 TEXT, a3 TEXT, kind TEXT, fact TEXT)",
    "CREATE TABLE IF NOT EXISTS consequences (episode INTEGER NOT NULL, idx INTEGER NOT NULL, kind TEXT, "
    "objects TEXT, t_start INTEGER, t_end INTEGER, score REAL)",
    "CREATE INDEX IF NOT EXISTS triplets_action ON triplets ((LOWER(action)), (LOWER(object)))",
    "CREATE INDEX IF NOT EXISTS facts_pred ON facts (pred, a1, a2)",
    "CREATE INDEX IF NOT EXISTS facts_episode ON facts (episode)",
    "CREATE INDEX IF NOT EXISTS consequences_kind ON consequences (kind)",
]


def is_dsn(target: str) -> bool:
    t = str(target)
    return t.startswith(("postgresql://", "postgres://")) or ("=" in t and not Path(t).suffix)


@dataclass(frozen=True)
class QueryAnswer:
    question: str
    kind: str                 # formula | contains | follows
    columns: tuple[str, ...]
    rows: tuple[tuple, ...]

    def to_json(self) -> dict:
        return {"question": self.question, "kind": self.kind, "columns": list(self.columns),
                "rows": [list(r) for r in self.rows]}

    def __str__(self) -> str:
        lines = ["\t".join(self.columns)] + ["\t".join(str(v) for v in r) for r in self.rows]
        return "\n".join(lines)


class TreeBankDB:
    """A tree bank in SQLite (a path) or PostgreSQL (a DSN); use as a context manager.

    ``create``: a missing SQLite file is created with the schema (when False, as for queries, a
    missing file is an error and the file is opened read-only). ``timeout``: seconds a writer
    waits for another writer's lock (``BUSY_TIMEOUT``) before a clear error."""

    def __init__(self, target, create: bool = True, timeout: float | None = None):
        self.target = str(target)
        self.postgres = is_dsn(self.target)
        self.timeout = float(BUSY_TIMEOUT if timeout is None else timeout)
        if self.postgres:
            try:
                import psycopg
            except ImportError:
                raise MirrorError("a PostgreSQL tree bank needs psycopg: pip install 'mirror[distributed]'") from None
            try:
                self.conn = psycopg.connect(self.target)
            except psycopg.Error as exc:
                raise MirrorError(f"cannot connect to PostgreSQL {self.target!r}: {exc}") from None
            self.ph, pk = "%s", "SERIAL PRIMARY KEY"
            self._db_error = psycopg.Error
        else:
            import sqlite3
            path = Path(self.target)
            if path.exists() or not create:
                regular_file(path)   # missing, a directory, a device: a clear error, nothing created
            try:
                if create:
                    self.conn = sqlite3.connect(self.target, timeout=self.timeout)
                else:
                    self.conn = sqlite3.connect(f"{path.resolve().as_uri()}?mode=ro", uri=True, timeout=self.timeout)
            except sqlite3.Error as exc:
                raise MirrorError(f"cannot open tree bank {self.target!r}: {exc}") from None
            self.ph, pk = "?", "INTEGER PRIMARY KEY"
            self._db_error = sqlite3.Error
        cur = self.conn.cursor()
        try:
            if create:
                for stmt in SCHEMA:
                    cur.execute(stmt.format(pk=pk))
                self.conn.commit()
            else:
                cur.execute("SELECT COUNT(*) FROM episodes JOIN facts ON 0")   # a tree bank at all?
        except self._db_error as exc:   # e.g. a file that is not a database, or not a tree bank
            self.conn.close()
            raise MirrorError(f"cannot open tree bank {self.target!r}: {self._explain(exc)}") from None

    def _explain(self, exc) -> str:
        text = str(exc).strip() or type(exc).__name__
        if "locked" in text or "busy" in text:
            return f"{text} (another writer held it for more than {self.timeout:g} s; try again later)"
        if "readonly" in text or "read-only" in text:
            return f"{text} (the file or its folder is read-only)"
        return text

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self) -> None:
        self.conn.close()

    def _sql(self, text: str) -> str:
        return text.replace("?", self.ph)

    # ------------------------------------------------------------------ writing
    def add_result(self, result: dict, source: str | None = None, commit: bool = True) -> int | None:
        """Store one batch result (see :func:`reasoner.batch.observe_clip`); an episode already
        stored (same key) is left as it is. Returns the episode id, None when already there."""
        return self.add_many([(result, source)], commit)[0] if result else None

    def add_many(self, items, commit: bool = True) -> list:
        """Store ``(result, source)`` pairs in one transaction (all or none); episode ids, None for
        those already stored. A locked (past ``timeout``) or read-only database is a ``MirrorError``."""
        try:
            ids = self._add_many(items)
            if commit:
                self.conn.commit()
        except self._db_error as exc:
            self.conn.rollback()
            raise MirrorError(f"cannot write tree bank {self.target!r}: {self._explain(exc)}") from None
        except (AttributeError, KeyError, TypeError, ValueError) as exc:   # a hand-edited result file
            self.conn.rollback()
            raise ValidationError(f"malformed batch result, nothing stored: {type(exc).__name__}: {exc}") from None
        return ids

    def _add_many(self, items) -> list:
        cur = self.conn.cursor()
        ids = []
        for result, source in items:
            key = result["key"]
            cur.execute(self._sql("SELECT id FROM episodes WHERE key = ?"), (key,))
            if cur.fetchone() is not None:
                ids.append(None)
                continue
            cur.execute(self._sql("INSERT INTO episodes (key, source, plugin) VALUES (?, ?, ?)"
                                  + (" RETURNING id" if self.postgres else "")),
                        (key, source, result.get("plugin")))
            eid = cur.fetchone()[0] if self.postgres else cur.lastrowid
            ids.append(eid)
            obs = result.get("observations", [])
            trip = [o for o in obs if o.get("type") == "triplet"]
            cons = [o for o in obs if o.get("type") == "consequence"]
            cur.executemany(self._sql("INSERT INTO triplets VALUES (?, ?, ?, ?, ?, ?, ?, ?)"),
                            [(eid, i, t.get("subject"), t.get("action"), t.get("patient"), t.get("start"),
                              t.get("end"), _grasp(t)) for i, t in enumerate(trip)])
            cur.executemany(self._sql("INSERT INTO consequences VALUES (?, ?, ?, ?, ?, ?, ?)"),
                            [(eid, i, c.get("kind"), ",".join(c.get("objects", ())), c.get("start"),
                              c.get("end"), c.get("score")) for i, c in enumerate(cons)])
            ep = result.get("episode")
            if ep:
                cur.executemany(self._sql("INSERT INTO trees VALUES (?, ?, ?)"),
                                [(eid, i, f) for i, f in enumerate(ep.get("trees", []))])
                cur.executemany(self._sql("INSERT INTO semantics VALUES (?, ?, ?)"),
                                [(eid, i, s) for i, s in enumerate(ep.get("semantics", [])) if s is not None])
                hidden = {h["fact"] for h in ep.get("hidden", [])}
                rows = []
                for fact in ep.get("final", []):
                    pred, args = _split_fact(fact)
                    if pred is None or len(args) > 3:
                        continue
                    args = [a.lower() for a in args] + [None] * (3 - len(args))
                    rows.append((eid, pred, len([a for a in args if a is not None]), *args,
                                 "hidden" if fact in hidden else "observed", fact))
                cur.executemany(self._sql("INSERT INTO facts VALUES (?, ?, ?, ?, ?, ?, ?, ?)"), rows)
        return ids

    def add_directory(self, out, index: dict | None = None) -> int:
        """Store every result of a batch output directory (its ``index.json``, or ``index`` when
        already read by :func:`reasoner.batch.observe.read_index`); the count added."""
        from .observe import read_index, read_result
        out = Path(out)
        index = read_index(out) if index is None else index
        items = []
        for clip in index["clips"]:
            if clip["result"]:
                r = read_result(out / clip["result"])
                if r is not None:
                    items.append((r, clip["sources"][0]))
        return sum(i is not None for i in self.add_many(items))

    def count(self, table: str = "episodes") -> int:
        if table not in ("episodes", "triplets", "trees", "semantics", "facts", "consequences"):
            raise ValidationError(f"no table {table!r}")
        cur = self.conn.cursor()
        cur.execute(f"SELECT COUNT(*) FROM {table}")
        return cur.fetchone()[0]

    # ------------------------------------------------------------------ querying
    def query(self, question: str, limit: int | None = 100) -> QueryAnswer:
        """Answer a question (see the module docstring)."""
        text = question.strip()
        if not text:
            raise ValidationError("empty query")
        if text.split()[0].lower() in ("which", "what"):
            try:
                tree = _grammar().parse(text)
            except UnexpectedInput as exc:
                raise ParseError(f"not a tree-bank question: {text!r}", source="<query>", line=1,
                                 column=exc.column, text=text) from None
            names = [str(t) for t in tree.scan_values(lambda v: v.type == "NAME")]
            if tree.data == "contains":
                return self._contains(text, names[0], limit)
            kind = next(str(t) for t in tree.scan_values(lambda v: v.type == "KIND")).lower()
            return self._follows(text, kind, names[0], names[1] if len(names) > 1 else None, limit)
        return self._formula(text, limit)

    def _run(self, sql: str, params) -> list:
        cur = self.conn.cursor()
        try:
            cur.execute(self._sql(sql), tuple(params))
            return [tuple(r) for r in cur.fetchall()]
        except self._db_error as exc:
            raise MirrorError(f"cannot query tree bank {self.target!r}: {self._explain(exc)}") from None

    def _limit(self, limit):
        return f" LIMIT {int(limit)}" if limit else ""

    def _contains(self, text, action, limit):
        rows = self._run("SELECT e.key, e.source, COUNT(*) FROM episodes e JOIN triplets t ON t.episode = e.id "
                         "WHERE LOWER(t.action) = ? GROUP BY e.id, e.key, e.source ORDER BY e.id" + self._limit(limit),
                         [action.lower()])
        return QueryAnswer(text, "contains", ("episode", "source", "occurrences"), tuple(rows))

    def _follows(self, text, kind, action, obj, limit):
        column = "action" if kind == "action" else "object"
        where, params = "LOWER(a.action) = ?", [action.lower()]
        if obj is not None:
            where += " AND LOWER(a.object) = ?"
            params.append(obj.lower())
        rows = self._run(f"SELECT b.{column}, COUNT(*) AS n FROM triplets a JOIN triplets b "
                         f"ON b.episode = a.episode AND b.idx = a.idx + 1 WHERE {where} "
                         f"GROUP BY b.{column} ORDER BY n DESC, b.{column}" + self._limit(limit), params)
        total = sum(n for _, n in rows)
        return QueryAnswer(text, "follows", (column, "count", "share"),
                           tuple((v, n, round(n / total, 4)) for v, n in rows))

    def _formula(self, text, limit):
        from .. import logic
        from ..logic.terms import App, Const, Exists, Var
        from ..logic.walk import literals
        term = logic.parse(text, source="<query>")
        while isinstance(term, Exists):
            term = term.body
        atoms = []
        for positive, atom in literals(term):
            if not positive:
                raise ValidationError(f"tree-bank formulas are positive conjunctions; {atom} is negated")
            args = []
            while isinstance(atom, App):
                args.insert(0, atom.arg)
                atom = atom.fn
            if not isinstance(atom, Const) or len(args) > 3 or not all(isinstance(a, (Var, Const)) for a in args):
                raise ValidationError(f"not an atom over names and variables (at most 3): {text!r}")
            atoms.append((atom.name, args))
        if not atoms:
            raise ValidationError(f"a tree-bank formula needs at least one atom: {text!r}")
        if len(atoms) > MAX_CONJUNCTS:
            raise ResourceLimitError(f"tree-bank formula of {len(atoms)} conjuncts, more than the limit of "
                                     f"{MAX_CONJUNCTS} (docs/limits.md)")
        self._warn_unknown_predicates(atoms)
        names = sorted({a.name for _, args in atoms for a in args if isinstance(a, Var)})
        column = {v: f"v{i}" for i, v in enumerate(names)}   # SQL-safe column names
        # SQLite joins at most 64 tables: a group of JOIN_WIDTH atoms is one self-join over facts
        # (a DISTINCT sub-query: episode and its variables), groups are joined JOIN_WIDTH at a time.
        parts = [_atoms_sql(atoms[i:i + JOIN_WIDTH], column) for i in range(0, len(atoms), JOIN_WIDTH)]
        while len(parts) > 1:
            parts = [_join_sql(parts[i:i + JOIN_WIDTH], column) for i in range(0, len(parts), JOIN_WIDTH)]
        inner, params, _ = parts[0]
        cols = [f"r.{column[v]}" for v in names]
        sql = (f"SELECT DISTINCT {', '.join(['e.key', 'e.source'] + cols)} FROM episodes e JOIN ({inner}) r "
               f"ON e.id = r.episode ORDER BY {', '.join(['e.key'] + cols)}" + self._limit(limit))
        rows = self._run(sql, params)
        return QueryAnswer(text, "formula", ("episode", "source", *names), tuple(rows))


    def _warn_unknown_predicates(self, atoms) -> None:
        """A warning for each predicate (or arity) no fact of the store has: a typo answers
        nothing ('divded': did you mean divided?; the known ones listed)."""
        import difflib
        import warnings
        stored: dict[str, set[int]] = {}
        for pred, arity in self._run("SELECT DISTINCT pred, arity FROM facts", []):
            stored.setdefault(pred, set()).add(int(arity))
        if not stored:
            return
        for pred, args in atoms:
            if pred not in stored:
                near = difflib.get_close_matches(pred, sorted(stored), n=1)
                hint = f"; did you mean {near[0]}?" if near else ""
                warnings.warn(f"no fact of the tree bank has the predicate {pred!r}{hint} (known: "
                              f"{', '.join(sorted(stored))})", stacklevel=4)
            elif len(args) not in stored[pred]:
                arities = " or ".join(str(k) for k in sorted(stored[pred]))
                warnings.warn(f"{pred} takes {arities} argument{'s' if arities != '1' else ''} in the tree "
                              f"bank's facts, not {len(args)}", stacklevel=4)


def _atoms_sql(atoms, column: dict) -> tuple[str, list, list]:
    """One self-join over ``facts`` for ``atoms``: SQL selecting ``episode`` and a column per
    variable (named by ``column``), its parameters and its variables."""
    from ..logic.terms import Const
    tables, where, params, seen = [], [], [], {}
    for n, (pred, args) in enumerate(atoms):
        alias = f"f{n}"
        tables.append(f"facts {alias}")
        where += [f"{alias}.pred = ?", f"{alias}.arity = ?"]
        params += [pred, len(args)]
        if n:
            where.append(f"{alias}.episode = f0.episode")
        for i, a in enumerate(args, 1):
            col = f"{alias}.a{i}"
            if isinstance(a, Const):
                where.append(f"{col} = ?")
                params.append(a.name.lower())
            elif a.name in seen:
                where.append(f"{col} = {seen[a.name]}")
            else:
                seen[a.name] = col
    select = ", ".join(["f0.episode AS episode"] + [f"{c} AS {column[v]}" for v, c in seen.items()])
    return f"SELECT DISTINCT {select} FROM {', '.join(tables)} WHERE {' AND '.join(where)}", params, list(seen)


def _join_sql(parts, column: dict) -> tuple[str, list, list]:
    """Join sub-queries from :func:`_atoms_sql` (or from this) on episode and shared variables."""
    tables, where, params, seen = [], [], [], {}
    for n, (sql, p, variables) in enumerate(parts):
        alias = f"r{n}"
        tables.append(f"({sql}) {alias}")
        params += p
        if n:
            where.append(f"{alias}.episode = r0.episode")
        for v in variables:
            col = f"{alias}.{column[v]}"
            if v in seen:
                where.append(f"{col} = {seen[v]}")
            else:
                seen[v] = col
    select = ", ".join(["r0.episode AS episode"] + [f"{c} AS {column[v]}" for v, c in seen.items()])
    sql = f"SELECT DISTINCT {select} FROM {', '.join(tables)}" + (f" WHERE {' AND '.join(where)}" if where else "")
    return sql, params, list(seen)


def _grasp(t: dict):
    g = (t.get("beliefs") or {}).get("grasp")
    return max(g, key=g.get) if isinstance(g, dict) and g else None


def _split_fact(fact: str):
    fact = fact.strip()
    if "(" not in fact:
        return (fact, []) if fact.isidentifier() else (None, [])
    pred, _, rest = fact.partition("(")
    return pred.strip(), [a.strip() for a in rest.rstrip(")").split(",") if a.strip()]


@lru_cache(maxsize=1)
def _grammar() -> Lark:
    return Lark((Path(__file__).parent / "query.lark").read_text(encoding="utf-8"), parser="lalr")


def open_treebank(target, create: bool = True, timeout: float | None = None) -> TreeBankDB:
    return TreeBankDB(target, create=create, timeout=timeout)
