"""Exceptions of ppr."""

from __future__ import annotations

__all__ = ["InvalidParameter"]


class InvalidParameter(ValueError):
    """A parameter outside its allowed range.

    Raised by the Rust core (mapped by the bindings) and by the Python layer.

    Attributes
    ----------
    name : str
        Public name of the parameter, e.g. ``"plant.inertia"``.
    value : str
        The offending value, as text.
    allowed : str
        The allowed range, with units.
    """

    def __init__(
        self,
        message: str,
        name: str | None = None,
        value: str | None = None,
        allowed: str | None = None,
    ) -> None:
        super().__init__(message)
        self.name = name
        self.value = value
        self.allowed = allowed
