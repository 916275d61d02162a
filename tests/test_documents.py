"""ppr.documents: markdown to one self-contained HTML page, JSON-safe values (stdlib only)."""

from __future__ import annotations

import base64
import math

import numpy as np

from ppr.documents import json_safe, to_html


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
