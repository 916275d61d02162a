"""Writing the report: markdown, self-contained HTML (figures inline, :mod:`ppr.documents`), JSON."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Sequence

from ..documents import json_safe, to_html
from ..files import atomic_write
from .claims_table import claims_table
from .section import Section


def markdown(sections: Sequence[Section], header: str) -> str:
    """The whole report as markdown."""
    claims = [c for s in sections for c in s.claims]
    held = sum(c.holds for c in claims)
    parts = [header, f"## Claims of the paper ({held} of {len(claims)} hold)\n",
             claims_table(claims), ""]
    for s in sections:
        parts.append(f"## {s.title}\n")
        parts.append(s.body.strip() + "\n")
        for fig in s.figures:
            parts.append(f"![{fig.caption}]({fig.filename})\n\n*{fig.caption}*\n")
    return "\n".join(parts)


def write_report(folder: Path, sections: Sequence[Section], header: str, meta: dict[str, Any]) -> None:
    """Write ``report.md``, ``report.html`` and ``results.json`` into ``folder`` (figures are
    already there)."""
    md = markdown(sections, header)
    atomic_write(folder / "report.md", md.encode())
    atomic_write(folder / "report.html", to_html(md, folder, "ppr: reproduction of the paper").encode())
    results = {
        **meta,
        "claims": [c.to_json() for s in sections for c in s.claims],
        "experiments": {s.key: {"title": s.title, **s.data,
                                "figures": [f.filename for f in s.figures]} for s in sections},
    }
    atomic_write(folder / "results.json", json.dumps(json_safe(results), indent=2).encode())
