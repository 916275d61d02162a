"""The cost of a controller written in Python (issue 13): per-sample overhead, us.

    python benches/python_controller.py [--repeats N]

Runs the 2 s step of ``ppr.Plant.paper()`` (+0.1 mm, 250 Hz, 10 us sub-step: 501 samples)
with ``ppr.PID(kp=1.0)`` (the Rust controller) and with the trivial Python P controller
``lambda t, r, y: 1.0 * (r - y)``, which gives the same bits; alternating, ``--repeats``
each (default 30), medians. There the plant's 200 000 sub-steps (~20 ms) drown the
controller's cost in the machine's noise, so the same pair also runs on a light plant where
the controller dominates: no friction, 1 kHz, a 1 ms sub-step (one per sample), 20 s
(20 001 samples). The callback's own time is measured as a Python loop calling it with
floats, less the same loop without the call. The overhead per sample is then

    (python run - PID run) / samples - callback's own time,

what the binding adds around each call (argument floats, the call, the result's check, the
signal check, the note machinery). The issue's target: at most 2 us per sample.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time

import ppr


def p_controller(t: float, r: float, y: float) -> float:
    """The Python P controller, ``K_p = 1`` V/mm."""
    return 1.0 * (r - y)


def _timed(f, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _callback_own_time(samples: int, repeats: int) -> float:
    """Seconds per call of ``p_controller`` from a Python loop, the loop itself excluded."""
    args = [(k * 0.004, 0.1, 1e-3 * k) for k in range(samples)]

    def calls() -> None:
        for t, r, y in args:
            p_controller(t, r, y)

    def loop() -> None:
        for t, r, y in args:
            pass

    return max(0.0, (_timed(calls, repeats) - _timed(loop, repeats)) / samples)


def _pair(title: str, plant: ppr.Plant, repeats: int, **run: float) -> None:
    def go(controller):
        return lambda: ppr.simulate(plant, controller, reference=0.1, **run)

    samples = len(go(ppr.PID(kp=1.0))().time)
    rust, python = [], []
    for _ in range(repeats):
        rust.append(_timed(go(ppr.PID(kp=1.0)), 1))
        python.append(_timed(go(p_controller), 1))
    t_rust, t_python = statistics.median(rust), statistics.median(python)
    own = _callback_own_time(samples, repeats)
    extra = (t_python - t_rust) / samples
    print(f"{title}: {samples} samples, {repeats} runs each, medians")
    print(f"  ppr.PID(kp=1.0)          {t_rust * 1e3:8.3f} ms")
    print(f"  Python P controller      {t_python * 1e3:8.3f} ms")
    print(f"  extra per sample         {extra * 1e6:8.3f} us")
    print(f"  callback's own time      {own * 1e6:8.3f} us per call")
    print(f"  overhead per sample      {(extra - own) * 1e6:8.3f} us (target <= 2 us)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=30)
    args = parser.parse_args()
    plant = ppr.Plant.paper()
    _pair("2 s step, paper plant", plant, args.repeats, duration=2.0)
    light = dataclasses.replace(plant, friction=None)
    _pair("20 s, no friction, 1 kHz, 1 ms sub-step", light, args.repeats, duration=20.0,
          sample_rate=1000.0, substep=1e-3)


if __name__ == "__main__":
    main()
