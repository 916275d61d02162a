"""Plant and controller files: TOML with every value's unit stated and checked.

A file written by :meth:`ppr.Plant.save` (or a controller's ``save``) looks like::

    # ppr plant file. Units: mm, s, V, N m, rad; each value's unit is in the comment beside
    # it and in [units], which ppr.Plant.load checks.
    [ppr]
    file = "plant"
    version = 1

    [plant]
    inertia = 0.00202  # J [N m s^2]
    ...
    [plant.friction]
    model = "lugre"
    stiffness_forward = 72.0  # K_s forward [N m/rad]
    ...
    [units]
    "plant.inertia" = "N m s^2"
    ...

Floats are written by ``repr``, so a save and load gives back the same bits. Loading refuses,
with an :class:`ppr.InvalidParameter` naming the key (e.g. ``plant.friction.static_forward``):
an unknown key or table, a missing value, a value of the wrong type, a unit missing from
``[units]`` or other than the one ppr reads, and a value out of its range (the same checks as
the constructors). A plant file may carry ``[assumed] keys = [...]``: the values that were not
measured but taken from a preset (:meth:`ppr.identify.Identification.save_plant` writes it);
:func:`read_plant` returns them.

The friction model is stored by name (``model``: lugre, elastoplastic, coulomb,
stiction_spring, gms, or none for no friction); a controller by ``kind`` (ppr, pid,
open_loop, variable_ppr, impulsive, anti_hunt_pid, lugre_observer_pid, dither_pid).

The format lives in ``ppr.parameter_toml``, which knows no parameter class: each class
carries its units (``_units``), its name in a file (``_kind``) and, through its type hints,
the classes of its nested tables. ``ppr.Plant.save`` / ``load`` and every controller's
``save`` / ``load`` use it directly; this module, above the classes, names them all:
:func:`load_controller` (also ``ppr.load_controller``) reads a controller of any class.
"""

from __future__ import annotations

import os
import typing
from dataclasses import dataclass
from typing import Any, Mapping, Sequence, Union

from .controllers import PID, PPR, OpenLoop, check_file_controller
from .errors import InvalidParameter
from .friction import DwellStiction, FrictionModel, FrictionVariation
from .parameter_toml import read_file, units_of, write_file
from .pid_compensators import AntiHuntPID, DitherPID, LuGreObserverPID
from .plant import Plant, Sensor
from .pulse_compensators import ImpulsiveControl, VariablePPR

__all__ = ["PlantFile", "save_plant", "read_plant", "load_plant", "save_controller", "load_controller",
           "UNITS", "FRICTION_CLASSES", "CONTROLLER_CLASSES"]

PathLike = Union[str, "os.PathLike[str]"]

#: Friction model name (``model`` in a file) -> class: the members of ``ppr.FrictionModel``.
FRICTION_CLASSES: dict[str, type] = {c._kind: c for c in typing.get_args(FrictionModel)}
#: Controller kind (``kind`` in a file) -> class.
CONTROLLER_CLASSES: dict[str, type] = {c._kind: c for c in (PPR, PID, OpenLoop, VariablePPR, ImpulsiveControl,
                                                           AntiHuntPID, LuGreObserverPID, DitherPID)}

#: Class -> the unit of each of its float fields ("1": dimensionless), from the classes'
#: ``_units``. Fields of other types (int, str, nested parameter objects) have no unit.
UNITS: dict[type, dict[str, str]] = {
    cls: units_of(cls) for cls in (Plant, Sensor, FrictionVariation, DwellStiction,
                                   *FRICTION_CLASSES.values(), *CONTROLLER_CLASSES.values())}


def save_plant(plant: Plant, path: PathLike, *, assumed: Mapping[str, str] | None = None,
               notes: Mapping[str, str] | None = None, header: Sequence[str] = ()) -> None:
    """Write ``plant`` to the TOML file ``path`` (whole or not at all).

    Parameters
    ----------
    plant : Plant
    path : str or path-like
    assumed : mapping of str to str, optional
        Dotted keys (``plant.friction.bristle_damping``) of values that were not measured ->
        where they come from; listed under ``[assumed]`` and marked ASSUMED beside the value.
    notes : mapping of str to str, optional
        Dotted key -> a comment beside the value (e.g. "identified").
    header : sequence of str
        Comment lines for the top of the file.
    """
    if not isinstance(plant, Plant):
        allowed = "a ppr.Plant"
        raise InvalidParameter(f"invalid parameter plant = {type(plant).__name__}: must be {allowed}",
                               "plant", type(plant).__name__, allowed)
    write_file("plant", plant, path, assumed=assumed, notes=notes, header=header)


def save_controller(controller: Any, path: PathLike, *, notes: Mapping[str, str] | None = None,
                    header: Sequence[str] = ()) -> None:
    """Write a built-in controller (:data:`CONTROLLER_CLASSES`) to the TOML file ``path``.

    ``notes``: dotted key (``controller.pulse_level``) -> a comment written beside the value
    (:func:`ppr.design` writes the rule that gave it).

    Raises
    ------
    InvalidParameter
        ``controller`` is not of one of these classes (naming ``controller``;
        :func:`ppr.controllers.check_file_controller`).
    """
    check_file_controller(controller)
    write_file("controller", controller, path, notes=notes, header=header)


@dataclass(frozen=True)
class PlantFile:
    """A plant file as read: the plant, and the keys its ``[assumed]`` list names."""

    plant: Plant
    assumed: tuple[str, ...]


def read_plant(path: PathLike) -> PlantFile:
    """The plant in the TOML file ``path`` and its ``[assumed]`` keys (module notes).

    Raises
    ------
    InvalidParameter
        The file cannot be read, or a key is unknown, missing, of the wrong type or unit, or
        out of range; the error names the key and the file.
    """
    plant, assumed = read_file("plant", path, (Plant,))
    return PlantFile(plant=plant, assumed=assumed)


def load_plant(path: PathLike) -> Plant:
    """The plant in the TOML file ``path`` (:func:`read_plant`; as :meth:`ppr.Plant.load`)."""
    return read_plant(path).plant


def load_controller(path: PathLike, cls: type | None = None) -> Any:
    """The controller in the TOML file ``path``; ``cls``: the class it must be (else any of
    :data:`CONTROLLER_CLASSES`). ``ppr.load_controller(path)``; ``ppr.PPR.load(path)`` is
    ``load_controller(path, ppr.PPR)``.

    Raises
    ------
    InvalidParameter
        As :func:`read_plant`, naming the key; or a controller of another class than ``cls``.
    """
    return read_file("controller", path, tuple(CONTROLLER_CLASSES.values()) if cls is None else (cls,))[0]
