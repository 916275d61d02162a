"""ppr.documents: markdown to one self-contained HTML page, JSON-safe values (stdlib only)."""

from __future__ import annotations

import ast
import base64
import math
from pathlib import Path

import numpy as np

from ppr import documents
from ppr.documents import json_safe, to_html


def test_documents_imports_only_the_standard_library():
    tree = ast.parse(Path(documents.__file__).read_text())
    modules = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    modules |= {n.module.split(".")[0] for n in ast.walk(tree)
                if isinstance(n, ast.ImportFrom) and n.module and n.level == 0}
    assert not any(isinstance(n, ast.ImportFrom) and n.level for n in ast.walk(tree))
    assert modules <= {"__future__", "base64", "html", "math", "re", "pathlib", "typing"}, modules


def test_json_safe_turns_nan_and_infinities_into_none_and_numpy_into_numbers():
    out = json_safe({"a": [math.nan, np.float64(1.5), (math.inf, np.int64(2))], 3: "x"})
    assert out == {"a": [None, 1.5, [None, 2]], "3": "x"}
    assert type(out["a"][1]) is float and type(out["a"][2][1]) is int


def test_to_html_inlines_the_figures_and_converts_tables(tmp_path):
    png = b"\x89PNG-bytes"
    (tmp_path / "f.png").write_bytes(png)
    md = "# Title\n\n| a | b \\| c |\n|---|---|\n| 1 | **2** |\n\n![cap](f.png)\n\n- one\n- two\n"
    page = to_html(md, tmp_path, "t")
    assert "<h1>Title</h1>" in page and "<th>b | c</th>" in page and "<strong>2</strong>" in page
    assert f'src="data:image/png;base64,{base64.b64encode(png).decode()}"' in page
    assert "<li>one</li><li>two</li>" in page
