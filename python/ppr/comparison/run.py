""":func:`compare`: every controller on every friction model, through the sweeps engine."""

from __future__ import annotations

import dataclasses
import time
from typing import Any, Mapping, Sequence

from ..controllers import AnyController, is_builtin, python_controller
from ..errors import InvalidParameter
from ..fidelity.robust import stochastic, with_table
from ..friction_registry import Model, model, model_of
from ..friction_registry import preset as registry_preset
from ..monte_carlo import Grid, MonteCarlo, Uniform
from ..monte_carlo import workers
from ..monte_carlo.config import CONTROLLER
from ..monte_carlo.run import _count
from ..monte_carlo.spec import _number
from ..plant import Plant
from ..presets import get as preset_plant
from ..progress import make_progress
from .entries import (CONTROLLERS, DEFAULT_FRICTION, FRICTION, FULL_TRIALS_PER_STEP, PRESET_FRICTION,
                      STEP_SIZES, VARIED_FIELDS)
from .result import Comparison, Settings

__all__ = ["compare", "sweep_of", "entry_plant", "table_fields", "short_names", "friction_name",
           "PROGRESS_LINES_EVERY", "TABLE_SEED"]

#: Seconds between the progress lines of :func:`compare` when stderr is not a terminal.
PROGRESS_LINES_EVERY = 5.0

#: What a stochastic entry's table seeds (:func:`table_fields`) are drawn
#: from in each trial, on the trial's own stream like every varied value: uniform on [0, 2**53).
#: The core's uniform draw is ``low + (high - low) k 2**-53`` with ``k`` a uniform 53-bit
#: integer (``ppr-core``'s ``random::unit``), so on [0, 2**53) it is the integer ``k`` itself,
#: a value the seed fields take (integers below 2**53); two of a full run's 1008 trials share
#: a table with a chance below 1e-10.
TABLE_SEED = Uniform(0.0, 2.0**53)


def _names(name: str, given: Sequence[str] | None, allowed: Sequence[str], empty_ok: bool) -> tuple[str, ...]:
    if given is None:
        return tuple(allowed)
    if isinstance(given, str) or not hasattr(given, "__iter__"):
        raise InvalidParameter(f"invalid parameter {name} = {given!r}: must be a sequence of names out of "
                               f"{', '.join(allowed)}", name, repr(given), ", ".join(allowed))
    out = tuple(given)
    for n in out:
        if n not in allowed:
            raise InvalidParameter(f"invalid parameter {name} = {n!r}: must be one of {', '.join(allowed)}",
                                   name, repr(n), ", ".join(allowed))
    if len(set(out)) != len(out):
        raise InvalidParameter(f"invalid parameter {name} = {given!r}: names must not repeat",
                               name, repr(given), "distinct names")
    if not out and not empty_ok:
        raise InvalidParameter(f"invalid parameter {name} = (): must name at least one of "
                               f"{', '.join(allowed)}", name, "()", ", ".join(allowed))
    return out


def short_names() -> dict[str, str]:
    """The short names of the built-in controllers, those of ``ppr simulate --controller`` and
    of sweep configs (``ppr``, ``pid``, ``p``, ``variable_ppr``, ...), to their names in
    :data:`~ppr.comparison.entries.CONTROLLERS` (``"PPR (Table 2)"``, ...): the entry whose
    controller is the same parameter object."""
    built = {name: make() for name, make in CONTROLLERS.items()}
    return {short: name for short, make in CONTROLLER.items() for name, c in built.items()
            if make() == c}


def _builtin(given: Sequence[str] | None) -> tuple[str, ...]:
    """The built-in controllers asked for, by their names in the tables: each given by that
    name or its short name (:func:`short_names`)."""
    short = short_names()
    allowed = (*CONTROLLERS, *short)
    names = _names("builtin", given, allowed, empty_ok=True) if given is not None else tuple(CONTROLLERS)
    out = tuple(short.get(n, n) for n in names)
    if len(set(out)) != len(out):
        raise InvalidParameter(f"invalid parameter builtin = {given!r}: names a controller twice",
                               "builtin", repr(given), "distinct controllers")
    return out


