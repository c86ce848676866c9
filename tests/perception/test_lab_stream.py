"""The streaming lab pipeline (issue 23 item 5, issue 25 'start-up and silence'): grasp events
decided one label at a time, a bounded frame window, progress with stage and ETA, and a
truncated video read as far as it goes."""
import io
import random
from pathlib import Path

import cv2
import numpy as np
import pytest

from perception_plugins.consequences.pipeline import Progress
from perception_plugins.grasp.patches import grasp_classes
from perception_plugins.hands.events import GraspEventStream, grasp_events
from perception_plugins.objects.colour_knn import fit_colour_knn
from perception_plugins.pipelines.lab import LabPipeline, LabStream
from perception_plugins.pipelines.training import LabModels
from perception_plugins.tracking.colour import n_bins
from perception_plugins.video import write_video
from reasoner.errors import PerceptionError
from reasoner.observations import RobotGrasp


def _labels(rng, n):
    out, cur = [], rng.choice("rgh")
    for _ in range(n):
        if rng.random() < 0.15:
            cur = rng.choice("rgh")
        out.append(None if rng.random() < 0.1 else (cur if rng.random() < 0.85 else rng.choice("rgh")))
    return out


def test_streamed_grasp_events_are_the_batch_events():
    rng = random.Random(0)
    for _ in range(800):
        labels = _labels(rng, rng.randint(0, 50))
        window, min_run, rest = rng.randint(1, 7), rng.randint(1, 9), rng.choice(["r", {"r", "h"}])
        batch = [(e.frame, e.kind) for e in grasp_events(labels, rest, window=window, min_run=min_run)]
        stream, got = GraspEventStream(rest, window=window, min_run=min_run), []
        for label in labels:
            before = stream.frontier
            new = stream.add(label)
            assert all(e.frame >= before for e in new)     # nothing lands before the announced frontier
            got += new
        got += stream.finish()
        assert [(e.frame, e.kind) for e in got] == batch, (labels, window, min_run)


def test_stream_decides_a_long_run_before_the_video_ends():
    stream = GraspEventStream("r", window=1, min_run=3)
    out = [e for label in "rrrrgggg" for e in stream.add(label)]
    assert [(e.frame, e.kind) for e in out] == [(4, "Grasp")]     # decided at its third frame, not at the end


class _Grasp:
    classes = grasp_classes("robot6")

    def predict_proba(self, x):
        p = np.zeros((len(x), len(self.classes)))
        p[:, self.classes.index(RobotGrasp.REST.value)] = 1.0
        return p


class _Actions:
    def predict(self, x):
        return ["Cut"] * len(x)


def _models():
    rng = np.random.default_rng(0)
    hists = rng.random((6, n_bins(False)))
    hists /= hists.sum(axis=1, keepdims=True)
    return LabModels(_Grasp(), fit_colour_knn(hists, ["Cup", "Cup", "Knife", "Knife", "Plate", "Plate"]), _Actions())


def _frames(n, size=(96, 72)):
    rng = np.random.default_rng(1)
    out = []
    for i in range(n):
        img = np.full((size[1], size[0], 3), 180, np.uint8)
        cv2.circle(img, (10 + i % 70, 36), 9, (60, 120, 200), -1)      # a skin-coloured blob moving
        out.append(np.clip(img + rng.integers(0, 8, img.shape), 0, 255).astype(np.uint8))
    return out


def test_lab_stream_keeps_a_bounded_window():
    lab = LabStream(_models())
    peak = 0
    for image in _frames(400):
        lab.step(image)
        peak = max(peak, len(lab.images), len(lab._maps))
    lab.finish()
    assert peak <= lab.keep < 400
    # per-frame hand data is forgotten behind the decisions (pruned every 256 frames)
    assert all(len(lab.tracks[h]) <= 256 + lab.keep for h in lab.tracks)


