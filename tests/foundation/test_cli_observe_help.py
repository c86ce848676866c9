"""``mirror observe --help`` lists the installed perception plugins (from the metadata and their
sources, nothing imported), ``mirror observe PLUGIN --help`` shows that plugin's description and
the option keys its ``observe()`` declares, a plugin that cannot be loaded gives one line saying
why; every warning the CLI prints starts ``mirror: warning: `` once."""
from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

from reasoner import cli, cli_core
from reasoner import plugins as plugin_registry
from reasoner.observations import Triplet

ROOT = Path(__file__).resolve().parents[2]


def run(*args, site: Path | None = None, importtime: bool = False):
    env = dict(os.environ)
    if site is not None:
        env["PYTHONPATH"] = os.pathsep.join([str(site), env.get("PYTHONPATH", "")])
    cmd = [sys.executable] + (["-X", "importtime"] if importtime else []) + ["-m", "reasoner.cli", *args]
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, env=env, stdin=subprocess.DEVNULL, check=False)


def listing(stdout: str) -> dict[str, list[str]]:
    """The plugin lines of ``mirror observe --help`` by plugin name."""
    lines = stdout.split("installed perception plugins", 1)[1].splitlines()[1:]
    out: dict[str, list[str]] = {}
    for line in lines:
        if not line.startswith("  "):
            break
        name, _, text = line.strip().partition(" ")
        out.setdefault(name, []).append(text.strip())
    return out


def fake_site(tmp_path: Path) -> Path:
    """A distribution with a plugin whose source does not parse, one whose module is missing and
    a mirror.commands entry point that fails to load."""
    site = tmp_path / "site"
    (site / "fakeplug-0.1.dist-info").mkdir(parents=True)
    (site / "fakeplug-0.1.dist-info" / "METADATA").write_text("Metadata-Version: 2.1\nName: fakeplug\nVersion: 0.1\n")
    (site / "fakeplug-0.1.dist-info" / "entry_points.txt").write_text(
        "[mirror.perception]\nbadsyntax = fakeplug_bad:Plugin\nghost = fakeplug_missing.sub:Plugin\n"
        "warner = fakeplug_warn:Warner\n\n"
        "[mirror.commands]\nzap = fakeplug_missing:register\n")
    (site / "fakeplug_bad.py").write_text('"""A plugin."""\nclass Plugin:\n    def observe(self, source\n')
    (site / "fakeplug_warn.py").write_text(WARNER)
    return site


WARNER = '''
import warnings
from reasoner.observations import Triplet


class Warner:
    """Warns about its frames, then yields one triplet."""
    name = "warner"
    api_version = 1

    def observe(self, source, level="low", **options):
        warnings.warn("warner: frames are 8x8 pixels, too small", RuntimeWarning, stacklevel=2)
        warnings.warn("mirror: warning: already prefixed", UserWarning, stacklevel=2)
        yield Triplet(subject="LeftHand", action="Grasp", patient="Knife", start=0, end=0)
'''


def test_observe_help_lists_every_installed_plugin_without_importing_them():
    r = run("observe", "--help", importtime=True)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "PLUGIN" in r.stdout and "a perception plugin" in r.stdout and "what the plugin reads" in r.stdout
    found = listing(r.stdout)
    from importlib import metadata
    installed = {ep.name for ep in metadata.entry_points(group="mirror.perception")}
    assert installed <= set(found)
    assert {"replay", "lab", "consequences", "countdown", "countdown_broken"} <= set(found)
    assert found["consequences"][0].startswith("Detects DIVIDE, ASSEMBLE")   # the class docstring
    assert found["replay"][0].startswith("The replay perception plugin")    # no class docstring: the module's
    assert found["countdown_broken"][0].startswith("A plugin module that fails at import")
    assert any(t.startswith("skipped (mirror-testplugin:") and "duplicate of" in t for t in found["replay"])
    imported = {line.rsplit("|", 1)[1].strip() for line in r.stderr.splitlines() if line.startswith("import time:")}
    assert not [m for m in imported if m.startswith(("perception_plugins", "mirror_testplugin", "torch", "cv2", "numpy"))]
    assert not [line for line in r.stderr.splitlines() if not line.startswith("import time:")]


def test_plugin_help_shows_its_description_and_declared_option_keys():
    r = run("observe", "countdown", "--help")
    assert r.returncode == 0 and r.stderr == ""
    assert "usage: mirror observe" in r.stdout
    assert "perception plugin 'countdown' (mirror-testplugin:mirror_testplugin.good:Countdown, version 0.0.1):" in r.stdout
    assert "Yields n triplets LeftHand Grasp object_<i>" in r.stdout
    assert "option keys declared by observe() (give them as -o KEY=VALUE): n=3, fail_at=None" in r.stdout
    assert "installed perception plugins" not in r.stdout
    r = run("observe", "replay", "some.txt", "-o", "format=text", "--help")   # after SOURCE and options too
    assert r.returncode == 0 and "perception plugin 'replay' (mirror:perception_plugins.replay:ReplayPlugin" in r.stdout
    assert "Accepts triplet streams" in r.stdout and "format: text|jsonl|csv|visual|mixed" in r.stdout
    assert ": format=None" in r.stdout


@pytest.mark.parametrize("name, reason", [
    ("countdown_broken", "could not be loaded: failed to import: ImportError: this plugin needs the 'frobnicate'"),
    ("countdown_oldapi", "could not be loaded: api_version 0 is incompatible (this host speaks 1)")])
