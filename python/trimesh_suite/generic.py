"""The little of trimesh's tests/generic.py that its ray tests use (generic.py and the
model files are in trimesh's repository, not its sdist): tests that load a model file
are skipped, by name."""
import logging
import time  # noqa: F401  (the tests use g.time)

import numpy as np  # noqa: F401
import pytest
import trimesh  # noqa: F401

log = logging.getLogger("trimesh")


def random(*args, **kwargs):
    return np.random.random(*args, **kwargs)


def get_mesh(name, **kwargs):
    pytest.skip(f"needs trimesh's model file {name} (not in its sdist)")


class _Data(dict):
    def __getitem__(self, key):
        pytest.skip(f"needs trimesh's test data {key} (not in its sdist)")


data = _Data()
