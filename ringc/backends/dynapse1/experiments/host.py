"""The host's view of a DYNAP-SE1 board: the few operations a host computer has on it.

A host writes a configuration (each neuron's CAM entries and SRAM destinations, each core's 25
biases, the FPGA spike generators' trains) and records the spikes the chip sends back for T
seconds. That is all a host has on a real board (samna's Dynapse1Model: apply_configuration,
update_parameter_group, the FPGA spike generator's preload/start, an event sink), so every
measurement ringc takes of a chip (characterize.py) is written against this interface only:

    host.apply(configuration)          # a Placement: its neurons, cores and spike_generators
    events = host.record(duration_s, k_steps)   # SPIKE_DTYPE rows (chip, core, neuron, t_us), the
                                       # FPGA trains started at t = 0, timestamps from the start;
                                       # k_steps [(t_s, k)]: the velocity CAM slots rewritten then

Two implementations:
- `EmulatorHost`: a seeded emulated chip (backends/dynapse1/emulator), a new trial (its analog noise and
  initial membranes) at every record, as a board's runs differ;
- `SamnaHost`: a board through the bundle's loader (DIR/samna/load_on_board.py, the same file
  `ringc compile` writes): `configure` (CAM, SRAM, biases, FPGA preload) and `record`.
Neither exposes anything else to the code that measures; the emulator's true per-neuron values
stay inside it (a test runs the measurement through a host that has only these two methods)."""
from __future__ import annotations

from collections import defaultdict
from typing import Protocol

import numpy as np

from ....errors import BackendError, InputError
from ....signals import raise_if_signalled
from .. import samna_loader
from ..emulator import Chip, HostSchedule
from ..emulator.chip import SPIKE_DTYPE
from ..emulator.inputs import Train
from ..hardware.board import Board, Mismatch
from ..hardware.placement import Placement


class ChipHost(Protocol):
    """What a host can do to a chip (module docstring)."""

    board: Board
    label: str      # which chip, for the lines a command prints ("emulated chip, mismatch seed 3")
    chip: dict      # which chip, for the files it writes: {"host", "board", "mismatch_seed" (None: a board)}

    def apply(self, configuration: Placement) -> None: ...

    def record(self, duration_s: float, k_steps=()) -> np.ndarray: ...


def generator_trains(configuration: Placement) -> list[Train]:
    """The FPGA trains the configuration's spike generators play from t = 0 (their `schedule`s), as
    the bundle's loader preloads them (samna_loader.stimulus: the same ticks, the FPGA's event limit)."""
    try:
        events = samna_loader.stimulus(configuration.document)
    except ValueError as exc:
        raise InputError(f"spike generators: {exc}") from None
    times = defaultdict(list)
    for time_s, generator in events:
        times[generator["id"]].append(time_s)
    return [Train(g, np.asarray(t)) for g, t in times.items()]


def record_each(host: ChipHost, configurations: list[Placement], duration_s: float, progress=None,
                k_steps_each=None) -> list[np.ndarray]:
    """Each configuration applied and recorded for duration_s (with k_steps_each[j] its k(t)): by the
    host's own record_each where it has one (the emulator: every core at once), else one after
    another (a board); progress(1) per record."""
    steps = k_steps_each or [()] * len(configurations)
    batch = getattr(host, "record_each", None)
    if batch is not None:
        out = batch(configurations, duration_s, steps)
        if progress is not None:
            progress(len(out))
        return out
    out = []
    for configuration, k_steps in zip(configurations, steps):
        host.apply(configuration)
        out.append(host.record(duration_s, k_steps))
        if progress is not None:
            progress(1)
    return out


def events_array(rows) -> np.ndarray:
    """(chip, core, neuron, t_us) tuples -> SPIKE_DTYPE rows in time order."""
    out = np.zeros(len(rows), dtype=SPIKE_DTYPE)
    if len(rows):
        table = np.asarray(rows, dtype=np.int64).reshape(-1, 4)
        out["chip"], out["core"], out["neuron"], out["t_us"] = table.T
    return out[np.argsort(out["t_us"], kind="stable")]


