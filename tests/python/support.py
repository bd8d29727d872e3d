"""Shared by the binding tests: where the bundled models and the test data live, and random
batch-first states. (The `panda` fixture is in conftest.py.)"""
import os

import numpy as np

MODELS = os.environ.get("SOADYN_MODELS_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "models"))
DATA = os.path.join(os.path.dirname(__file__), "..", "data")
BAD = os.path.join(DATA, "bad")


def random_states(model, batch, seed=0):
    """(q, v, u) of shapes (batch, nq), (batch, nv), (batch, nv), uniform in ±1.5, ±1, ±5."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.5, 1.5, (batch, model.nq))
    v = rng.uniform(-1, 1, (batch, model.nv))
    u = rng.uniform(-5, 5, (batch, model.nv))
    return q, v, u
