"""Every example in the README runs: the Python blocks in order in one namespace, and every
``$ mirror ...`` line of the console blocks exits 0."""
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text(encoding="utf-8")
PYTHON = re.findall(r"```python\n(.*?)```", README, re.S)
CONSOLE = [line[2:] for block in re.findall(r"```console\n(.*?)```", README, re.S)
           for line in block.splitlines() if line.startswith("$ ")]
FAST = [c for c in CONSOLE if not re.search(r"mirror (learn|evaluate|synth|observe lab|execute baxter)", c)]
SLOW = [c for c in CONSOLE if c not in FAST]


def test_readme_has_examples():
    assert len(PYTHON) >= 3 and len(CONSOLE) >= 8


def test_python_examples_run(tmp_path, capsys):
    namespace = {}
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        for block in PYTHON:
            exec(compile(block, "README.md", "exec"), namespace)
    finally:
        os.chdir(cwd)
    out = capsys.readouterr().out
    assert "divided(meat) because A3" in out
    assert "Cut(knife, tomato)" in out
    assert "LeftHand Grasp Knife" in out
    assert "dirty(plate)  [hidden: juice from" in out


def _run(command):
    argv = shlex.split(command)
    assert argv[0] == "mirror"
    r = subprocess.run([sys.executable, "-m", "reasoner.cli", *argv[1:]], cwd=ROOT, capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, f"{command}\n{r.stderr}"
    assert r.stdout.strip(), command


@pytest.mark.parametrize("command", FAST)
def test_console_examples_run(command):
    _run(command)


@pytest.mark.slow
@pytest.mark.parametrize("command", SLOW)
def test_slow_console_examples_run(command):
    _run(command)


def test_readme_lexicon_example_loads_and_parses():
    from reasoner.ccg import Lexicon, parse
    block = README[README.index("# corpora/maniac/seed.ccg, abridged"):]
    block = block[:block.index("```")]
    lexicon = Lexicon.from_text(block)
    assert str(parse(lexicon, "knife cut object_7")[0].semantics) == "cut(knife,object_7) -> divided(object_7)"


def test_schemas_in_docs_are_current():
    import json
    from reasoner.observations import json_schemas
    for name, schema in json_schemas().items():
        path = ROOT / "docs" / "schemas" / f"{name}.json"
        assert json.loads(path.read_text()) == json.loads(json.dumps(schema)), f"regenerate {path}"
