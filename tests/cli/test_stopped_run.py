"""A run stopped by a signal (issue 23, the first hour: ``timeout 120 mirror observe lab vtest.avi >
out`` left ``out`` empty, the progress line without a newline and nothing saying it stopped):
what was found so far is printed, one line says where it stopped, the exit code is the
signal's (128 + its number, 130 for Ctrl-C), and a worker child is stopped with it."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

# a perception plugin that yields two triplets, then the signal comes while it works on
_DRIVER = textwrap.dedent("""
    import os, signal, sys, time
    from reasoner import plugins
    from reasoner.cli import main
    from reasoner.observations import Triplet

    class Slow:
        name, api_version = "slow_clip", 1

        def observe(self, source, **options):
            yield Triplet(subject="LeftHand", action="Grasp", patient="Knife", start=0, end=0)
            yield Triplet(subject="Knife", action="Cut", patient="Tofu", start=1, end=1)
            try:
                os.kill(os.getpid(), getattr(signal, sys.argv[1]))
                time.sleep(30)      # the signal comes here, in the plugin's work
            except KeyboardInterrupt as exc:
                exc.add_note("slow_clip: at frame 2 of 9")
                raise
            yield Triplet(subject="Knife", action="Cut", patient="Bread", start=2, end=2)

    plugins.register(Slow, "perception")
    sys.exit(main(["observe", "slow_clip", "x"] + sys.argv[2:]))
""")


def _run(*argv, timeout=60):
    return subprocess.run([sys.executable, "-c", _DRIVER, *argv], check=False, capture_output=True, text=True,
                          cwd=ROOT, timeout=timeout, start_new_session=True)


@pytest.mark.parametrize("sig,code", [("SIGTERM", 143), ("SIGINT", 130), ("SIGHUP", 129)])
@pytest.mark.parametrize("stream", [False, True])
def test_a_stopped_observe_prints_what_it_found_and_one_line(sig, code, stream):
    done = _run(sig, *(["--stream"] if stream else []))
    assert done.returncode == code, done.stderr
    assert [(r["subject"], r["patient"]) for r in map(json.loads, done.stdout.splitlines())] == [
        ("LeftHand", "Knife"), ("Knife", "Tofu")]
    # (a note from the plugin registry about this environment may come first)
    assert done.stderr.splitlines()[-1] == (f"mirror: stopped by {sig} (slow_clip: at frame 2 of 9; "
                                            "2 observation(s) found so far printed)")
    assert "Traceback" not in done.stderr


def test_a_stop_while_the_cli_prints_reaches_the_plugin(monkeypatch, capsys):
    """A stop that comes while the CLI writes an observation (the plugin waits at a ``yield``) is
    thrown into the plugin, which cleans up and notes how far it got as when it comes inside it."""
    from reasoner import plugins
    from reasoner.cli import Stopped, main
    from reasoner.observations import Triplet
    cleaned = []

    class Waiting:
        name, api_version = "waiting_clip", 1

        def observe(self, source, **options):
            try:
                yield Triplet(subject="LeftHand", action="Grasp", patient="Knife", start=0, end=0)
                yield Triplet(subject="Knife", action="Cut", patient="Tofu", start=1, end=1)
            except KeyboardInterrupt as exc:
                exc.add_note("waiting_clip: at frame 1")
                raise
            finally:
                cleaned.append(True)

    plugins.register(Waiting, "perception")
    real = sys.stdout.write
    calls = []

    def write(text):
        calls.append(text)
        if len(calls) == 2:       # the second observation is being printed
            raise Stopped(signal.SIGTERM)
        return real(text)
    monkeypatch.setattr(sys.stdout, "write", write)
    code = main(["observe", "waiting_clip", "x", "--stream"])
    monkeypatch.undo()
    out, err = capsys.readouterr()
    assert code == 143 and cleaned == [True]
    assert out.count('"type":"triplet"') == 1
    assert err.strip() == "mirror: stopped by SIGTERM (waiting_clip: at frame 1; 1 observation(s) found so far printed)"


def test_main_puts_the_signal_handlers_back():
    from reasoner.cli import main
    before = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGHUP)
    assert main(["schema", "Triplet"]) == 0
    assert (signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGHUP)) == before


def test_the_lab_stopped_by_sigterm_stops_its_worker_and_ends_its_progress_line(tmp_path):
    """`timeout` sends SIGTERM to the whole process group: the lab's worker child ignores it and
    is stopped by the lab on its way out; the progress line is ended, the last line says where."""
    from perception_plugins.video import write_video
    from tests.perception.test_lab_stream import _frames
    clip = write_video(tmp_path / "clip.avi", _frames(60))
    pid_file = tmp_path / "worker.pid"
    driver = textwrap.dedent(f"""
        import os, signal, sys
        from tests.perception.test_lab_stream import _models
        from perception_plugins.pipelines import labstream, training, worker
        from reasoner.cli import main
        training.default_lab_models = lambda seed=0, cache=None: _models()
        scaled_frame = labstream.scaled_frame

        def scaled(frame, scale):      # the signal, to the whole group, as frame 20 is read
            if frame.index == 20:
                os.killpg(0, signal.SIGTERM)
            return scaled_frame(frame, scale)
        labstream.scaled_frame = scaled

        class Recorded(worker.ConsequenceWorker):
            def __init__(self, work):
                super().__init__(work)
                open({str(pid_file)!r}, "w").write(str(self.proc.pid))
        labstream.ConsequenceWorker = Recorded
        sys.exit(main(["observe", "lab", {str(clip)!r}, "-o", "progress=1", "-o", "workers=1",
                       "-o", "consequences=on"]))
    """)
    done = subprocess.run([sys.executable, "-c", driver], check=False, capture_output=True, cwd=ROOT, timeout=300,
                          start_new_session=True)
    err = done.stderr.decode()
    assert done.returncode == 143, err
    pid = int(pid_file.read_text())
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)                       # the worker is gone (not an orphan)
    lines = err.replace("\r", "\n").splitlines()
    assert lines[-1].startswith("mirror: stopped by SIGTERM (lab: at frame ") and "of 60" in lines[-1]
    assert "nothing found so far" in lines[-1]
    assert lines[-2].startswith("lab: stopped, frame ") and err.endswith("\n" + lines[-1] + "\n")
    assert "Traceback" not in err
