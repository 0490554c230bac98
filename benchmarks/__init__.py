"""Benchmarks and independent baselines for the tracer (not part of the library)."""

import os as _os
import sys as _sys

# the independent references live in tests/oracles (they ship with the tests, not the package)
_ORACLES = _os.path.join(_os.path.dirname(_os.path.dirname(_os.path.abspath(__file__))), "tests")
if _ORACLES not in _sys.path:
    _sys.path.insert(0, _ORACLES)
