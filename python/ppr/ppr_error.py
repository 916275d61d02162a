"""The base class of every error ppr raises on purpose, :class:`PprError`.

The lowest layer of ``ppr`` (nothing from ``ppr``, standard library only), so that the bottom
utilities (:class:`ppr.files.WriteError`) derive from it too; :mod:`ppr.errors` re-exports it
with the errors built on it.
"""

from __future__ import annotations

__all__ = ["PprError"]


class PprError(Exception):
    """Base class of the errors of ppr: every error ppr raises on purpose derives from it."""