def test_a_plugin_that_cannot_be_loaded_does_not_break_help(name, reason):
    r = run("observe", name, "--help")
    assert r.returncode == 0 and r.stderr == "", r.stderr   # said once, on stdout, no warning besides
    assert "usage: mirror observe" in r.stdout and "Traceback" not in r.stdout
    said = [line for line in r.stdout.splitlines() if f"perception plugin {name!r}" in line]
    assert len(said) == 1 and reason in said[0]


def test_help_for_an_unknown_plugin_is_one_error_line():
    r = run("observe", "nosuch", "--help")
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.startswith("mirror: error: no perception plugin named 'nosuch'; available: ")
    assert "countdown" in r.stderr and len(r.stderr.splitlines()) == 1


def test_unreadable_plugin_sources_are_one_line_each_and_broken_commands_warn_once(tmp_path):
    site = fake_site(tmp_path)
    r = run("observe", "--help", site=site)
    assert r.returncode == 0, r.stderr
    found = listing(r.stdout)
    assert found["badsyntax"] == [f"description could not be read: {site / 'fakeplug_bad.py'}:3: syntax error: "
                                  + found["badsyntax"][0].split("syntax error: ", 1)[1]]
    assert found["ghost"] == ["description could not be read: module 'fakeplug_missing' is not installed"]
    assert "countdown" in found   # the rest still listed
    r = run("observe", "badsyntax", "--help", site=site)
    assert r.returncode == 0 and "perception plugin 'badsyntax'" in r.stdout
    assert "could not be loaded: failed to import: SyntaxError" in r.stdout
    r = run("zap", site=site)
    assert r.returncode == 2
    warned = [line for line in r.stderr.splitlines() if "zap" in line and "skipped" in line]
    assert warned and all(line.startswith("mirror: warning: plugin commands 'zap' skipped: ") for line in warned)


def test_summaries_are_one_sentence_on_one_line():
    doc = """``mirror observe x SRC``: does a thing,
    on two lines. Then more.

    Another paragraph."""
    assert cli_core._first_sentence(doc) == "mirror observe x SRC: does a thing, on two lines."
    assert cli_core._first_sentence(None) == "" and cli_core._first_sentence("No stop") == "No stop"
    assert cli_core._one_line("alpha beta gamma", 40) == "alpha beta gamma"
    cut = cli_core._one_line("alpha beta, gamma delta", 14)
    assert cut == "alpha beta…" and len(cut) <= 14


class _Quiet:
    """Yields one triplet per level."""
    name = "quiet"
    api_version = 1

    def observe(self, source, level="low", **options):
        yield Triplet(subject="LeftHand", action="Grasp", patient="Knife", start=0, end=0)


@pytest.fixture
def own_registry(monkeypatch):
    reg = plugin_registry.Registry()
    monkeypatch.setattr(plugin_registry, "registry", reg)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)   # the test package's duplicate replay
        reg.register(_Quiet, "perception")
    return reg


def test_plugin_warnings_get_the_one_prefix(tmp_path):
    r = run("observe", "warner", "x", site=fake_site(tmp_path))
    assert r.returncode == 0 and r.stdout.count("\n") == 1 and '"Knife"' in r.stdout
    lines = r.stderr.splitlines()   # the test package's duplicate replay is warned about too
    assert lines[-2:] == ["mirror: warning: warner: frames are 8x8 pixels, too small",
                          "mirror: warning: already prefixed"]
    assert all(line.startswith("mirror: warning: ") and not line[17:].startswith("mirror:") for line in lines)


def test_python_warning_format_is_put_back(own_registry, capsys):
    before = warnings.formatwarning
    assert cli.main(["observe", "quiet", "x"]) == 0
    assert '"Knife"' in capsys.readouterr().out and warnings.formatwarning is before


def test_registered_plugin_is_listed_and_helped_from_its_class(own_registry, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["observe", "--help"])
    assert exc.value.code == 0
    assert listing(capsys.readouterr().out)["quiet"] == ["Yields one triplet per level."]
    with pytest.raises(SystemExit) as exc:
        cli.main(["observe", "quiet", "--help"])
    out = capsys.readouterr().out
    assert exc.value.code == 0 and "perception plugin 'quiet' (register()):" in out
    assert "Yields one triplet per level." in out and ": level='low'" in out


def test_registry_skip_warning_is_prefixed_once():
    r = run("observe", "countdown_oldapi", "x")
    assert r.returncode == 2 and r.stdout == ""
    *warned, error = r.stderr.splitlines()
    # the plugin asked for is said once, by the error (F item 19: a warning repeated it)
    assert not any("'countdown_oldapi'" in line for line in warned), warned
    assert all(line.startswith("mirror: warning: perception plugin ") for line in warned)   # was 'mirror: perception ...'
    assert error.startswith("mirror: error: no perception plugin named 'countdown_oldapi' (it was skipped: "
                            "api_version 0 is incompatible (this host speaks 1))")


def test_warning_line():
    assert cli.warning_line("lab: too small") == "mirror: warning: lab: too small\n"
    assert cli.warning_line("mirror: warning: x") == "mirror: warning: x\n"
    assert cli.warning_line("mirror: executor plugin 'y' skipped: z\n") == \
        "mirror: warning: executor plugin 'y' skipped: z\n"
    assert cli.warning_line(RuntimeWarning("w")) == "mirror: warning: w\n"
