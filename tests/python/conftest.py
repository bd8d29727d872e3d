"""Fixtures shared by the binding tests."""
import os

import pytest

import soadyn
from support import MODELS


@pytest.fixture(scope="module")
def panda():
    """The bundled Franka Panda (7 revolute joints), loaded once per test module."""
    return soadyn.Model.from_urdf(os.path.join(MODELS, "panda.urdf"))
