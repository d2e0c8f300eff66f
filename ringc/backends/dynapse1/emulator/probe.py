"""Chip bring-up: every neuron's firing rate alone, under its core's biases.

What a host does first on a real board: with no recurrent input (no CAM entry written,
or all synapses silenced), raise each core's DC input and count each neuron's spikes for
a few seconds, once at the DC level and once at a lower one (0.6 x DC): the spread of the
rates is the chip's mismatch as it shows in the neurons that will carry the bump. On the
emulator this runs each physical neuron with its own frozen mismatch and analog noise and
no deliveries (`probe`). `rate_estimate_hz` is the same measurement without noise from the
soma equation (kernel.py) by quadrature, cheap enough for `ringc check` to print the rate
CV the board's `mismatch:` CVs compound to (`core_rate_cv`)."""
from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np

from ....errors import InputError, Interrupted
from ....signals import signal_received
from ..hardware.board import Board
from ..hardware.placement import Placement
from .dpi import soma_log_rate
from .params import NeuronParams, pack, params_at, pulse_slots

SETTLE_S = 0.2          # rates are counted after the first 0.2 s (the membrane leaves its reset state)
LOW_LEVEL = 0.6         # the second DC level, as a fraction of the core's
MAX_RATE_HZ = 2000.0    # spike buffer per neuron (the stock refractory bias allows about 250 Hz)


def rate_estimate_hz(p: NeuronParams, points: int = 4000, chunk: int = 256) -> np.ndarray:
    """Noise-free rate of each neuron under its constant input Idc: 1 / (t_ref + T), T the time the
    soma takes from Ireset to Ispkthr, T = integral of d(ln I) / (d(ln I)/dt) (kernel.py's soma with
    the idle synapses at Io: input Idc + Io, shunt Io; adaptation is left out, so a core with
    IF_AHW_P > 0 fires slower than this); 0 where d(ln I)/dt <= 0 on the way. In chunks of neurons
    (memory: points x chunk per array)."""
    n = len(p.itau_mem)
    out = np.zeros(n)
    gain, th, norm = p.feedback
    frac = np.linspace(0.0, 1.0, points)[:, None]
    for lo in range(0, n, chunk):
        part = slice(lo, min(n, lo + chunk))
        log_i = np.log(p.ireset) + frac * (np.log(p.ispkthr[part]) - np.log(p.ireset))[None, :]
        im = np.exp(log_i)
        ia = gain / (1.0 + np.exp(-(im - th) / norm))
        rate_log = soma_log_rate(im, p.tau_mem_s[part][None, :], p.itau_mem[part][None, :],
                                 p.gain_ratio[part][None, :], p.idc[part][None, :] + p.io, p.io, ia)
        firing = np.all(rate_log > 0, axis=0)
        integrand = 1.0 / np.where(rate_log > 0, rate_log, np.inf)
        climb_s = np.sum(0.5 * (integrand[1:] + integrand[:-1]) * np.diff(log_i, axis=0), axis=0)
        period_s = climb_s + p.refractory_steps[part] * p.dt_s
        out[part] = np.where(firing, 1.0 / np.maximum(period_s, 1e-12), 0.0)
    return out


def rate_cv(rates_hz: np.ndarray) -> float | None:
    """SD / mean of the rates (silent neurons count as 0); None when every neuron is silent."""
    mean = float(np.mean(rates_hz)) if len(rates_hz) else 0.0
    return float(np.std(rates_hz) / mean) if mean > 0 else None


def board_addresses(board: Board, cores: list[tuple[int, int]] | None = None) -> list[tuple[int, int, int]]:
    cores = cores if cores is not None else [(c.id, k) for c in board.chips for k in range(board.cores_per_chip)]
    return [(chip, core, n) for chip, core in cores for n in range(board.neurons_per_core)]


