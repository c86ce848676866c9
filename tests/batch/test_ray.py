"""The Ray backend on a local cluster (``ray.init(num_cpus=2)``, one per module): the same
outputs as the local backend on generated clips, a killed worker recovered, resume, and the
distributed learner's lexicon identical to the one-process run."""
import json

import pytest

ray = pytest.importorskip("ray", reason="Ray is not installed (pip install 'mirror[distributed]')")

from reasoner.batch import read_result, run_batch  # noqa: E402
from reasoner.batch.observe import result_path  # noqa: E402

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def cluster():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    synth = pytest.importorskip("perception_plugins.synth", reason="perception plugins not installed")
    d = tmp_path_factory.mktemp("generated")
    out = []
    for seed in (1, 2):
        p = d / f"kitchen{seed}.avi"
        synth.render_kitchen_episode(p, seed=seed, width=160, height=120, frames=80)   # 40 frames: every detection of seed 1 abstained (p < 0.5)
        out.append(p)
    return out


def _files(out):
    return {p.name: p.read_text() for p in sorted((out / "results").glob("*.json"))}


def test_ray_equals_local_on_generated_clips(cluster, generated, tmp_path):
    local = run_batch("consequences", generated, tmp_path / "local", backend="local", workers=2)
    remote = run_batch("consequences", generated, tmp_path / "ray", backend="ray")
    assert local.count("done") == remote.count("done") == 2
    assert _files(tmp_path / "local") == _files(tmp_path / "ray")
    assert all(read_result(result_path(tmp_path / "ray", o.key))["observations"] for o in remote.outcomes)
    again = run_batch("consequences", generated, tmp_path / "ray", backend="ray")
    assert [o.status for o in again.outcomes] == ["skipped", "skipped"]


def test_killed_ray_worker_is_retried(cluster, clips, tmp_path):
    markers = tmp_path / "markers"
    markers.mkdir()
    msgs = []
    report = run_batch("batch_plugins:KillOnce", clips, tmp_path / "out", backend="ray", retries=2,
                       options={"marker_dir": str(markers)}, progress=msgs.append)
    assert report.count("done") == 3 and not report.failed
    assert all(o.attempts == 2 for o in report.outcomes)
    assert sum("worker process died" in m for m in msgs) == 3
    index = json.loads((tmp_path / "out" / "index.json").read_text())
    assert len(index["clips"]) == 3 and len(_files(tmp_path / "out")) == 3
    plain = run_batch("replay", clips, tmp_path / "plain", backend="ray")
    for a, b in zip(report.outcomes, plain.outcomes):
        assert read_result(result_path(tmp_path / "out", a.key))["observations"] == \
            read_result(result_path(tmp_path / "plain", b.key))["observations"]


def test_distributed_learning_identical(cluster):
    from reasoner.batch.learn import learn_batch
    from reasoner.ccg import Lexicon
    from reasoner.ccg.training import read_examples
    from pathlib import Path
    ROOT = Path(__file__).resolve().parents[2]
    examples = read_examples(ROOT / "corpora" / "maniac" / "train.jsonl")[:16]
    seed = Lexicon.load(ROOT / "corpora" / "maniac" / "seed-syntax.ccg")
    one, _ = learn_batch(examples, seed, backend="serial", epochs=2, workers=2, prune_every=None)
    dist, secs = learn_batch(examples, seed, backend="ray", epochs=2, workers=2, prune_every=None)
    assert len(secs) == 2
    assert one.lexicon.to_text() == dist.lexicon.to_text()
    assert [s.log_likelihood for s in one.epochs] == [s.log_likelihood for s in dist.epochs]
    assert any(e.weight != 0 for e in dist.lexicon.entries if e.word not in {x.word for x in seed.entries})
