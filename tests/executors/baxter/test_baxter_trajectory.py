"""Minimum-jerk trajectories: through the vias, at rest there, under the velocity limits."""
import numpy as np
from hypothesis import given, settings, strategies as st

from executors.baxter.trajectory import PEAK, min_jerk

VMAX = np.array([1.5] * 4 + [4.0] * 3)


@settings(max_examples=30, deadline=None)
@given(st.lists(st.lists(st.floats(-2, 2), min_size=7, max_size=7), min_size=2, max_size=5),
       st.floats(0.1, 1.0))
def test_passes_vias_at_rest_within_limits(vias, speed):
    vias = np.array(vias)
    tr = min_jerk(vias, VMAX, speed=speed, dt=0.01)
    np.testing.assert_allclose(tr.q[list(tr.via_index)], vias, atol=1e-12)
    np.testing.assert_allclose(tr.qd[list(tr.via_index)], 0.0, atol=1e-9)
    assert (np.abs(tr.qd) <= speed * VMAX + 1e-9).all()
    assert np.all(np.diff(tr.t) > 0)


def test_duration_is_set_by_the_slowest_joint():
    vias = np.zeros((2, 7))
    vias[1, 0] = 1.5                      # shoulder, 1.5 rad/s limit
    tr = min_jerk(vias, VMAX, speed=0.5)
    assert abs(tr.duration - PEAK * 1.5 / 0.75) < 1e-9
    assert abs(np.abs(tr.qd[:, 0]).max() - 0.75) < 0.01   # the peak reaches the allowed speed
    # minimum-jerk profile: halfway in time is halfway in space
    mid = np.argmin(np.abs(tr.t - tr.duration / 2))
    assert abs(tr.q[mid, 0] - 0.75) < 0.02