def core_rate_cv(board: Board, biases: dict, seed: int = 0) -> dict:
    """The noise-free rate spread a core's biases give under the board's mismatch: every physical
    neuron of the board's first chip (mismatch seed `seed`) run alone under these biases."""
    addresses = board_addresses(board, [(board.chips[0].id, k) for k in range(board.cores_per_chip)])
    rates = rate_estimate_hz(params_at(board, addresses, [biases] * len(addresses), seed), points=1000)
    return {"neurons": len(rates), "rate_cv": rate_cv(rates), "median_rate_hz": float(np.median(rates)),
            "silent_fraction": float(np.mean(rates == 0))}


@dataclass
class ProbeResult:
    mismatch_seed: int
    duration_s: float
    cores: list[dict]          # per probed core: address, where its biases come from, DC, rate statistics
    neurons: list[dict]        # per neuron: chip, core, neuron, rate_hz, rate_low_hz

    def as_dict(self) -> dict:
        return {"format": "ringc.dynapse1.probe", "version": 1, "mismatch_seed": self.mismatch_seed,
                "duration_s": self.duration_s, "settle_s": SETTLE_S, "low_level": LOW_LEVEL,
                "cores": self.cores, "neurons": self.neurons}


def probe_cores(placement: Placement, which: str = "used") -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """[(core, the core whose biases it runs)]: `used` = the placement's configured cores with their own
    biases; `all` = every core of the chips it uses, an unconfigured one under the biases of the
    configured core holding the most neurons (the ring's: where a host would move it)."""
    configured = [(c["chip"], c["core"]) for c in placement.cores]
    if which == "used" or not configured:
        return [(c, c) for c in configured]
    counts = {c: 0 for c in configured}
    for r in placement.neurons:
        if (r["chip"], r["core"]) in counts:
            counts[r["chip"], r["core"]] += 1
    main_core = max(configured, key=lambda c: (counts[c], -configured.index(c)))
    chips = sorted({chip for chip, _ in configured})
    return [((chip, k), (chip, k) if (chip, k) in counts else main_core)
            for chip in chips for k in range(placement.board.cores_per_chip)]


def probe_steps(duration_s: float, dt_s: float = 1e-4) -> int:
    """The progress total of probe(): both levels' time steps."""
    return 2 * int(round(duration_s / dt_s))


def probe(placement: Placement, mismatch_seed: int = 0, which: str = "used", duration_s: float = 2.0,
          dc: tuple[int, int] | None = None, noise_seed: int = 0, progress=None) -> ProbeResult:
    """Emulate every neuron of the probed cores alone (no deliveries) for duration_s at its core's
    IF_DC_P (or `dc` for every core) and at LOW_LEVEL of that current; rates after SETTLE_S.
    progress(steps): called as each level advances (probe_steps() in all)."""
    if not duration_s > SETTLE_S:
        raise InputError(f"a probe must last longer than its {SETTLE_S:g} s settling time (got {duration_s:g} s)")

    board = placement.board
    biases_of = {(c["chip"], c["core"]): c["biases"] for c in placement.cores}
    plan = probe_cores(placement, which)
    core_biases = {}
    for core, source in plan:
        b = dict(biases_of[source])
        if dc is not None:
            b["IF_DC_P"] = list(dc)
        core_biases[core] = b
    addresses = board_addresses(board, [core for core, _ in plan])
    p = params_at(board, addresses, [core_biases[a[0], a[1]] for a in addresses], mismatch_seed)
    n = len(addresses)
    neuron, synapse, constants = pack(p)
    steps = int(round(duration_s / p.dt_s))
    counts = np.concatenate(_level_counts(neuron, synapse, constants, p, board, steps, duration_s, noise_seed,
                                          progress))
    rates = counts / (duration_s - SETTLE_S)
    rate, rate_low = rates[:n], rates[n:]
    estimate = rate_estimate_hz(p)
    neurons = [{"chip": a[0], "core": a[1], "neuron": a[2], "rate_hz": float(rate[i]), "rate_low_hz": float(rate_low[i])}
               for i, a in enumerate(addresses)]
    cores = []
    per_core = board.neurons_per_core
    for j, (core, source) in enumerate(plan):
        mine = slice(j * per_core, (j + 1) * per_core)
        cores.append({"chip": core[0], "core": core[1], "biases_from": {"chip": source[0], "core": source[1]},
                      "dc": list(core_biases[core]["IF_DC_P"]), "rate_cv": rate_cv(rate[mine]),
                      "rate_low_cv": rate_cv(rate_low[mine]), "median_rate_hz": float(np.median(rate[mine])),
                      "median_rate_low_hz": float(np.median(rate_low[mine])),
                      "silent_fraction": float(np.mean(rate[mine] == 0)),
                      "noise_free_rate_cv": rate_cv(estimate[mine])})
    return ProbeResult(mismatch_seed, duration_s, cores, neurons)


