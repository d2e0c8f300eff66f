"""What a command will cost, estimated before it starts, and refused over a limit.

The figures are rough models fitted on this project's reference machine (2 cores,
numpy code generation; `ringc run` of N = 120 / 480 / 1500 for 3 s: 2.8 / 3.6 /
9.3 s wall, 0.17 / 0.19 / 0.40 GB), not promises: their job is to stop a typo
(`neurons: 100000`, `duration: 1e6 s`, `--trials 1e6`) before it eats the machine
or the afternoon, with the numbers and the option that raises the limit.

Limits: `--max-memory-gb` / RINGC_MAX_MEMORY_GB (default 8) and `--max-hours` /
RINGC_MAX_HOURS (default 4)."""
from __future__ import annotations

import os
from dataclasses import dataclass

from .errors import ResourceError

BYTES_PER_DENSE_WEIGHT = 3 * 8 * 2          # W_sym, W_asym_pos, W_asym_neg (float64), and a temporary each
BYTES_PER_BRIAN2_SYNAPSE = 110             # measured: (0.40 - 0.17) GB / (1500^2 - 120^2) synapses
BRIAN2_BASE_BYTES = 170e6
BRIAN2_WALL_S_PER_SIM_S = 0.42             # the fixed cost of a time step (numpy codegen, dt 0.1 ms)
BRIAN2_BUILD_S = 1.0                       # building the network of one run (12 s neck run: 7.5 s wall incl. start-up)
BRIAN2_WALL_S_PER_SIM_S_PER_SYNAPSE = 1e-6
EMULATOR_WALL_S_PER_SIM_S = 0.006
EMULATOR_WALL_S_PER_NEURON_SIM_S = 5.5e-5  # full 4-chip board: 4.4 emulated s per wall s (benchmarks/emulator_speed.py)


RANGES = {"memory_gb": (0.01, 1e6, "RINGC_MAX_MEMORY_GB", "GiB", 8.0), "hours": (1e-4, 1e5, "RINGC_MAX_HOURS", "hours", 4.0)}
"""The limits' ranges: the same for the environment and the command line (--max-memory-gb, --max-hours)."""


def limit_value(name: str, text: str, origin: str) -> float:
    """A limit from text, refused (InputError, exit 2) outside its range or not a finite number."""
    import math

    from .errors import InputError

    low, high, _, unit, _ = RANGES[name]
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not (math.isfinite(value) and low <= value <= high):
        raise InputError(f"{origin}: expected {unit}, a number from {low:g} to {high:g} (got {text!r})")
    return value


def _from_environment(name: str) -> float | None:
    """The environment's limit, or None (its default) when unset; a bad value is kept for check() to
    refuse with the variable's name (an import must not fail)."""
    variable = RANGES[name][2]
    return None if os.environ.get(variable) is None else os.environ[variable]


@dataclass
class Limits:
    memory_gb: float | str | None = None          # None: the environment's, else the default
    hours: float | str | None = None

    def resolved(self) -> "Limits":
        """The limits to apply: given values, else RINGC_MAX_* (range-checked like the options), else defaults."""
        out = {}
        for name, (_, _, variable, _, default) in RANGES.items():
            given = getattr(self, name)
            if given is None:
                given = _from_environment(name)
                out[name] = default if given is None else limit_value(name, given, variable)
            else:
                out[name] = float(given)
        return Limits(**out)


LIMITS = Limits()


@dataclass(frozen=True)
class Cost:
    what: str
    memory_bytes: float
    wall_s: float


def dense_ir(neurons: int) -> Cost:
    return Cost(f"the {neurons}-neuron ring's {neurons}x{neurons} weight matrices",
                BYTES_PER_DENSE_WEIGHT * float(neurons) ** 2, 0.0)


def dense_irs(sizes: list[int]) -> Cost:
    """Every ring's weight matrices of a network (a robot's joints are held at once)."""
    if len(sizes) == 1:
        return dense_ir(sizes[0])
    return Cost(f"the weight matrices of {len(sizes)} rings ({'+'.join(map(str, sizes))} neurons)",
                sum(BYTES_PER_DENSE_WEIGHT * float(n) ** 2 for n in sizes), 0.0)


