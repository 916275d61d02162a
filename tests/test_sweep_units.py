"""Every field a sweep can vary has a unit in its columns (``ppr.monte_carlo.paths.UNITS``)."""

from __future__ import annotations

import ppr
from ppr.monte_carlo.paths import UNITS, unit
from ppr.parameter_files import UNITS as FILE_UNITS


def test_every_float_field_of_a_parameter_class_has_a_sweep_unit():
    """The classes carry their units (``_units``, the plant and controller files'); a field
    with one must have one in a sweep too. OpenLoop's voltages are a sequence, not a path."""
    fields = {(cls.__name__, name) for cls, units in FILE_UNITS.items() for name in units}
    missing = sorted((c, f) for c, f in fields if f not in UNITS and (c, f) != ("OpenLoop", "voltages"))
    assert missing == []


def test_the_gms_fields_have_their_units():
    assert unit("plant.friction.attraction") == "N m/s"
    for name in ("stribeck_shape", "spread", "asperity_spread"):
        assert unit(f"plant.friction.{name}") == "1", name
    assert ppr.GMS.paper()._units["attraction"] == "N m/s"  # the same unit as the file's