def test_lab_stream_with_no_frames_is_an_error():
    with pytest.raises(PerceptionError, match="no frames"):
        LabStream(_models()).finish()


def test_progress_shows_stage_and_time_left():
    out = io.StringIO()
    bar = Progress(100, "lab", force=True, stream=out, every=0.0)
    bar.say("loading models")
    bar.update(25, 2, "tracking")
    bar.done(2)
    text = out.getvalue()
    assert "lab: loading models" in text and "tracking, frame 25/100, 2 found" in text and "ETA" in text
    assert text.endswith("\n") and "done" in text
    quiet = io.StringIO()
    Progress(100, "lab", stream=quiet).say("loading models")
    assert quiet.getvalue() == ""              # not a terminal: nothing


def test_truncated_video_reports_the_frames_read_then_the_error(tmp_path):
    """The triplets of the frames read come out (printed under --stream), then one clear error."""
    from perception_plugins.video import TruncatedVideoError
    path = write_video(tmp_path / "clip.avi", _frames(60))
    data = path.read_bytes()
    cut = tmp_path / "cut.avi"
    cut.write_bytes(data[: len(data) * 2 // 3])
    stream = LabPipeline().observe(str(cut), models=_models(), consequences="off")
    with pytest.raises(TruncatedVideoError, match="ended early") as err:
        list(stream)
    assert 0 < err.value.frames < 60


def test_not_a_video_is_one_clear_error(tmp_path):
    bad = tmp_path / "notes.mp4"
    bad.write_text("this is not a video\n", encoding="utf-8")
    with pytest.raises(PerceptionError, match="cannot read this file as a video|no frames|ended early"):
        list(LabPipeline().observe(str(bad), models=_models()))


def test_truncated_video_consequences_report_the_frames_read_then_the_error(tmp_path):
    from perception_plugins.consequences import stream_consequences
    path = write_video(tmp_path / "clip.avi", _frames(60))
    data = path.read_bytes()
    cut = tmp_path / "cut.avi"
    cut.write_bytes(data[: len(data) * 2 // 3])
    stats = {}
    with pytest.raises(PerceptionError, match="ended early") as err:
        list(stream_consequences(str(cut), stats=stats))
    assert stats["frames"] == err.value.frames and 0 < stats["frames"] < 60


def test_read_ahead_keeps_order_and_raises_where_the_iteration_did():
    import threading

    from perception_plugins.video import read_ahead

    def items():
        yield from range(50)
        raise TruncatedVideoErrorLike("ended early")

    class TruncatedVideoErrorLike(PerceptionError):
        pass

    got = []
    with pytest.raises(TruncatedVideoErrorLike, match="ended early"):
        got.extend(read_ahead(items(), size=3))
    assert got == list(range(50))
    assert list(read_ahead(iter([]))) == []
    before = threading.active_count()
    it = read_ahead(iter(range(10**9)), size=2)      # the caller stops early: the thread stops too
    assert [next(it) for _ in range(5)] == [0, 1, 2, 3, 4]
    it.close()
    assert threading.active_count() <= before


def test_read_ahead_video_is_the_video(tmp_path):
    from perception_plugins.video import open_video, read_ahead
    path = write_video(tmp_path / "clip.avi", _frames(30))
    direct = [f.image for f in open_video(str(path))]
    ahead = [f.image for f in read_ahead(open_video(str(path)))]
    assert len(direct) == len(ahead) == 30 and all(np.array_equal(a, b) for a, b in zip(direct, ahead))


def _scene_video(tmp_path, frames=70):
    from perception_plugins.synth import render_scene
    return write_video(tmp_path / "assemble.avi", list(render_scene("assemble", seed=1, frames=frames).frames))


def test_consequence_worker_gives_the_triplets_of_the_stream_in_process(tmp_path):
    """The consequence stream in a child process (workers=1) yields exactly what it yields in
    this process (workers=0): the lab sees each frame's consequences at the same step."""
    path = _scene_video(tmp_path)
    pipe = LabPipeline()
    here = [(str(t), t.start, t.end, t.confidence) for t in pipe.observe(str(path), models=_models(),
                                                                         consequences="on", workers="0")]
    assert pipe.last_run["worker"] is False
    there = [(str(t), t.start, t.end, t.confidence) for t in pipe.observe(str(path), models=_models(),
                                                                          consequences="on", workers="1")]
    assert pipe.last_run["worker"] is True and pipe.last_run["worker_cpu"] > 0
    assert here == there
    assert any("Assemble" in s for s, *_ in here)      # the scene's assembly is seen (a real comparison)


def test_consequence_worker_that_dies_is_one_clear_error():
    from perception_plugins.pipelines.worker import ConsequenceWorker
    w = ConsequenceWorker((64, 48))
    w.configure(_models(), None)
    w.proc.kill()
    w.proc.wait()
    with pytest.raises(PerceptionError, match="worker process stopped"):
        w.submit(0, np.zeros((48, 64, 3), np.uint8))
        w.collect()
    w.close()


def test_workers_option_is_checked(tmp_path):
    path = write_video(tmp_path / "clip.avi", _frames(5))
    with pytest.raises(PerceptionError, match="workers must be auto, 0 or 1"):
        list(LabPipeline().observe(str(path), models=_models(), workers="2"))


def test_the_lab_gets_the_churn_and_border_flags_stream_consequences_records():
    """Regression (issue 23): the lab calibrated its consequences without the tracker's churn
    and border flags, so it got the logistic but not the caps ``mirror observe consequences``
    applies. The in-process stream settles the same consequences with the same flags as
    ``stream_consequences`` (the scene is at the working size: no scaling)."""
    from perception_plugins.consequences import stream_consequences
    from perception_plugins.consequences.pipeline import ConsequenceStream
    from perception_plugins.pipelines.confidence import NamingCalibration
    from perception_plugins.pipelines.worker import Consequences
    from perception_plugins.synth import render_scene
    frames = list(render_scene("assemble", seed=1, frames=70).frames)
    stats: dict = {}
    want = list(stream_consequences(frames, stats=stats))
    assert want                                            # the scene's assembly (a real comparison)
    here = Consequences(ConsequenceStream(tuple(frames[0].shape[1::-1])), _models(), NamingCalibration(0.0, -1.0))
    got, churn, border, load = [], [], [], []
    for t, image in enumerate(frames):
        here.submit(t, image)
        s = here.collect()
        got += s.found
        churn += s.churn
        border += s.border
        load += s.border_load
    s = here.finish()
    got, churn, border, load = got + s.found, churn + s.churn, border + s.border, load + s.border_load
    assert got == want and churn == stats["churn"] and border == stats["border"]
    assert load == stats["border_load"]


def test_the_lab_caps_a_consequence_on_the_border_or_under_churn():
    """A consequence whose segment touched the frame's border is at most 1/4, one settled while
    the tracker churned, or with more segments on the border, beyond what the calibration saw is
    capped below 1/2 (as the plugin)."""
    from perception_plugins.consequences.calibrate import (
        BORDER_CAP,
        consequence_calibration,
    )
    from reasoner.observations import Consequence, ConsequenceKind
    cal = consequence_calibration()
    c = Consequence(kind=ConsequenceKind.ASSEMBLE, objects=("o1", "o2"), start=5, end=40, score=1.0)
    names = {"o1": ("Cup", 1.0), "o2": ("Plate", 1.0)}
    scores = []
    crowded = 10 * max(cal.border_load_max, 1.0)           # ten times the border load the fit saw
    for churn, border, load in ((None, False, None), (None, True, None), (10 * cal.churn_max, False, None),
                                (None, False, crowded)):
        lab = LabStream(_models())
        lab.consequence_cal = cal
        lab._consequences([c], names, [churn], [border], [load])
        assert [n.objects for n in lab._named] == [("Cup", "Plate")]
        scores.append(lab._named[0].score)
    free, on_border, churned, loaded = scores
    assert free >= 0.5                                     # the logistic alone: a confident ASSEMBLE
    assert on_border <= BORDER_CAP and churned <= 0.05 + 1e-9          # 1/2 · churn_max / churn
    assert loaded <= 0.05 + 1e-9                           # 1/2 · max(border_load_max, 1) / load


def test_the_worker_finds_the_track_under_a_region_as_the_stream_in_process_does():
    """``track_of`` through the child process answers what the in-process views answer (a grasp
    named by the track id whichever runs the consequences)."""
    from perception_plugins.consequences.pipeline import ConsequenceStream
    from perception_plugins.pipelines.confidence import NamingCalibration
    from perception_plugins.pipelines.worker import Consequences, ConsequenceWorker
    from perception_plugins.synth import render_scene
    r = render_scene("assemble", seed=1, frames=30)
    frames, work = list(r.frames), tuple(r.frames[0].shape[1::-1])
    cal = NamingCalibration(0.0, -1.0)
    here, there = Consequences(ConsequenceStream(work), _models(), cal), ConsequenceWorker(work)
    try:
        there.configure(_models(), cal)
        for t, image in enumerate(frames):
            for side in (here, there):
                side.submit(t, image)
                side.collect()
        objects = [n for n in sorted(r.masks) if not n.endswith("Hand")]
        answers = [tuple(side.track_of([(t, r.masks[n][t]) for t in (27, 28, 29)]) for side in (here, there))
                   for n in objects]
        # regression: a grasp decided at the end of the video asks after "finish" (the child had
        # exited then: "the consequence worker process stopped" on the real open-hand clip)
        for side in (here, there):
            side.finish()
        after = [tuple(side.track_of([(t, r.masks[n][t]) for t in (27, 28, 29)]) for side in (here, there))
                 for n in objects]
    finally:
        there.close()
    assert all(a == b for a, b in answers) and all(a == b for a, b in after)
    assert sum(a is not None for a, _ in answers) >= 1     # some object is tracked (a real comparison)
    assert there.proc.poll() is not None                   # close() still ends the child


def test_input_the_lab_can_find_nothing_in_gets_one_warning_each(tmp_path):
    """A newcomer's inputs (issue 23, bad input): a single image, a grey-scale video, frames too
    small for a hand ran to no triplet in silence; now each says why (and exits 0: the frames
    were read)."""
    import warnings

    from perception_plugins.pipelines.lab import has_colour
    photo = tmp_path / "photo.png"
    cv2.imwrite(str(photo), _frames(1)[0])
    grey = write_video(tmp_path / "grey.avi", [cv2.cvtColor(cv2.cvtColor(f, cv2.COLOR_BGR2GRAY), cv2.COLOR_GRAY2BGR)
                                               for f in _frames(20)])
    tiny = write_video(tmp_path / "tiny.avi", [f[30:46, 2:26] for f in _frames(20)])
    colour = write_video(tmp_path / "colour.avi", _frames(20))
    said = {}
    for name, path in (("photo", photo), ("grey", grey), ("tiny", tiny), ("colour", colour)):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            assert list(LabPipeline().observe(str(path), models=_models(), consequences="off")) == []
        said[name] = [str(w.message) for w in caught if str(w.message).startswith("lab:")]
    assert len(said["photo"]) == 1 and "1 frame(s) read" in said["photo"][0]
    assert len(said["grey"]) == 1 and "grey-scale" in said["grey"][0]
    assert any("too small to show a hand" in m and "24×16" in m for m in said["tiny"])
    assert len(said["colour"]) == 1 and "nothing found in 20 frames" in said["colour"][0]   # one line, no input warning
    assert has_colour(_frames(1)[0]) and not has_colour(np.full((40, 40, 3), 90, np.uint8))


def test_a_file_that_is_no_video_is_refused_before_the_models_import(tmp_path):
    """A newcomer's wrong file waited for torch (~5 CPU s, half the lab's import) before its one
    line of error: the models' modules are imported once the video is checked."""
    import subprocess
    import sys
    bad = tmp_path / "notes.mp4"
    bad.write_text("this is not a video\n", encoding="utf-8")
    code = ("import sys\nfrom perception_plugins.pipelines.lab import LabPipeline\n"
            f"try:\n    list(LabPipeline().observe({str(bad)!r}))\nexcept Exception as exc:\n    print(type(exc).__name__)\n"
            "print('torch' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["PerceptionError", "False"]


def test_mirror_observe_lab_refuses_a_non_video_before_sklearn_scipy_or_torch_import(tmp_path):
    """Issue 23: scikit-learn and SciPy (~3 CPU s under load) were imported with the lab plugin,
    before the video was checked: now ``mirror observe lab`` refuses a wrong file (exit 2, one
    line) with none of sklearn, scipy or torch in ``sys.modules``; the analysis (``labstream``)
    is imported once the video opens, its names still reachable from ``lab``."""
    import subprocess
    import sys
    bad = tmp_path / "notes.mp4"
    bad.write_text("this is not a video\n", encoding="utf-8")
    code = ("import sys\nfrom reasoner.cli import main\n"
            f"print('exit', main(['observe', 'lab', {str(bad)!r}]))\n"
            "print(sorted(m for m in ('sklearn', 'scipy', 'torch') if m in sys.modules))\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.splitlines() == ["exit 2", "[]"]
    error = done.stderr.splitlines()[-1]        # (a plugin-registry note may come before it)
    assert error.startswith("mirror: error: ") and "notes.mp4" in error and "video" in error
    assert "Traceback" not in done.stderr
    from perception_plugins.pipelines import lab, labstream
    assert lab.LabStream is labstream.LabStream and lab.analyse is labstream.analyse


def test_a_tracked_object_a_grasp_named_has_that_name_in_the_consequences():
    """Regression (kitchen seed 1, consequences on, issue 23): the left hand's grasp named the
    knife, the tracker's views of the same object (o7) abstained, so an ASSEMBLE of it with an
    arm segment was ``unknown_o1_red_long Assemble unknown_o7_white_long`` instead of a contact
    of the tool. A track a grasp named (``track_names``, from ``track_of``) keeps the grasp's
    name where its own views abstain; a confident name of its own stays."""
    from perception_plugins.consequences.calibrate import consequence_calibration
    from reasoner.observations import Consequence, ConsequenceKind
    c = Consequence(kind=ConsequenceKind.ASSEMBLE, objects=("o1", "o7"), start=17, end=40, score=1.0)
    got = []
    for own in (("unknown_o7_white_long", 0.3), ("Plate", 0.9)):
        lab = LabStream(_models())
        lab.consequence_cal = consequence_calibration()
        lab.track_names["o7"] = ("Knife", 0.8)
        lab._consequences([c], {"o1": ("unknown_o1_red_long", 0.2), "o7": own}, [None], [False])
        got.append(lab._named[0].objects)
    assert got == [("unknown_o1_red_long", "Knife"), ("unknown_o1_red_long", "Plate")]


def test_the_models_option_from_the_command_line_is_a_clear_error(tmp_path, capsys):
    """`-o models=x` (the option takes trained LabModels, from the Python API) was an AttributeError
    reported as the plugin failing; it is refused before any model loads, naming `cache=FOLDER`."""
    from reasoner.cli import main
    video = "/usr/share/doc/opencv-doc/examples/data/vtest.avi"
    if not Path(video).is_file():
        pytest.skip("opencv-doc's vtest.avi is not installed")
    assert main(["observe", "lab", video, "-o", "models=x"]) == 2
    err = capsys.readouterr().err
    assert "option models takes trained models" in err and "cache=FOLDER" in err and "AttributeError" not in err