def _level_counts(neuron, synapse, constants, p, board: Board, steps: int, duration_s: float,
                  noise_seed: int, progress=None) -> list[np.ndarray]:
    """Spikes per neuron after SETTLE_S at the core's DC and at LOW_LEVEL of it: one run per level
    (level j's analog noise from generator noise_seed + j), the two on two threads (the step loop
    releases the GIL)."""
    from concurrent.futures import ThreadPoolExecutor

    from .chip import PIECE_STEPS, new_state
    from .kernel import IDC, run_segment, seeded_noise

    n = neuron.shape[1]
    empty = np.zeros(0, dtype=np.int64)
    deliveries = (np.zeros(n + 1, dtype=np.int64), empty, empty, empty)
    capacity = int(n * duration_s * MAX_RATE_HZ) + 16

    lock = threading.Lock()

    def level(j: int) -> np.ndarray:
        at_level = neuron.copy()
        at_level[IDC] *= (1.0, LOW_LEVEL)[j]
        soma, isyn, queued, counters = new_state(n, p.io, pulse_slots(p))
        outputs = (np.zeros(capacity, dtype=np.int64), np.zeros(capacity, dtype=np.int64))
        noise, n_out = seeded_noise([noise_seed + j], n), 0
        for first in range(0, steps, PIECE_STEPS):     # the state (and the noise) carry over: one run in pieces
            chunk = min(PIECE_STEPS, steps - first)
            n_out = run_segment(chunk, first, p.dt_s, noise, board.layout.membrane_noise_A, soma, isyn, queued,
                                counters, at_level, synapse, constants, deliveries, (empty, empty), outputs, n_out)
            if signal_received():       # Ctrl-C / SIGTERM stop a long probe within a piece, not a whole level
                raise Interrupted(signal_received())
            if n_out > capacity:
                break
            if progress is not None:
                with lock:
                    progress(chunk)
        if n_out > capacity:
            raise InputError(f"neurons fire above {MAX_RATE_HZ:g} Hz on average alone: check the refractory bias")
        counted = outputs[0][:n_out] * p.dt_s >= SETTLE_S
        return np.bincount(outputs[1][:n_out][counted], minlength=n)

    with ThreadPoolExecutor(max_workers=2) as pool:
        return list(pool.map(level, (0, 1)))


