"""The reproduction report of ``ppr reproduce``."""

from .claims_table import Claim
from .reproduce import Reproduction, reproduce
from .section import Figure, Section

__all__ = ["Claim", "Figure", "Reproduction", "Section", "reproduce"]
