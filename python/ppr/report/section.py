"""One section of the reproduction report."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from .claims_table import Claim


@dataclass(frozen=True)
class Figure:
    """A PNG written into the report folder, with its caption."""

    filename: str
    caption: str


@dataclass(frozen=True)
class Section:
    """A report section: markdown body, figures, the numbers behind it, and its claims."""

    key: str
    title: str
    body: str
    figures: tuple[Figure, ...] = ()
    data: dict[str, Any] = field(default_factory=dict)
    claims: tuple[Claim, ...] = ()
