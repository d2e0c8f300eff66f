"""A chip's measured profile (`ringc probe`'s probe.json) and the mismatch-aware choice of
physical neurons it allows.

Frozen mismatch makes some neurons fire far more than others under the same biases; a bump
then sits on the most excitable ones. With a profile (each neuron's rate alone at its core's
DC), the placer takes, in every core, the neurons whose rate is nearest the core's median
first (silent and unmeasured ones last), then deals the neurons of each core's populations
in snake order of rate, so every population's summed rate is about the same."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ...errors import DataFileError, Problem

Address = tuple[int, int, int]
MAX_PROFILE_BYTES = 64 * 2**20
FORMAT, VERSION = "ringc.dynapse1.probe", 1
MAX_RATE_HZ = 2000.0      # emulator.probe.MAX_RATE_HZ: a probe refuses to count more (its spike buffer)
FIELD_LIMITS = {"chip": 15, "core": 3, "neuron": 255}     # the address fields' widths (4, 2 and 8 bits)


def _is_int(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _is_rate(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value) \
        and 0 <= value <= MAX_RATE_HZ


def _limits(board) -> tuple[set[int], int, int]:
    """(chip ids, cores per chip, neurons per core) of `board`, or the address fields' widths."""
    if board is None:
        return set(range(FIELD_LIMITS["chip"] + 1)), FIELD_LIMITS["core"] + 1, FIELD_LIMITS["neuron"] + 1
    return {c.id for c in board.chips}, board.cores_per_chip, board.neurons_per_core


def _neuron_problem(record, chips: set[int], cores: int, neurons: int, board_name: str) -> str | None:
    """Why one `neurons[i]` entry is not a neuron of this board measured alone, or None."""
    if not isinstance(record, dict):
        return f"expected {{chip, core, neuron, rate_hz}} (got {type(record).__name__})"
    for key in ("chip", "core", "neuron", "rate_hz"):
        if key not in record:
            return f"expected {{chip, core, neuron, rate_hz}} (missing {key})"
    for key in ("chip", "core", "neuron"):
        if not _is_int(record[key]) or record[key] < 0:
            return f"{key}: expected an integer >= 0 (got {record[key]!r:.40})"
    if record["chip"] not in chips:
        return f"chip: expected a chip of {board_name} ({', '.join(map(str, sorted(chips)))}; got {record['chip']})"
    if record["core"] >= cores:
        return f"core: expected a core 0..{cores - 1} of {board_name} (got {record['core']})"
    if record["neuron"] >= neurons:
        return f"neuron: expected a neuron 0..{neurons - 1} of a core (got {record['neuron']})"
    for key in ("rate_hz", "rate_low_hz"):
        if key in record and not _is_rate(record[key]):
            return f"{key}: expected a rate in Hz, a number 0..{MAX_RATE_HZ:g} (got {record[key]!r:.40})"
    return None


def _probed_cores(data: dict, fail) -> set[tuple[int, int]] | None:
    """The (chip, core) pairs the probe says it measured (its `cores` list), or None when absent."""
    listed = data.get("cores")
    if listed is None:
        return None
    if not isinstance(listed, list) or not all(isinstance(c, dict) and _is_int(c.get("chip")) and _is_int(c.get("core"))
                                               for c in listed):
        raise fail("cores", "expected a list of {chip, core, ...} (what `ringc probe` writes)")
    return {(c["chip"], c["core"]) for c in listed}


def load_profile(path: str | Path, board=None) -> tuple[dict[Address, float], int | None]:
    """((chip, core, neuron) -> rate_hz, the mismatch seed it was measured on) from a probe.json;
    errors name the file and the entry. Refused: a file that is not `ringc probe`'s format or version,
    a neuron twice, one that is not on `board` (with no board: outside the address fields), one of a
    core the probe does not list, a rate that is not a finite number 0..MAX_RATE_HZ (NaN, inf,
    negative, text), a mismatch seed that is not an integer >= 0."""
    from ...readers import read_json

    file = str(path)

    def fail(where: str, message: str):
        return DataFileError([Problem(file, None, None, where, message)])

    data = read_json(path, "a probe profile", MAX_PROFILE_BYTES, DataFileError)
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise DataFileError([Problem(file, 1, 1, "format", f"expected a {FORMAT!r} file (what `ringc probe` writes)")])
    if data.get("version", VERSION) != VERSION:
        raise fail("version", f"expected version {VERSION} (got {data.get('version')!r:.40})")
    seed = data.get("mismatch_seed")
    if seed is not None and not (_is_int(seed) and 0 <= seed < 2**32):
        raise fail("mismatch_seed", f"expected the chip's mismatch seed, an integer 0..2^32-1 (got {seed!r:.40})")
    neurons = data.get("neurons")
    if not isinstance(neurons, list) or not neurons:
        raise fail("neurons", "expected a non-empty list of neurons")
    chips, cores, per_core = _limits(board)
    board_name = f"board {board.name!r}" if board is not None else "a DYNAP-SE1 board"
    probed = _probed_cores(data, fail)
    out: dict[Address, float] = {}
    for i, n in enumerate(neurons):
        problem = _neuron_problem(n, chips, cores, per_core, board_name)
        if problem is None and probed is not None and (n["chip"], n["core"]) not in probed:
            problem = f"expected a neuron of a core the probe lists in `cores` (C{n['chip']}c{n['core']} is not)"
        address = None if problem else (n["chip"], n["core"], n["neuron"])
        if address in out:
            problem = f"expected each neuron once (C{address[0]}c{address[1]}n{address[2]} is listed again)"
        if problem:
            raise fail(f"neurons[{i}]", problem)
        out[address] = float(n["rate_hz"])
    return out, seed


def typical_first(ids: list[int], chip: int, core: int, profile: dict[Address, float]) -> list[int]:
    """The core's free neuron ids, those with a rate nearest the core's median first (measured
    silent neurons and unmeasured ones last, in id order)."""
    rates = [profile[chip, core, n] for n in ids if profile.get((chip, core, n), 0.0) > 0]
    if not rates:
        return list(ids)
    median = float(np.median(rates))

    def key(n: int):
        rate = profile.get((chip, core, n), 0.0)
        return (rate <= 0, abs(rate - median) if rate > 0 else 0.0, n)

    return sorted(ids, key=key)


def deal_by_rate(ids_by_population: dict[int, list[int]], chip: int, core: int,
                 profile: dict[Address, float]) -> dict[int, list[int]]:
    """The same neurons (m per population), re-dealt to the same populations in snake order of
    rate: fastest to the first population, the next to the second, ..., back again, so the
    populations' summed rates are balanced."""
    pops = sorted(ids_by_population)
    pool = sorted((n for p in pops for n in ids_by_population[p]), key=lambda n: (-profile.get((chip, core, n), 0.0), n))
    out: dict[int, list[int]] = {p: [] for p in pops}
    for k, n in enumerate(pool):
        lap, at = divmod(k, len(pops))
        out[pops[at] if lap % 2 == 0 else pops[len(pops) - 1 - at]].append(n)
    return {p: sorted(v) for p, v in out.items()}


def selection_cv(rates: list[float]) -> float | None:
    mean = float(np.mean(rates)) if rates else 0.0
    return float(np.std(rates) / mean) if mean > 0 else None