def probe_lines(result: ProbeResult) -> list[str]:
    def cv(x):
        return "-" if x is None else f"{x:.3f}"

    lines = [f"probe: {len(result.neurons)} neurons alone, {result.duration_s:g} s at each core's DC and at "
             f"{LOW_LEVEL:g} x DC, mismatch seed {result.mismatch_seed}"]
    for c in result.cores:
        source = c["biases_from"]
        borrowed = "" if (source["chip"], source["core"]) == (c["chip"], c["core"]) else \
            f" (biases of U{source['chip']}-C{source['core']})"
        lines.append(f"  U{c['chip']}-C{c['core']}{borrowed}: DC {tuple(c['dc'])}: median {c['median_rate_hz']:.1f} Hz, "
                     f"rate CV {cv(c['rate_cv'])} (noise-free estimate {cv(c['noise_free_rate_cv'])}), "
                     f"{100 * c['silent_fraction']:.0f}% silent; at {LOW_LEVEL:g} x DC median "
                     f"{c['median_rate_low_hz']:.1f} Hz, CV {cv(c['rate_low_cv'])}")
    if all(c["median_rate_hz"] == 0 for c in result.cores):
        lines.append("  every neuron is silent: these biases give no DC input; probe at a DC level with --dc COARSE,FINE")
    return lines


def plot_probe(path, result: ProbeResult):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ....fileio import write_bytes

    fig, ax = plt.subplots(figsize=(7, 4))
    top = max([n["rate_hz"] for n in result.neurons] + [1.0])
    bins = np.linspace(0, top * 1.05, 41)
    for c in result.cores:
        rates = [n["rate_hz"] for n in result.neurons if (n["chip"], n["core"]) == (c["chip"], c["core"])]
        ax.hist(rates, bins=bins, histtype="step", label=f"U{c['chip']}-C{c['core']} (CV "
                f"{'-' if c['rate_cv'] is None else format(c['rate_cv'], '.2f')})")
    ax.set_xlabel("rate alone at the core's DC [Hz]")
    ax.set_ylabel("neurons")
    ax.set_title(f"DYNAP-SE1 probe, mismatch seed {result.mismatch_seed}")
    ax.legend(fontsize=8)
    import io

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=120, bbox_inches="tight")
    plt.close(fig)
    return write_bytes(path, buffer.getvalue())


def true_dc_rheobase_A(board: Board, addresses: list[tuple[int, int, int]], neuron_biases: list[dict], seed: int,
                       mismatch=None, points: int = 4000) -> np.ndarray:
    """The emulator's own answer to what a host's DC sweep measures (characterize.py), for comparison
    only (the host never reads it): the nominal IF_DC_P current at which each neuron starts to fire,
    noise-free. The soma (dpi.soma_log_rate, the idle synapses at Io) climbs from Ireset to Ispkthr
    only if its drift is positive all the way, i.e. if Iin = Idc m_dc + Io exceeds
    max over Imem of (Ig + (1 + (Io - Ia)/Itau) Imem) / gain_ratio - Ia + Io; divided by the neuron's
    DC mismatch factor m_dc, that is the onset in nominal amperes."""
    p = params_at(board, addresses, neuron_biases, seed, mismatch)
    m_dc = dc_mismatch(board, addresses, seed, mismatch)
    gain, th, norm = p.feedback
    frac = np.linspace(0.0, 1.0, points)[:, None]
    log_i = np.log(p.ireset) + frac * (np.log(p.ispkthr) - np.log(p.ireset))[None, :]
    im = np.exp(log_i)
    ia = gain / (1.0 + np.exp(-(im - th) / norm))
    ig = p.gain_ratio * p.itau_mem
    needed = (ig + (1.0 + (p.io - ia) / p.itau_mem) * im) / p.gain_ratio - ia + p.io
    return (needed.max(axis=0) - p.io) / m_dc


def dc_mismatch(board: Board, addresses: list[tuple[int, int, int]], seed: int, mismatch=None) -> np.ndarray:
    """Each neuron's IF_DC_P mismatch factor (params.mismatch_factors' `idc`) on the chip of `seed`."""
    from ..hardware.board import Mismatch
    from .params import mismatch_factors

    if isinstance(mismatch, (int, float)):
        mismatch = Mismatch.uniform(float(mismatch))
    factors = mismatch_factors(board, seed, mismatch)["idc"]
    chip_row = {c.id: i for i, c in enumerate(board.chips)}
    return np.array([factors[chip_row[chip], core, n] for chip, core, n in addresses])
