"""soadyn: serial-chain rigid multibody dynamics from the spatial operator algebra.

Arrays are batch-first: q (B, nq), v and tau (B, nv); a single state may be
passed as a 1-D array. See docs/python.md.
"""
from ._soadyn import InputError, Model, ModelError, NumericalError, rollout

__all__ = ["Model", "rollout", "InputError", "ModelError", "NumericalError"]
