"""Where the lab and web pipelines keep their trained default models: the project's one rule
(``perception_plugins.cachedir.user_cache_dir``: ``$MIRROR_CACHE/<part>`` or
``~/.cache/mirror/<part>``), an explicit ``cache`` option first. They used ``$MIRROR_CACHE`` itself
and ``./.mirror-cache`` (issue 23, noticed in the last round)."""
from pathlib import Path

import cv2
import numpy as np
import pytest

from perception_plugins.pipelines import training, web
from perception_plugins.pipelines.lab import LabPipeline, cache_folder
from perception_plugins.pipelines.web import WebPipeline
from perception_plugins.video import write_video


class _Stop(Exception):
    """Raised by the recording stand-ins: the pipeline got as far as loading its models."""


@pytest.fixture
def clip(tmp_path):
    frames = []
    for i in range(12):
        img = np.full((72, 96, 3), 180, np.uint8)
        cv2.circle(img, (10 + 4 * i, 36), 9, (60, 120, 200), -1)
        frames.append(img)
    return str(write_video(tmp_path / "clip.avi", frames))


@pytest.fixture
def home(tmp_path, monkeypatch):
    """A home folder of its own, no MIRROR_CACHE."""
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    monkeypatch.delenv("MIRROR_CACHE", raising=False)
    return tmp_path / "home"


def test_cache_folder_follows_the_one_rule(home, monkeypatch, tmp_path):
    assert cache_folder({}, "lab") == str(home / ".cache" / "mirror" / "lab")
    monkeypatch.setenv("MIRROR_CACHE", "")                     # empty: the default, as user_cache_dir
    assert cache_folder({"cache": ""}, "web") == str(home / ".cache" / "mirror" / "web")
    monkeypatch.setenv("MIRROR_CACHE", str(tmp_path / "c"))
    assert cache_folder({}, "lab") == str(tmp_path / "c" / "lab")   # a part of it, not the folder itself
    assert cache_folder({"cache": tmp_path / "mine"}, "lab") == str(tmp_path / "mine")   # the option wins
    assert not (tmp_path / "c").exists()                       # nothing created by asking


def _record(into: list, key: str):
    def stand_in(seed, **kw):
        into.append((key, kw["cache"]))
        raise _Stop
    return stand_in


def test_the_lab_loads_its_models_from_the_user_cache(home, monkeypatch, tmp_path, clip):
    seen: list = []
    monkeypatch.setattr(training, "default_lab_models", _record(seen, "lab"))
    monkeypatch.setenv("MIRROR_CACHE", str(tmp_path / "c"))
    monkeypatch.chdir(tmp_path)
    with pytest.raises(_Stop):
        list(LabPipeline().observe(clip, consequences="off", workers="0"))
    with pytest.raises(_Stop):
        list(LabPipeline().observe(clip, consequences="off", workers="0", cache=str(tmp_path / "mine")))
    assert seen == [("lab", str(tmp_path / "c" / "lab")), ("lab", str(tmp_path / "mine"))]
    assert not Path(tmp_path / ".mirror-cache").exists()


def test_web_takes_the_labs_grasp_cnn_and_its_own_object_cnn_folder(home, monkeypatch, tmp_path, clip):
    seen: list = []

    class _Models:
        grasp = object()

    def lab_models(seed, **kw):
        seen.append(("lab", kw["cache"]))
        return _Models()

    monkeypatch.setattr(training, "default_lab_models", lab_models)
    monkeypatch.setattr(web, "default_object_model", _record(seen, "web"))
    with pytest.raises(_Stop):
        list(WebPipeline().observe(clip))
    with pytest.raises(_Stop):
        list(WebPipeline().observe(clip, cache=str(tmp_path / "mine")))
    mirror = home / ".cache" / "mirror"
    assert seen == [("lab", str(mirror / "lab")), ("web", str(mirror / "web")),
                    ("lab", str(tmp_path / "mine")), ("web", str(tmp_path / "mine"))]
