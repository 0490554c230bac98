"""docs/mechanisms.md: the from-scratch 3-RPR runs, is short, passes check_mechanism and maps as the family."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import tracer
from tracer.mechanisms import PlanarParallel

DOC = Path(__file__).resolve().parents[1] / "docs" / "mechanisms.md"


def _blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)


def test_from_scratch_example_runs_and_maps_as_the_family():
    code = next(b for b in _blocks() if "class MyRPR" in b)
    assert len(code.strip().splitlines()) < 50
    ns: dict = {}
    exec(compile(code, str(DOC), "exec"), ns)
    m = ns["m"]
    assert tracer.check_mechanism(m).ok
    family = PlanarParallel([[0, 0], [10, 0], [5, 12]], [[-1, 0], [1, 0], [0, 1.5]], [6, 6, 4], [10, 10, 8],
                            home=(5.0, 5.0, 0.0))
    assert ns["area"] == pytest.approx(tracer.map_workspace(tracer.FixedIntermediate(family, [0.0])).area(), rel=1e-9)
    assert ns["area"] == pytest.approx(10.2791341826, rel=1e-8)  # the intersection of annuli (oracles.annuli)


def test_keys_in_the_doc_are_the_loader_keys():
    from tracer.mechanisms.files import KINDS

    text = DOC.read_text()
    for kind, (keys, _) in KINDS.items():
        assert f'kind = "{kind}"' in text
        for key in keys:
            assert f"`{key}`" in text or f"`{key}`," in text, key