def _user_controllers(controllers: Mapping[str, AnyController] | None,
                      builtin: Sequence[str]) -> dict[str, AnyController]:
    if controllers is None:
        controllers = {}
    if not isinstance(controllers, Mapping):
        raise InvalidParameter(f"invalid parameter controllers = {controllers!r}: must be a mapping of "
                               "names to controllers", "controllers", repr(controllers),
                               "a mapping of names (str) to controllers")
    out = {}
    for name, controller in controllers.items():
        key = f"controllers[{name!r}]"
        if not isinstance(name, str) or not name.strip():
            raise InvalidParameter(f"invalid parameter controllers key {name!r}: must be a non-empty name",
                                   "controllers", repr(name), "a non-empty str")
        if name in CONTROLLERS:
            raise InvalidParameter(f"invalid parameter {key}: the name of a built-in controller; "
                                   "choose another", key, repr(name), f"a name other than {', '.join(CONTROLLERS)}")
        if not is_builtin(controller):
            try:
                python_controller(controller)
            except InvalidParameter as exc:
                raise InvalidParameter(f"invalid parameter {key} = {controller!r}: must be {exc.allowed}",
                                       key, repr(controller), exc.allowed) from None
        out[name] = controller
    if not out and not builtin:
        raise InvalidParameter("invalid parameter builtin = (): no controller to compare (give "
                               "controllers= or built-in names)", "builtin", "()", "at least one controller")
    return out


def _steps(steps: Sequence[float]) -> tuple[float, ...]:
    if isinstance(steps, (str, bytes)) or not hasattr(steps, "__iter__"):
        raise InvalidParameter(f"invalid parameter steps = {steps!r}: must be a sequence of step sizes (mm)",
                               "steps", repr(steps), "a non-empty sequence of numbers > 0 (mm)")
    out = tuple(_number("steps", v, "a finite number > 0 (mm)", lambda v: v > 0) for v in steps)
    if not out:
        raise InvalidParameter("invalid parameter steps = (): must not be empty", "steps", "()",
                               "a non-empty sequence of numbers > 0 (mm)")
    return out


def friction_name(plant: Plant) -> str:
    """The name of ``plant``'s friction model (:data:`ppr.friction_registry.MODELS`)."""
    return model_of(plant.friction).name


def table_fields(plant: Plant) -> tuple[str, ...]:
    """The seed fields of ``plant``'s friction that make one of its tables, as dotted names
    below ``plant.friction``: those :func:`ppr.fidelity.robust.with_table` replaces (the
    fidelity scoring's tables), ``"seed"`` (the GMS asperity stream) and ``"variation.seed"``
    (the friction field over position); found by replacing them, so the two cannot drift."""
    marked = with_table(plant, (1, 1)).friction
    base = with_table(plant, (0, 0)).friction
    fields = ("seed",) if getattr(marked, "seed", 0) != getattr(base, "seed", 0) else ()
    variation = getattr(marked, "variation", None)
    if variation is not None and variation.seed != base.variation.seed:
        fields += ("variation.seed",)
    return fields


def entry_plant(friction: str) -> tuple[Plant, Model]:
    """The plant and the friction model of the friction entry ``friction``: a model of
    :data:`~ppr.comparison.entries.FRICTION` (Table 1's plant with its ``paper()`` preset) or
    a preset of :data:`~ppr.comparison.entries.PRESET_FRICTION` (its plant,
    :func:`ppr.presets.get`, and its registry model)."""
    if friction in PRESET_FRICTION:
        return preset_plant(friction), model(registry_preset(friction).model)
    entry = model(friction)
    return dataclasses.replace(Plant.paper(), friction=entry.preset()), entry


def sweep_of(settings: Settings, controller: AnyController, friction: str) -> MonteCarlo:
    """The :class:`ppr.MonteCarlo` of one cell: ``controller`` on the friction entry named
    ``friction`` (:func:`entry_plant`; the plant of ``settings`` where it has one), every
    step in both directions (a grid, walked first) and each field of
    :data:`~ppr.comparison.entries.VARIED_FIELDS` the friction has drawn within
    +-``variation``.

    An entry of the registry whose friction is stochastic (:func:`ppr.fidelity.robust.stochastic`:
    GMS asperities, a random position field) has its tables drawn per trial: its table seeds
    (:func:`table_fields`: ``plant.friction.seed``,
    ``plant.friction.variation.seed``) are varied, drawn from :data:`TABLE_SEED` after the
    friction fields, so trial ``i`` has its own table, the same in every controller's cell and
    deterministic from ``(seed, i)`` whatever the threads and chunks, as every draw of the
    sweeps engine. A deterministic one (the four models, gms_keeps_table1,
    gms_measures_table1, gms_constant_lag) has the one table its parameters make, and its
    trials differ by the friction draws. The plant of ``settings`` (``compare(plant=...)``,
    your table) keeps its own seeds."""
    if settings.plant is not None:
        plant, entry = settings.plant, model(friction)
    else:
        plant, entry = entry_plant(friction)
    friction_model = plant.friction
    signed = [s for size in settings.steps for s in (size, -size)]
    vary: dict[str, Any] = {"reference": Grid(signed)}
    v = settings.variation
    for name in VARIED_FIELDS:
        if friction_model is None or not hasattr(friction_model, name):
            continue
        base = getattr(friction_model, name)
        vary[f"plant.friction.{name}"] = Uniform(base * (1 - v), base * (1 + v))
    if settings.plant is None and stochastic(plant):
        vary.update({f"plant.friction.{name}": TABLE_SEED for name in table_fields(plant)})
    return MonteCarlo(plant=plant, controller=controller, vary=vary, duration=settings.duration,
                      seed=settings.seed, tolerance=settings.tolerance,
                      stepper=entry.compare_stepper or "auto")


