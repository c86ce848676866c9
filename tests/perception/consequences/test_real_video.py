"""Integration on a real video no one here made: Debian opencv-doc's vtest.avi (people walking)."""
from itertools import islice
from pathlib import Path

import pytest

from perception_plugins.consequences import run_pipeline
from perception_plugins.video import open_video

VTEST = Path("/usr/share/doc/opencv-doc/examples/data/vtest.avi")


@pytest.mark.slow
@pytest.mark.skipif(not VTEST.exists(), reason="vtest.avi absent (Debian package opencv-doc not installed)")
def test_vtest_tracks_and_runs():
    video = open_video(VTEST)
    assert video.size == (768, 576) and video.fps == pytest.approx(10.0)
    frames = [f.image for f in islice(video, 50)]
    res = run_pipeline(frames, keep_frames=True)
    assert res.frames == 50
    tracked = {o.id for tf in res.track_frames for o in tf.objects}
    assert tracked                                   # something is segmented and tracked
    for c in res.consequences:
        assert 0 <= c.start <= c.end < 50