class EmulatorHost:
    """An emulated chip (mismatch seed `mismatch_seed` of `board`) behind the host interface; each
    record is a new trial: noise seed first_trial, first_trial + 1, ... and random initial membranes."""

    def __init__(self, board: Board, mismatch_seed: int, mismatch: Mismatch | float | None = None,
                 first_trial: int = 0):
        self.board = board
        self.mismatch_seed, self.mismatch = mismatch_seed, mismatch
        self.label = f"emulated chip, mismatch seed {mismatch_seed}"
        self.chip = {"host": "emulator", "board": board.name, "mismatch_seed": int(mismatch_seed)}
        self.trial = first_trial
        self._chip: Chip | None = None
        self._trains: list[Train] = []

    def _on_this_chip(self, configuration: Placement) -> Placement:
        """The configuration as this chip runs it: the host's board is the chip's physics (its bias
        factors, mismatch and noise), whatever board the configuration was compiled for, as a real
        chip runs what the host writes by its own currents."""
        if configuration.board == self.board:
            return configuration
        return Placement(configuration.document, self.board)

    def apply(self, configuration: Placement) -> None:
        self._chip = Chip(self._on_this_chip(configuration), self.mismatch_seed, self.mismatch)
        self._trains = generator_trains(configuration)

    def record(self, duration_s: float, k_steps=()) -> np.ndarray:
        if self._chip is None:
            raise BackendError("record before apply: the host has no configuration on the chip")
        run = self._chip.run(duration_s, HostSchedule(list(k_steps), self._trains), init_seed=self.trial,
                             noise_seed=self.trial)
        self.trial += 1
        return run.events

    def record_each(self, configurations: list[Placement], duration_s: float, k_steps_each=None) -> list[np.ndarray]:
        """What apply + record of each configuration in turn gives (the same trials, so the same
        spikes), the runs spread over every core (threads: the step loop releases the GIL). A
        board cannot do this; record_each() below falls back to one after another there."""
        from concurrent.futures import ThreadPoolExecutor

        from .protocols import THREADS

        first, self.trial = self.trial, self.trial + len(configurations)

        steps = k_steps_each or [()] * len(configurations)

        def one(j: int) -> np.ndarray:
            raise_if_signalled()       # a signal: the queued records end at once, not after building their chips
            chip = Chip(self._on_this_chip(configurations[j]), self.mismatch_seed, self.mismatch)
            schedule = HostSchedule(list(steps[j]), generator_trains(configurations[j]))
            return chip.run(duration_s, schedule, init_seed=first + j, noise_seed=first + j).events

        with ThreadPoolExecutor(max_workers=max(1, min(THREADS, len(configurations)))) as pool:
            out = list(pool.map(one, range(len(configurations))))
        if configurations:      # the chip holds the last configuration, as after apply + record
            self._chip, self._trains = Chip(self._on_this_chip(configurations[-1]), self.mismatch_seed, self.mismatch), \
                generator_trains(configurations[-1])
        return out


class SamnaHost:
    """A board through the bundle's loader module (load_on_board.py, imported by the caller) and
    the samna model it opened: apply = loader.configure (one configuration with CAM, SRAM and biases,
    the biases sent again, the FPGA preloaded); record = loader.record (the FPGA started, the placed
    neurons' spikes for duration_s)."""

    def __init__(self, loader, model, board: Board, label: str = "board through samna"):
        self.loader, self.model, self.board, self.label = loader, model, board, label
        self.chip = {"host": "samna", "board": board.name, "mismatch_seed": None}
        self._state = None

    def apply(self, configuration: Placement) -> None:
        try:
            self._state = self.loader.configure(self.model, configuration.document)
        except (RuntimeError, ValueError, IndexError) as exc:
            raise BackendError(f"samna: {exc}") from None

    def record(self, duration_s: float, k_steps=()) -> np.ndarray:
        if self._state is None:
            raise BackendError("record before apply: the host has no configuration on the board")
        try:
            return events_array(self.loader.record(self.model, self._state, duration_s, k_steps=list(k_steps)))
        except (RuntimeError, ValueError, IndexError, OSError) as exc:
            raise BackendError(f"samna: recording failed: {exc}") from None


def bundle_loader(placement_path):
    """The loader module `ringc compile` wrote beside placement_path (DIR/samna/load_on_board.py),
    imported; a clear error when samna does not import or the loader is missing."""
    import importlib.util
    from pathlib import Path

    try:
        import samna  # noqa: F401
    except ImportError:
        raise InputError("--board samna: samna is not importable here (SynSense's wheels install from their own "
                         "index; `pip install samna` from PyPI gives a stub); use --board emulator") from None
    loader_path = Path(placement_path).parent / "samna" / "load_on_board.py"
    if not loader_path.is_file():
        raise InputError(f"--board samna: expected {loader_path} (written by `ringc compile --target dynapse1`)")
    spec = importlib.util.spec_from_file_location("load_on_board", loader_path)
    loader = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(loader)
    return loader


def samna_host(placement_path, board: Board) -> SamnaHost:
    """The board samna finds, through the bundle's loader beside placement_path (bundle_loader), or
    with no placement file ringc's own copy of it (samna_loader.py: the file every bundle holds)."""
    if placement_path is None:
        try:
            import samna  # noqa: F401
        except ImportError:
            raise InputError("--board samna: samna is not importable here (SynSense's wheels install from their own "
                             "index; `pip install samna` from PyPI gives a stub); use --board emulator") from None
        loader = samna_loader
    else:
        loader = bundle_loader(placement_path)
    try:
        model = loader.open_board()
    except (RuntimeError, ValueError, IndexError, OSError) as exc:
        raise BackendError(f"--board samna: {exc}") from None
    return SamnaHost(loader, model, board)
