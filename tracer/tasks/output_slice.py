"""A parallel mechanism with one output held fixed: the planar mechanism of a horizontal slice.

With it the planar machinery (for example the exact dextrous set of
:func:`tracer.maps.dextrous.map_dextrous`) runs slice by slice on a spatial
mechanism.
"""

from __future__ import annotations

import numpy as np

from tracer.base.errors import InvalidInputError
from tracer.base.mechanism import ParallelMechanism

__all__ = ["OutputSlice"]


class OutputSlice(ParallelMechanism):
    """``mechanism`` with output ``index`` fixed at ``value``; the other outputs stay free.

    Examples
    --------
    >>> import numpy as np
    >>> from tracer.mechanisms import Stewart63
    >>> s = OutputSlice(Stewart63(), 2, 8.0)
    >>> s.output_names, s.inputs(np.zeros(2), np.zeros(3)).round(3).tolist()[:2]
    (('x', 'y'), [11.0, 11.0])
    """

    def __init__(self, mechanism: ParallelMechanism, index: int, value: float) -> None:
        if not isinstance(mechanism, ParallelMechanism):
            raise InvalidInputError(f"an output slice needs a parallel (Case (i)) mechanism, not {mechanism.name}")
        if not 0 <= index < mechanism.n_outputs:
            raise InvalidInputError(f"output index {index} out of range for {mechanism.name}")
        self.base = mechanism
        self.index = int(index)
        self.value = float(value)
        self.keep = [j for j in range(mechanism.n_outputs) if j != index]
        self.name = f"{mechanism.name}@{mechanism.output_names[index]}={value:g}"
        self.output_names = tuple(mechanism.output_names[j] for j in self.keep)
        self.input_names = mechanism.input_names
        self.intermediate_names = mechanism.intermediate_names
        self.angle_names = mechanism.angle_names
        super().__init__(mechanism.input_limits, mechanism.intermediate_limits)

    def _full(self, u: np.ndarray) -> np.ndarray:
        full = np.empty(self.base.n_outputs)
        full[self.keep] = u
        full[self.index] = self.value
        return full

    def inputs(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        return self.base.inputs(self._full(u), w)

    def inputs_jacobian(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        dv_du, dv_dw = self.base.inputs_jacobian(self._full(u), w)
        return dv_du[:, self.keep], dv_dw

    def inputs_with_jacobian(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        v, dv_du, dv_dw = self.base.inputs_with_jacobian(self._full(u), w)
        return v, dv_du[:, self.keep], dv_dw

    def home(self) -> tuple[np.ndarray, np.ndarray]:
        u, w = self.base.home()
        return np.asarray(u, float)[self.keep], w

    def mode(self, u: np.ndarray, v: np.ndarray, w: np.ndarray) -> str:
        return self.base.mode(self._full(u), v, w)