def compare(controllers: Mapping[str, AnyController] | None = None, *,
            builtin: Sequence[str] | None = None, friction: Sequence[str] | None = None,
            steps: Sequence[float] = STEP_SIZES, trials_per_step: int = FULL_TRIALS_PER_STEP,
            variation: float = 0.10, duration: float = 2.5, settled_within: float = 2.0,
            tolerance: float = 1e-3, seed: int = 0, threads: int | None = None,
            progress: Any = None, plant: Plant | None = None) -> Comparison:
    """Compare controllers on every friction model: which controller for which table.

    Each cell (a controller on a friction entry) is a Monte Carlo through the sweeps engine
    (:class:`ppr.MonteCarlo`): Table 1's motor, amplifier, screw and 1 um sensor
    (:meth:`ppr.Plant.paper`) with the model's ``paper()`` preset, or the plant of a named
    preset (:func:`ppr.presets.get`), steps from rest of every size in ``steps``, both
    directions (a grid: trial ``i`` takes signed step ``i mod (2 len(steps))``),
    ``trials_per_step`` trials each, and every friction level and stiffness
    (:data:`~ppr.comparison.entries.VARIED_FIELDS`) drawn uniformly within +-``variation`` of
    the preset's value. All cells share ``seed``: trial ``i`` gets the same step and friction
    values (relative to the preset) in every cell, so the controllers are compared on the
    same draws. A preset whose friction is random along the table (GMS asperities, a position
    field: :func:`ppr.fidelity.robust.stochastic`) has its tables drawn per trial: trial
    ``i`` draws its own table seeds from its own stream, the same in every controller's cell
    (:func:`sweep_of`).

    The default friction entries (:data:`~ppr.comparison.entries.DEFAULT_FRICTION`) are the
    four models and ``gms_constant_lag``, the preset that behaves most like the paper's table
    (4 of the claims C1-C7; the user guide's fidelity page), in the full run and in ``ppr
    compare --quick`` alike: the quick run is the full one's table at fewer trials, and with it
    the models' rows stay those of before bit for bit (still 2 trials per signed step: the 40
    cells take the minimum as the 32 did), at a quarter more trials. ``gms_constant_lag`` is
    deterministic (no asperities, no random field: its one ``variation`` part is the screw's
    periodic level, the same on every table), so its trials' tables are the friction draws,
    as for the models.

    Parameters
    ----------
    controllers : mapping of str to controller, optional
        Controllers of yours, by name, run beside the built-in ones: a ``ppr.PID`` /
        ``ppr.PPR``, an object with ``step(reference, measured) -> voltage`` or a function
        ``f(time, reference, measured) -> voltage``, as :func:`ppr.simulate` takes. One
        written in Python runs in worker processes (``threads`` of them), which get it by
        value, as :meth:`ppr.MonteCarlo.run` says: no ``if __name__ == "__main__":`` guard
        is needed; one that cannot be pickled at all is refused naming ``controller``.
    builtin : sequence of str, optional
        Which built-in controllers: names of :data:`~ppr.comparison.entries.CONTROLLERS`
        (``"PPR (Table 2)"``) or the short names of ``ppr simulate --controller`` (``ppr``,
        ``pid``, ``p``, ``variable_ppr``, ``impulsive``, ``anti_hunt_pid``,
        ``lugre_observer_pid``, ``dither_pid``; :func:`short_names`); the cells take the
        former. Default all, ``()`` none.
    friction : sequence of str, optional
        Which friction entries: names of :data:`~ppr.comparison.entries.FRICTION` (the
        registry's compared models: lugre, elastoplastic, stiction_spring, gms, each its
        ``paper()`` preset) and of :data:`~ppr.comparison.entries.PRESET_FRICTION` (presets of
        the registry: gms_keeps_levels, gms_keeps_table1, gms_measures_table1,
        gms_constant_lag); default :data:`~ppr.comparison.entries.DEFAULT_FRICTION`, the
        models and gms_constant_lag.
    steps : sequence of float
        Step magnitudes, mm, each > 0 and run in both directions; default
        :data:`~ppr.comparison.entries.STEP_SIZES`, 5 um to 0.5 mm, four per decade.
    trials_per_step : int
        Trials per signed step and cell, >= 1; default
        :data:`~ppr.comparison.entries.FULL_TRIALS_PER_STEP` (56, the full run; ``ppr compare
        --quick`` takes :func:`~ppr.comparison.entries.quick_trials_per_step` of its cells:
        :data:`~ppr.comparison.entries.QUICK_TRIAL_BUDGET` trials shared out, at least 2 per
        signed step, which the 40 cells of the 8 built-in controllers and the 5 default friction
        entries get).
    variation : float
        Relative half-width of the friction draws, in [0, 1); default 0.10 (+-10 %).
    duration : float
        Length of each run, s; default 2.5.
    settled_within : float
        A trial settles when the true position is within ``tolerance`` of the target from a
        time at most this (s, in (0, duration]) to the end of the run; default 2.0.
    tolerance : float
        The settling band, mm; default 0.001 (one sensor count).
    seed : int
        Seed of every cell's sweep, in [0, 2**64).
    threads : int, optional
        Threads of the Rust engine (the worker processes of a controller written in Python);
        default all cores. The results do not depend on it, bit for bit.
    progress : None, bool or callable
        One bar over all trials (:func:`ppr.progress.make_progress`): None, a bar on stderr
        when it is a terminal, else a line ``compare: done/total trials (share %), seconds``
        every :data:`PROGRESS_LINES_EVERY` (5) s and at the end; True / False; or
        ``f(done, total)``.
    plant : Plant, optional
        Your plant (e.g. ``ppr.Plant.load("plant.toml")`` from ``ppr identify``) instead of
        Table 1's: its own friction model is then the one model (named by its kind, e.g.
        ``"lugre"``; ``friction`` must not be given), every friction level and stiffness it
        has drawn within +-``variation`` of the plant's own values.

    Returns
    -------
    Comparison
        Its :attr:`~Comparison.cells` (the table), :attr:`~Comparison.trials` (every trial)
        and :func:`ppr.comparison.write` (markdown, HTML, CSV, JSON, figures).

    Raises
    ------
    InvalidParameter
        A bad argument, naming it, before any trial runs.
    KeyboardInterrupt
        On Ctrl-C: nothing is returned.
    Exception
        What a controller written in Python raised in a trial (see :meth:`ppr.MonteCarlo.run`).
    """
    builtin = _builtin(builtin)
    mine = _user_controllers(controllers, builtin)
    if plant is not None:
        if not isinstance(plant, Plant):
            raise InvalidParameter(f"invalid parameter plant = {plant!r}: must be a ppr.Plant", "plant",
                                   repr(plant), "a ppr.Plant or None")
        if friction is not None:
            raise InvalidParameter(f"invalid parameter friction = {friction!r}: must not be given with "
                                   "plant= (the plant's own friction model is the one compared)",
                                   "friction", repr(friction), "None when plant is given")
        models: tuple[str, ...] = (friction_name(plant),)
    else:
        models = (DEFAULT_FRICTION if friction is None
                  else _names("friction", friction, FRICTION + PRESET_FRICTION, empty_ok=False))
    duration = _number("duration", duration, "a finite number > 0 (s)", lambda v: v > 0)
    settings = Settings(
        steps=_steps(steps), trials_per_step=_count("trials_per_step", trials_per_step, 1),
        variation=_number("variation", variation, "a number in [0, 1)", lambda v: 0 <= v < 1),
        duration=duration,
        settled_within=_number("settled_within", settled_within, f"a number in (0, duration = {duration:g}] (s)",
                               lambda v: 0 < v <= duration),
        tolerance=_number("tolerance", tolerance, "a finite number > 0 (mm)", lambda v: v > 0),
        seed=seed, plant=plant)
    if threads is not None:
        threads = _count("threads", threads, 1)
    entries = {**{n: CONTROLLERS[n]() for n in builtin}, **mine}
    # every spec first: a bad one (the seed, say) fails before any trial runs
    specs = {(c, m): sweep_of(settings, entries[c], m) for c in entries for m in models}
    settings = dataclasses.replace(settings, seed=next(iter(specs.values())).seed)  # as validated
    trials = settings.trials_per_step * 2 * len(settings.steps)
    total = trials * len(specs)
    bar = make_progress(progress, total, lines_every=PROGRESS_LINES_EVERY, label="compare: ")
    start = time.perf_counter()
    if any(not is_builtin(c) for c in mine.values()) and workers.count(threads) > 1:
        for spec in specs.values():  # before any trial: every one can go to the workers
            if spec.python_controller:
                workers.ship(spec)
    results = {}
    try:
        for k, (key, spec) in enumerate(specs.items()):
            def step(done: int, _: int, offset: int = k * trials) -> None:
                if bar is not None:
                    bar(offset + done, total)
            results[key] = spec.run(trials, threads=threads, progress=step)
    finally:  # finished, failed or interrupted: the bar ends
        if bar is not None and hasattr(bar, "close"):
            bar.close()
    return Comparison.from_sweeps(settings, results, seconds=time.perf_counter() - start)
