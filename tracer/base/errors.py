"""The small exception hierarchy for bad input.

Numerical failure is never an exception: it is a :class:`~tracer.base.status.CurveStatus`
with a reason.  These exceptions are raised only for input the user can fix, and
their messages name the offending value and say what to do.
"""

from __future__ import annotations

__all__ = [
    "TracerError",
    "InvalidLimitsError",
    "InvalidInputError",
    "UnknownMechanismError",
    "GeometryFileError",
    "UnreachablePointError",
    "EmptyWorkspaceError",
]


class TracerError(Exception):
    """Base class of every error the library raises on purpose."""


class InvalidLimitsError(TracerError, ValueError):
    """Limits that cannot describe an actuator range (min > max, NaN, negative...)."""


class InvalidInputError(TracerError, ValueError):
    """An argument of the wrong shape or value (NaN coordinates, bad options...)."""


class UnknownMechanismError(TracerError, KeyError):
    """A mechanism name that is not registered."""

    def __str__(self) -> str:  # KeyError quotes its message; keep it readable.
        return str(self.args[0]) if self.args else ""


class UnreachablePointError(TracerError, ValueError):
    """A radiating point (or other requested point) outside the accessible set."""


class EmptyWorkspaceError(TracerError, ValueError):
    """The limits admit no configuration at all (an empty accessible set)."""


class GeometryFileError(InvalidInputError):
    """A geometry file (TOML) that cannot describe a mechanism; the message names the file, the key and the value."""
