import pytest

from executors.baxter.backends import SimBackend
from executors.baxter.engine import Config, Engine, run
from executors.baxter.model import load_robot
from executors.baxter.motions import load_motions
from executors.baxter.scene import default_scene
from executors.baxter.world import initial_world
from reasoner.observations import Plan


@pytest.fixture(scope="session")
def robot():
    return load_robot()


@pytest.fixture(scope="session")
def kitchen():
    return default_scene()


@pytest.fixture(scope="session")
def engine(robot, kitchen):
    return Engine(robot, kitchen, load_motions())


@pytest.fixture
def execute(robot, kitchen):
    """Run a plan text on the simulator: (final world, results, samples, records)."""
    def go(text, scene=None, **config):
        eng = Engine(robot, scene or kitchen, load_motions(), Config(**config))
        return run(eng, initial_world(eng.scene), Plan.parse(text).commands, SimBackend())
    return go
