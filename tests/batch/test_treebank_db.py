"""The tree bank at scale: SQLite by default, PostgreSQL (a throwaway server) through the same
interface; the three kinds of question; the CLI."""
import os
import shutil
import socket
import subprocess
from pathlib import Path

import pytest

from reasoner.batch import TreeBankDB
from reasoner.errors import ParseError, ValidationError


def _episode(key, triplets, final, hidden=()):
    obs = [{"type": "triplet", "subject": s, "action": a, "patient": o, "start": i, "end": i}
           for i, (s, a, o) in enumerate(triplets)]
    return {"mirror_batch": 1, "key": key, "plugin": "replay", "options": {}, "observations": obs,
            "episode": {"trees": [f"T{i}" for i in range(len(triplets))],
                        "semantics": [None] * len(triplets), "final": list(final),
                        "hidden": [{"fact": h, "because": [], "axiom": "A1"} for h in hidden]}}


EPISODES = [
    _episode("e1", [("LeftHand", "Grasp", "Knife"), ("Knife", "Cut", "Cucumber"), ("LeftHand", "Ungrasp", "Knife")],
             ["divided(cucumber)", "cut(knife,cucumber)"], hidden=["divided(cucumber)"]),
    _episode("e2", [("LeftHand", "Grasp", "Knife"), ("Knife", "Cut", "Bread")], ["divided(bread)", "cut(knife,bread)"]),
    _episode("e3", [("RightHand", "Grasp", "Knife"), ("RightHand", "Ungrasp", "Knife"), ("LeftHand", "Grasp", "Cup")],
             ["on(cup,table)"]),
]


def _check_queries(db):
    assert db.add_many([(e, f"{e['key']}.txt") for e in EPISODES]) == [1, 2, 3] or db.postgres
    assert db.add_result(EPISODES[0]) is None  # stored once
    assert db.count() == 3 and db.count("triplets") == 8
    a = db.query("exists x. divided(x)")
    assert [r[:1] + r[2:] for r in a.rows] == [("e1", "cucumber"), ("e2", "bread")]
    assert [r[0] for r in db.query("cut(knife, y) & divided(y)").rows] == ["e1", "e2"]
    assert db.query("divided(cup)").rows == ()
    assert [r[0] for r in db.query("which episodes contain Cut").rows] == ["e1", "e2"]
    f = db.query("what action usually follows Grasp of a knife?")
    assert f.rows[0][:2] == ("Cut", 2) and f.rows[1][:2] == ("Ungrasp", 1)
    assert [r[:2] for r in db.query("what object usually follows Grasp").rows] == [("Bread", 1), ("Cucumber", 1), ("Knife", 1)]
    with pytest.raises(ParseError):
        db.query("which episodes")
    with pytest.raises(ValidationError, match="negated"):
        db.query("-divided(x)")


def test_sqlite_treebank(tmp_path):
    with TreeBankDB(tmp_path / "tb.sqlite") as db:
        _check_queries(db)
    with TreeBankDB(tmp_path / "tb.sqlite") as db:  # persisted
        assert db.count() == 3


def test_cli_query(tmp_path):
    from reasoner.cli import main
    with TreeBankDB(tmp_path / "tb.sqlite") as db:
        db.add_many([(e, None) for e in EPISODES])
    assert main(["query", "treebank", "which episodes contain Cut", "--db", str(tmp_path / "tb.sqlite")]) == 0
    assert main(["query", "treebank", "which episodes contain Fly", "--db", str(tmp_path / "tb.sqlite")]) == 1


def _pg_bin():
    for d in [os.path.dirname(shutil.which("initdb") or "")] + sorted(map(str, Path("/usr/lib/postgresql").glob("*/bin"))):
        if d and Path(d, "initdb").exists() and Path(d, "pg_ctl").exists():
            return Path(d)
    return None


@pytest.fixture(scope="module")
def postgres(tmp_path_factory):
    pytest.importorskip("psycopg", reason="psycopg is not installed (pip install 'mirror[distributed]')")
    bindir = _pg_bin()
    if bindir is None:
        pytest.skip("PostgreSQL server binaries (initdb, pg_ctl) not found: install Debian's postgresql")
    import tempfile
    top = Path(tempfile.mkdtemp(prefix="mirror-pg-"))  # outside pytest's root-only temp dir
    top.chmod(0o777)
    data = top / "data"
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    prefix = []
    if os.geteuid() == 0:  # initdb refuses root: run the server as the postgres (or nobody) user
        user = "postgres" if subprocess.run(["id", "postgres"], capture_output=True).returncode == 0 else "nobody"
        prefix = ["runuser", "-u", user, "--"]
    env = dict(os.environ, LC_ALL="C")
    r = subprocess.run(prefix + [str(bindir / "initdb"), "-D", str(data), "-A", "trust", "-U", "mirror", "-E", "UTF8", "--locale=C"],
                       capture_output=True, text=True, env=env)
    if r.returncode:
        pytest.skip(f"initdb failed: {r.stderr.strip()[:200]}")
    r = subprocess.run(prefix + [str(bindir / "pg_ctl"), "-D", str(data), "-l", str(data / "log"), "-w",
                                 "-o", f"-k {data} -h 127.0.0.1 -p {port}", "start"],
                       capture_output=True, text=True, env=env)
    if r.returncode:
        pytest.skip(f"pg_ctl start failed: {r.stderr.strip()[:200]}")
    yield f"postgresql://mirror@127.0.0.1:{port}/postgres"
    subprocess.run(prefix + [str(bindir / "pg_ctl"), "-D", str(data), "-m", "immediate", "stop"],
                   capture_output=True, env=env)
    shutil.rmtree(top, ignore_errors=True)


@pytest.mark.slow
def test_postgres_treebank(postgres):
    with TreeBankDB(postgres) as db:
        assert db.postgres
        _check_queries(db)