def velocity_samples(duration_s: float, step_s: float = 1e-3) -> Cost:
    """The velocity input is held on a 1 ms grid over the whole run (a few copies of it)."""
    return Cost(f"the {duration_s:g} s velocity input", 4 * 8 * duration_s / step_s, 0.0)


def brian2_run(neurons: int, duration_s: float, dt_s: float = 1e-4, runs: int = 1, workers: int = 1,
               synapses: float | None = None) -> Cost:
    """synapses: the network's count (default neurons^2: one all-to-all ring; a batch of rings
    has the sum of its rings' squares)."""
    synapses = float(neurons) ** 2 if synapses is None else float(synapses)
    per_run = BRIAN2_BUILD_S + duration_s * (1e-4 / dt_s) * (BRIAN2_WALL_S_PER_SIM_S
                                                            + BRIAN2_WALL_S_PER_SIM_S_PER_SYNAPSE * synapses)
    memory = (BRIAN2_BASE_BYTES + BYTES_PER_BRIAN2_SYNAPSE * synapses + 16 * 0.25 * neurons * 100 * duration_s) \
        * min(workers, runs)
    what = f"{runs} Brian2 run{'s' if runs > 1 else ''} of {duration_s:g} s with {neurons} neurons"
    return Cost(what, memory, per_run * runs / max(1, min(workers, runs)))


def emulator_runs(neurons: int, duration_s: float, runs: int = 1) -> Cost:
    per_run = duration_s * (EMULATOR_WALL_S_PER_SIM_S + EMULATOR_WALL_S_PER_NEURON_SIM_S * neurons)
    memory = 200e6 + 64 * 100 * neurons + 16 * 0.25 * neurons * 100 * duration_s
    return Cost(f"{runs} emulator run{'s' if runs > 1 else ''} of {duration_s:g} s with {neurons} chip neurons",
                memory, per_run * runs)


TRAJECTORY_WALL_S_PER_SIM_S = {"mujoco": 0.0067 + 0.012, "numpy": 0.0004 + 0.012}   # generate + two CSVs (measured)
TRAJECTORY_BYTES_PER_SIM_S = 1000 * (5 * 8 + 2 * 40)       # 1 ms rows: five arrays and the CSV text


def trajectory(duration_s: float, source: str = "mujoco") -> Cost:
    """`ringc trajectory`: a 1 ms trajectory generated, then written as two CSVs."""
    per_s = TRAJECTORY_WALL_S_PER_SIM_S.get(source, TRAJECTORY_WALL_S_PER_SIM_S["mujoco"])
    return Cost(f"a {duration_s:g} s trajectory (1 ms rows, two CSV files)", TRAJECTORY_BYTES_PER_SIM_S * duration_s,
                per_s * duration_s)


def in_parallel(what: str, runs: list[Cost], workers: int) -> Cost:
    """Runs spread over `workers` processes: each holds one run's memory, the wall time divides."""
    parallel = max(1, min(workers, len(runs)))
    return Cost(what, max(r.memory_bytes for r in runs) * parallel, sum(r.wall_s for r in runs) / parallel)


def _human_time(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    if seconds < 2 * 86400:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.0f} days"


def check(cost: Cost, limits: Limits | None = None) -> Cost:
    """Raise ResourceError (exit 2) if `cost` is over a limit; say how to raise it."""
    limits = (limits or LIMITS).resolved()
    problems = []
    if cost.memory_bytes > limits.memory_gb * 2**30:
        problems.append(f"about {cost.memory_bytes / 2**30:.3g} GiB of memory (limit {limits.memory_gb:g} GiB: "
                        "raise it with --max-memory-gb or RINGC_MAX_MEMORY_GB)")
    if cost.wall_s > limits.hours * 3600:
        problems.append(f"about {_human_time(cost.wall_s)} (limit {limits.hours:g} h: raise it with --max-hours "
                        "or RINGC_MAX_HOURS)")
    if problems:
        raise ResourceError(f"{cost.what} would take " + " and ".join(problems))
    return cost
