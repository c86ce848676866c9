import subprocess
import sys

import pytest

from reasoner import plugins
from reasoner.errors import PluginError
from reasoner.observations import Plan


def fresh():
    return plugins.Registry()


def test_builtin_and_third_party_plugins_load():
    with pytest.warns(RuntimeWarning):
        infos = {(i.kind, i.name, i.status): i for i in fresh().infos(load=True)}
    assert ("perception", "replay", "loaded") in infos
    assert ("executor", "log", "loaded") in infos
    assert ("perception", "countdown", "loaded") in infos  # the external test package


def test_broken_old_and_duplicate_plugins_are_skipped_with_reasons():
    reg = fresh()
    with pytest.warns(RuntimeWarning) as caught:
        infos = reg.infos(load=True)
    skipped = {i.name: i.reason for i in infos if i.status == "skipped"}
    assert "failed to import" in skipped["countdown_broken"] and "frobnicate" in skipped["countdown_broken"]
    assert "api_version 0" in skipped["countdown_oldapi"]
    assert "duplicate" in skipped["replay"]
    assert any("countdown_broken" in str(w.message) for w in caught)
    # the host keeps working: the duplicate rule keeps the built-in replay
    assert type(reg.get("perception", "replay")).__module__ == "perception_plugins.replay"


def test_strict_mode_turns_skips_into_errors(monkeypatch):
    monkeypatch.setenv("MIRROR_STRICT_PLUGINS", "1")
    with pytest.raises(PluginError, match="replay.*duplicate"):
        fresh().infos()  # a duplicate is known from the metadata alone
    reg = fresh()
    monkeypatch.delenv("MIRROR_STRICT_PLUGINS")
    with pytest.warns(RuntimeWarning):
        reg.infos()
    monkeypatch.setenv("MIRROR_STRICT_PLUGINS", "1")
    with pytest.raises(PluginError, match="countdown_broken.*failed to import"):
        reg.get("perception", "countdown_broken")


def test_unknown_plugin_and_skipped_reason():
    reg = fresh()
    with pytest.warns(RuntimeWarning):
        with pytest.raises(PluginError, match="available: .*replay"):
            reg.get("perception", "nope")
    with pytest.raises(PluginError, match="it was skipped: failed to import"):
        reg.get("perception", "countdown_broken")


def test_listing_reads_metadata_without_importing():
    """Listing plugins or using one imports no other plugin's module (torch, OpenCV stay out)."""
    code = ("import sys, warnings\n"
            "warnings.simplefilter('ignore')\n"
            "from reasoner import plugins\n"
            "infos = {(i.kind, i.name): i.status for i in plugins.list_plugins()}\n"
            "assert infos[('perception', 'consequences')] == 'available', infos\n"
            "assert infos[('executor', 'baxter')] == 'available', infos\n"
            "plugins.get_executor('log'); plugins.get_perception('replay')\n"
            "infos = {(i.kind, i.name): i.status for i in plugins.list_plugins()}\n"
            "assert infos[('executor', 'log')] == 'loaded' and infos[('perception', 'lab')] == 'available'\n"
            "heavy = sorted(m for m in sys.modules if m.split('.')[0] in ('torch', 'cv2', 'numpy', 'sklearn')\n"
            "               or m.startswith(('perception_plugins.consequences', 'executors.baxter', 'mirror_testplugin')))\n"
            "assert not heavy, heavy\n")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_register_checks_protocol():
    class Good:
        name, api_version = "echo", 1

        def observe(self, source, **o):
            yield from ()

    class Bad:
        name, api_version = "bad", 1

    reg = fresh()
    with pytest.warns(RuntimeWarning):
        reg.register(Good, "perception")
    assert list(reg.get("perception", "echo").observe("x")) == []
    with pytest.raises(PluginError, match="observe"):
        reg.register(Bad, "perception")


def test_log_executor_and_flaky_executor():
    reg = fresh()
    plan = Plan.parse("Grasp_PoS(LeftHand, Knife); Cut(Knife, Tofu); Ungrasp(LeftHand, Knife)")
    with pytest.warns(RuntimeWarning):
        report = reg.get("executor", "log").execute(plan, stream=False)
    assert report.success and [c.command for c in report.commands] == [str(c) for c in plan.commands]
    flaky = reg.get("executor", "flaky").execute(plan)
    assert [c.success for c in flaky.commands] == [True, False, False]
    assert "earlier command failed" in flaky.commands[2].reason


def test_import_reasoner_without_torch_or_cv2():
    code = ("import sys\n"
            "class Block:\n"
            "    def find_spec(self, name, path=None, target=None):\n"
            "        if name.split('.')[0] in ('torch', 'cv2'):\n"
            "            raise ImportError('blocked ' + name)\n"
            "sys.meta_path.insert(0, Block())\n"
            "import reasoner, reasoner.cli, reasoner.observations, reasoner.plugins, reasoner.streams\n"
            "import pkgutil, importlib\n"
            "for m in pkgutil.walk_packages(reasoner.__path__, 'reasoner.'):\n"
            "    if m.name != 'reasoner.demo': importlib.import_module(m.name)\n"
            "assert 'torch' not in sys.modules and 'cv2' not in sys.modules\n")
    subprocess.run([sys.executable, "-c", code], check=True)
