"""Writing a comparison into a folder: markdown, self-contained HTML, CSV, JSON, figures."""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, Collection

from .._core import __version__
from ..documents import json_safe, to_html
from ..files import atomic_write, staged_folder
from ..formatting import markdown_table
from ..monte_carlo.paths import unit
from .entries import PRESET_FRICTION, VARIED_FIELDS
from .run import TABLE_SEED
from .figures import settling_figure, success_map
from .result import Comparison

if TYPE_CHECKING:  # pragma: no cover
    from ..monte_carlo import MonteCarlo

__all__ = ["write", "markdown", "FILES"]

#: What :func:`write` puts in the folder.
FILES = ("compare.md", "compare.html", "trials.csv", "summary.json", "settling_times.png",
         "success_map.png")

_FIGURES = (("settling_times.png", settling_figure,
             "Settling-time distributions per controller, a curve per friction model"),
            ("success_map.png", success_map,
             "Success map: share settled within the deadline per signed step and friction model"))


def _value(v: Any) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def _ran(c: Comparison, friction: str) -> "MonteCarlo":
    """The sweep of a cell on ``friction``: its plant's friction model and its stepper are
    what the comparison ran (the same in every controller's cell)."""
    return next(spec for (_, f), spec in c.specs.items() if f == friction)


def model_parameters(friction_model: Any, variation: float,
                     tables: Collection[str] = ()) -> list[tuple[str, str]]:
    """``(field [unit], value)`` of a friction entry's friction model as the comparison ran
    it, a nested part's fields by their dotted names (``variation.seed``); the varied fields
    carry their range, the table seeds ``tables`` (dotted names below ``plant.friction``) say
    they are drawn per trial."""
    out = []

    def add(obj: Any, prefix: str) -> None:
        for f in dataclasses.fields(obj):
            v = getattr(obj, f.name)
            name = prefix + f.name
            if v is None:
                continue
            if dataclasses.is_dataclass(v):
                add(v, name + ".")
                continue
            u = unit(f"plant.friction.{name}")
            label = f"{name} [{u}]" if u and u != "-" else name
            text = _value(v)
            if name in VARIED_FIELDS:
                text += f" +-{variation:.0%}"
            if name in tables:
                text = "drawn per trial (its own table)"
            out.append((label, text))

    if friction_model is not None:
        add(friction_model, "")
    return out


def _tables(spec: "MonteCarlo") -> tuple[str, ...]:
    """The table seeds a cell's sweep draws per trial (dotted names below ``plant.friction``)."""
    prefix = "plant.friction."
    return tuple(p[len(prefix):] for p, d in spec.vary.items() if p.startswith(prefix) and d == TABLE_SEED)


def markdown(c: Comparison) -> str:
    """The comparison as a markdown page (tables, settings, figures)."""
    s = c.settings
    sizes = ", ".join(f"{x * 1e3:.3g}" for x in s.steps)
    ran = {m: _ran(c, m) for m in c.friction}
    models = [(m, type(ran[m].plant.friction).__name__, ran[m].stepper,
               "; ".join(f"{k} {v}" for k, v in model_parameters(ran[m].plant.friction, s.variation,
                                                                 _tables(ran[m]))))
              for m in c.friction]
    presets = [m for m in c.friction if m in PRESET_FRICTION]
    entries = ([] if len(presets) == len(c.friction) else ["each friction model's `paper()` preset (Table 1's levels)"])
    if presets:
        entries.append(f"the preset{'s' * (len(presets) > 1)} {', '.join(presets)} as friction "
                       f"entr{'ies' if len(presets) > 1 else 'y'}: the plant of `ppr.presets.get(name)` (Table 1's "
                       "motor, amplifier, screw and sensor with the preset's friction)")
    stochastic = [m for m in c.friction if _tables(ran[m])]
    drawn = ("" if not stochastic else f" The friction of {', '.join(stochastic)} is random along the table "
             "(GMS asperities, a position field): each trial draws its own table, its seeds from the trial's "
             "own stream, the same in every controller's cell.")
    table = ("Table 1's motor, amplifier, ball screw and 1 um sensor (`ppr.Plant.paper()`), sampled at "
             f"250 Hz, with {'; and '.join(entries)}." if s.plant is None else
             "The given plant (`ppr.compare(plant=...)`, `ppr compare --plant FILE`), sampled at 250 Hz, "
             f"with its own friction model: `{s.plant!r}`.")
    return "\n".join([
        "# ppr compare: which controller for which table", "",
        f"ppr {__version__}. {c.counts}; seed {s.seed}; trials run in {c.seconds:.1f} s.", "",
        f"{table} Steps from rest of "
        f"{sizes} um, each in both directions, {s.trials_per_step} trials per step and cell; in every "
        f"trial the static and Coulomb levels and the stiffness, forward and backward, are drawn "
        f"uniformly within +-{s.variation:.0%} of the preset's (the given plant's) value, independently. Trial i draws the same "
        "step and the same relative friction values in every cell, so all controllers meet the same "
        f"tables.{drawn}", "",
        f"A trial *settles* when the true position stays within +-{s.tolerance * 1e3:g} um of the "
        f"target from a time of at most {s.settled_within:g} s to the end of its {s.duration:g} s run. "
        "The settled share counts every trial (a run that failed counts as not settled); its 95 % "
        "interval is Wilson's. Settling percentiles are over all trials, a trial that never settles "
        "counting as the latest ('never' when the percentile falls on one); overshoot (beyond the "
        "target), |final error| and the longest stuck period (no change of the measured position "
        "while the error is 1.5-4 um, `ppr.StepMetrics.longest_stuck`) over the finished runs.", "",
        "## Results", "", c.table(), "",
        "## Friction models", "",
        markdown_table(("model", "class", "stepper", "parameters of the preset"), models), "",
        "## Figures", "",
        *(f"![{caption}]({name})\n\n*{caption}*\n" for name, _, caption in _FIGURES),
        "Every trial is in `trials.csv` (units in the header), the table in `summary.json`.", "",
    ])


def write(c: Comparison, out: str | os.PathLike) -> Path:
    """Write :data:`FILES` into the folder ``out``: assembled in a staging folder and moved
    into place at the end, so an error or Ctrl-C leaves nothing partial. ``out`` must be
    new, empty, or a folder ppr wrote (only the files its ``ppr-manifest.json`` lists are
    replaced or removed). Returns the folder.

    Raises
    ------
    ppr.files.WriteError
        ``out`` cannot be written, or holds files ppr did not write (nothing is touched).
    """
    target = Path(out)
    with staged_folder(target, command="ppr compare") as staging:
        for name, draw, _ in _FIGURES:
            fig = draw(c)
            atomic_write(staging / name, lambda f, fig=fig: fig.savefig(f, format="png", dpi=110))
        md = markdown(c)
        atomic_write(staging / "compare.md", md.encode())
        atomic_write(staging / "compare.html", to_html(md, staging, "ppr compare").encode())
        atomic_write(staging / "trials.csv", c.csv().encode())
        ran = {m: _ran(c, m) for m in c.friction}
        summary = {"ppr_version": __version__, **c.to_json(),
                   "friction_models": {m: {"class": type(ran[m].plant.friction).__name__,
                                           "stepper": ran[m].stepper,
                                           "parameters": dict(model_parameters(ran[m].plant.friction,
                                                                               c.settings.variation,
                                                                               _tables(ran[m])))}
                                       for m in c.friction}}
        atomic_write(staging / "summary.json", json.dumps(json_safe(summary), indent=2).encode())
    return target
