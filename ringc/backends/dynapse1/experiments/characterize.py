"""Characterize a chip from the host, spikes only: every neuron of the cores a ring may use.

Written against the host interface (host.py: apply a configuration, record T s), so the same
code measures the emulator and a board. Design (figures from docs/chip-calibration.md, the
project's measured facts):

- **f-I curve**: no CAM entry written, IF_DC_P stepped on every probed core at once over LEVELS
  (fractions of the core's nominal rheobase, geometric): a level costs one run for the whole board
  (events carry each neuron's address). Rates are counted over COUNT_S after SETTLE_S.
- **Fit**: per neuron the LIF-shaped rate r(I) = 1 / (t_ref + tau ln(I / (I - R))) for I > R, else
  0; R (the rheobase seen through the DC bias, nominal amperes) and tau fitted, t_ref nominal (the
  core's IF_RFR_N). The DPI soma's exact curve has a second offset (ln((I - c) / (I - R)), c near
  I_tau); on ringc's emulator the LIF shape's R is within 0.94-1.02 x the true onset and correlates
  0.96-0.996 with it (8 levels x 1 s), where a straight line's zero crossing sits at 0.45-0.6 x.
- **Efficacy** per synapse type: one FPGA generator per chip at INPUT_RATE_HZ into every probed
  neuron through 1, 2 and 4 CAM entries of that type, the cores at the base level (the level whose
  median rate is nearest BASE_RATE_HZ); the rate change is read through the neuron's own fitted
  curve as a DC-equivalent current, and the per-entry efficacy is the least-squares slope over the
  multiplicities at which the neuron neither fell silent nor hit its refractory limit. Inhibitory
  types come out negative.
- **Spread**: the base level run REPEATS times (new trials): each neuron's rate SD / mean.

What is simplified: t_ref is the nominal one (its mismatch goes into the fitted tau); a neuron
firing at every level has its R extrapolated below the lowest level (`range: below`); the
efficacy is linear in the multiplicity only as far as the synapse is (the full DPI is not at low
currents), so it is reported per multiplicity as well.

Length (over 500 lines): the measurement, its analysis and its file (written and read back)
stay in one module, so the reader checks exactly what the writer writes."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ....errors import InputError, NothingMeasured
from ..biases import SYNAPSE_BIASES, bias_current_A, current_to_bias, rheobase_input_A
from ..emulator.probe import board_addresses, probe_cores
from ..hardware.placement import Placement
from .host import ChipHost, record_each

FORMAT = "ringc.dynapse1.characterization"
VERSION = 1
SETTLE_S = 0.2
COUNT_S = 1.0
RUN_S = SETTLE_S + COUNT_S
LEVELS = tuple(float(x) for x in np.geomspace(0.4, 3.0, 16))   # x the core's nominal rheobase
BASE_RATE_HZ = 60.0
INPUT_RATE_HZ = 100.0
MULTIPLICITIES = (1, 2, 4)
REPEATS = 3
FIRING_HZ = 2.0                 # a neuron "fires" at a level with at least 2 spikes in the counting second
GENERATOR_ID = 1000             # + the chip's index: an FPGA address no probed neuron sends (they send nothing)
SYNAPSES = tuple(SYNAPSE_BIASES)


@dataclass(frozen=True)
class ProbedCore:
    chip: int
    core: int
    biases_from: tuple[int, int]
    biases: dict
    levels: tuple[tuple[int, int], ...]      # IF_DC_P (coarse, fine) of each level
    levels_A: tuple[float, ...]              # their nominal currents
    nominal_rheobase_A: float
    t_ref_s: float


def plan_cores(placement: Placement) -> list[ProbedCore]:
    """Every core of the placement's chips (probe_cores 'all': an unconfigured core under the
    biases of the configured core holding most neurons), with its DC levels and nominal figures."""
    board, lay = placement.board, placement.board.layout
    biases_of = {(c["chip"], c["core"]): c["biases"] for c in placement.cores}
    out = []
    for core, source in probe_cores(placement, "all"):
        biases = dict(biases_of[source])
        rheobase = rheobase_input_A(lay, bias_current_A(board, biases, "IF_TAU1_N"),
                                    bias_current_A(board, biases, "IF_THR_N")) - lay.dark_current_A
        if not rheobase > 0:
            raise InputError(f"C{core[0]}c{core[1]}: its biases give no rheobase to step the DC around")
        levels = tuple(current_to_bias(board, "IF_DC_P", x * rheobase) for x in LEVELS)
        iref = bias_current_A(board, biases, "IF_RFR_N")
        t_ref = float(lay.on_time_s(lay.refractory_capacitance_F, iref)) if iref > 0 else 0.0
        out.append(ProbedCore(core[0], core[1], source, biases, levels,
                              tuple(bias_current_A(board, {"IF_DC_P": lv}, "IF_DC_P") for lv in levels),
                              rheobase, t_ref))
    return out


def configuration(placement: Placement, cores: list[ProbedCore], dc_level: list[int],
                  synapse: str | None = None, entries: int = 0, run_s: float = RUN_S) -> Placement:
    """Every neuron of `cores` with no destination; core j's IF_DC_P at its level dc_level[j]; with
    `synapse`, each neuron's first `entries` CAM slots listen (that type) to its chip's generator,
    which plays a regular INPUT_RATE_HZ train for run_s."""
    board = placement.board
    chips = sorted({c.chip for c in cores})
    generator_of = {chip: GENERATOR_ID + i for i, chip in enumerate(chips)}
    neurons = [{"chip": chip, "core": core, "neuron": n, "role": "characterize",
                "cam": [{"tag": generator_of[chip], "syn": synapse}] * entries if synapse else [], "sram": []}
               for chip, core, n in board_addresses(board, [(c.chip, c.core) for c in cores])]
    core_records = [{"chip": c.chip, "core": c.core, "bias_group": "characterize",
                     "biases": {**c.biases, "IF_DC_P": list(c.levels[dc_level[j]])}} for j, c in enumerate(cores)]
    generators = []
    if synapse:
        tick_s = board.fpga.tick_s
        ticks = max(1, round(1.0 / (INPUT_RATE_HZ * tick_s)))
        for chip in chips:
            mask = sum(1 << c.core for c in cores if c.chip == chip)
            generators.append({"id": generator_of[chip], "tag": generator_of[chip], "target_chip": chip,
                               "core_mask": mask, "role": "characterize",
                               "schedule": {"kind": "regular", "start_s": 0.0, "stop_s": run_s,
                                            "rate_hz": 1.0 / (ticks * tick_s), "isi_ticks": ticks}})
    document = {"format": "ringc.dynapse1.placement", "version": 1, "spec": f"characterize {placement.spec}",
                "target": placement.document["target"], "rings": [], "neurons": neurons, "cores": core_records,
                "spike_generators": generators, "velocity": {"connections": [], "deg_per_s_per_connection": None},
                "connections": [], "unplaced": []}
    return Placement(document, board)


def rates_hz(events: np.ndarray, addresses: list[tuple[int, int, int]], settle_s: float = SETTLE_S,
             count_s: float = COUNT_S) -> np.ndarray:
    """Each address's spikes in [settle_s, settle_s + count_s) per second; events from any other address are
    refused (a board sending what was not configured is not characterised)."""
    from .recording_file import address_code

    index = np.full(16 * 4 * 256, -1, dtype=np.int64)          # (chip, core, neuron) fields: 4, 2 and 8 bits
    table = np.asarray(addresses, dtype=np.int64).reshape(-1, 3)
    index[address_code(table[:, 0], table[:, 1], table[:, 2])] = np.arange(len(table))
    counted = (events["t_us"] >= settle_s * 1e6) & (events["t_us"] < (settle_s + count_s) * 1e6)
    chip, core, neuron = (events[f][counted].astype(np.int64) for f in ("chip", "core", "neuron"))
    valid = (chip >= 0) & (chip < 16) & (core >= 0) & (core < 4) & (neuron >= 0) & (neuron < 256)
    where = np.where(valid, index[np.where(valid, address_code(chip, core, neuron), 0)], -1)
    if (where < 0).any():
        i = int(np.flatnonzero(where < 0)[0])
        raise InputError(f"the chip sent spikes of C{chip[i]}c{core[i]}n{neuron[i]}, a neuron the characterization "
                         "did not configure: is another network running on it?")
    return np.bincount(where, minlength=len(addresses)) / count_s


def lif_rate_hz(current_A, rheobase_A, tau_s, t_ref_s):
    """r(I) = 1 / (t_ref + tau ln(I / (I - R))) for I > R, else 0 (NumPy broadcasting)."""
    current_A = np.asarray(current_A, dtype=float)
    above = current_A > rheobase_A
    with np.errstate(divide="ignore", invalid="ignore"):
        period = t_ref_s + tau_s * np.log(current_A / np.where(above, current_A - rheobase_A, 1.0))
        return np.where(above, 1.0 / np.maximum(period, 1e-12), 0.0)


def lif_current_A(rate, rheobase_A, tau_s, t_ref_s):
    """The inverse of lif_rate_hz for 0 < rate < 1 / t_ref: I = R / (1 - exp(-(1/r - t_ref) / tau))."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return rheobase_A / (1.0 - np.exp(-(1.0 / np.asarray(rate, dtype=float) - t_ref_s) / tau_s))


def _fit_on_grid(levels_A, rates, t_ref_s, candidates):
    """(best candidate index, tau, squared error) per neuron: for each candidate R the tau minimising
    the squared period error of the firing levels (closed form), scored by the rate error of all levels."""
    current = levels_A[:, None, :]
    r_cand = candidates[:, :, None]
    above = current > r_cand
    x = np.log(current / np.where(above, current - r_cand, 1.0))
    firing = (rates >= FIRING_HZ)[:, None, :]
    y = 1.0 / np.maximum(rates, 1e-9)[:, None, :] - t_ref_s[:, None, None]
    use = firing & above & (y > 0)
    tau = np.sum(np.where(use, x * y, 0.0), axis=2) / np.maximum(np.sum(np.where(use, x * x, 0.0), axis=2), 1e-300)
    tau = np.maximum(tau, 1e-6)
    model = lif_rate_hz(current, r_cand, tau[:, :, None], t_ref_s[:, None, None])
    error = np.sum((model - rates[:, None, :]) ** 2, axis=2)
    best = np.argmin(error, axis=1)
    rows = np.arange(len(best))
    return best, tau[rows, best], error[rows, best]


def fit_f_i(levels_A: np.ndarray, rates: np.ndarray, t_ref_s: np.ndarray) -> dict[str, np.ndarray]:
    """Per neuron (rows): R and tau of lif_rate_hz fitted to the rates at the levels (columns) by a
    grid over R (from 0.2 x the lowest level to the highest, geometric), refined once around the best;
    NaN where fewer than two levels fire. `range`: 'in' (a silent level below a firing one),
    'below' (fires at every level: R extrapolated), 'above' (< 2 firing levels: not fitted)."""
    levels_A, rates = np.asarray(levels_A, float), np.asarray(rates, float)
    t_ref_s = np.broadcast_to(np.asarray(t_ref_s, float), (len(rates),))
    low, high = levels_A.min(axis=1), levels_A.max(axis=1)
    coarse = np.exp(np.linspace(np.log(0.2 * low), np.log(high), 160, axis=1))
    best, _, _ = _fit_on_grid(levels_A, rates, t_ref_s, coarse)
    step = np.log(coarse[:, 1] / coarse[:, 0])
    centre = np.log(coarse[np.arange(len(best)), best])
    fine = np.exp(centre[:, None] + np.linspace(-1.5, 1.5, 61)[None, :] * step[:, None])
    best, tau, error = _fit_on_grid(levels_A, rates, t_ref_s, fine)
    rheobase = fine[np.arange(len(best)), best]
    firing = rates >= FIRING_HZ
    fitted = firing.sum(axis=1) >= 2
    kind = np.where(~fitted, "above", np.where(firing.all(axis=1), "below", "in"))
    rms = np.sqrt(error / levels_A.shape[1])
    return {"rheobase_A": np.where(fitted, rheobase, np.nan), "tau_s": np.where(fitted, tau, np.nan),
            "fit_rms_hz": np.where(fitted, rms, np.nan), "range": kind}


def efficacy_per_entry_A(rates_by_entries: np.ndarray, base_A: np.ndarray, fit: dict, t_ref_s: np.ndarray):
    """(per-entry DC-equivalent current [n], DC-equivalent current per multiplicity [n, M]):
    rates [n, M] at MULTIPLICITIES read through each neuron's fitted curve, minus its base level;
    NaN where the neuron is silent, at its refractory limit or not fitted; the slope over the rest."""
    m = np.asarray(MULTIPLICITIES, dtype=float)[None, :]
    t_ref = np.asarray(t_ref_s, float)[:, None]
    usable = (rates_by_entries >= FIRING_HZ) & (rates_by_entries < 0.9 / np.maximum(t_ref, 1e-6)) \
        & np.isfinite(fit["rheobase_A"])[:, None]
    current = lif_current_A(np.where(usable, rates_by_entries, 1.0), fit["rheobase_A"][:, None],
                            fit["tau_s"][:, None], t_ref)
    equivalent = np.where(usable, current - base_A[:, None], np.nan)
    have = np.isfinite(equivalent)
    slope = np.sum(np.where(have, m * equivalent, 0.0), axis=1) / np.maximum(np.sum(np.where(have, m * m, 0.0),
                                                                                      axis=1), 1e-300)
    return np.where(have.any(axis=1), slope, np.nan), equivalent


def _finite(x) -> float | None:
    return float(x) if x is not None and np.isfinite(x) else None


def run_count() -> int:
    """Records a characterization takes: the levels, REPEATS - 1 more at the base, 3 per synapse type."""
    return len(LEVELS) + REPEATS - 1 + len(SYNAPSES) * len(MULTIPLICITIES)


def characterize(host: ChipHost, placement: Placement, progress=None, settle_s: float = SETTLE_S,
                 count_s: float = COUNT_S) -> dict:
    """The characterization document (module docstring) of the chip behind `host`, for the cores
    `placement`'s ring may use; progress(1) after each record. Records last settle_s + count_s (a fit
    of the board repeats a document's own design, fit_board.py)."""
    run_s = settle_s + count_s
    cores = plan_cores(placement)
    addresses = board_addresses(placement.board, [(c.chip, c.core) for c in cores])
    per_core = placement.board.neurons_per_core
    core_of = np.repeat(np.arange(len(cores)), per_core)
    levels_A = np.array([c.levels_A for c in cores])[core_of]
    t_ref = np.array([c.t_ref_s for c in cores])[core_of]

    def measure(configurations: list[Placement]) -> list[np.ndarray]:
        return [rates_hz(events, addresses, settle_s, count_s)
                for events in record_each(host, configurations, run_s, progress)]

    f_i = np.stack(measure([configuration(placement, cores, [j] * len(cores), run_s=run_s)
                            for j in range(len(LEVELS))]), axis=1)
    if not f_i.any():
        top = max(max(c.levels_A) for c in cores)
        raise NothingMeasured(f"{host.label}: none of the {len(addresses)} neurons sent a spike at any of the "
                              f"{len(LEVELS)} DC levels (up to {top * 1e12:.0f} pA, {LEVELS[-1]:g} x the nominal "
                              "rheobase): nothing was characterized (a board: is it connected, powered, its biases "
                              "applied?)")
    fit = fit_f_i(levels_A, f_i, t_ref)
    base = [int(np.argmin([abs(np.median(f_i[core_of == j, lv]) - BASE_RATE_HZ) for lv in range(len(LEVELS))]))
            for j in range(len(cores))]
    # the repeats at the base level and every efficacy configuration: independent records, one call
    later = measure([configuration(placement, cores, base, run_s=run_s)] * (REPEATS - 1)
                    + [configuration(placement, cores, base, syn, m, run_s) for syn in SYNAPSES for m in MULTIPLICITIES])
    repeats = np.stack([f_i[np.arange(len(addresses)), np.array(base)[core_of]], *later[:REPEATS - 1]], axis=1)
    base_A = np.array([c.levels_A[b] for c, b in zip(cores, base)])[core_of]
    efficacy, equivalent, by_entries = {}, {}, {}
    for s, syn in enumerate(SYNAPSES):
        first = REPEATS - 1 + s * len(MULTIPLICITIES)
        rates = np.stack(later[first:first + len(MULTIPLICITIES)], axis=1)
        efficacy[syn], equivalent[syn] = efficacy_per_entry_A(rates, base_A, fit, t_ref)
        by_entries[syn] = rates
    mean = repeats.mean(axis=1)
    spread_cv = np.where(mean > 0, repeats.std(axis=1, ddof=1) / np.where(mean > 0, mean, 1.0), np.nan)
    neurons = []
    for i, (chip, core, n) in enumerate(addresses):
        neurons.append({
            "chip": chip, "core": core, "neuron": n, "rates_hz": [float(r) for r in f_i[i]],
            "rheobase_A": _finite(fit["rheobase_A"][i]), "tau_s": _finite(fit["tau_s"][i]),
            "fit_rms_hz": _finite(fit["fit_rms_hz"][i]), "range": str(fit["range"][i]),
            "base_rates_hz": [float(r) for r in repeats[i]], "spread_cv": _finite(spread_cv[i]),
            "efficacy_A": {s: _finite(efficacy[s][i]) for s in SYNAPSES},
            "efficacy_rates_hz": {s: [float(r) for r in by_entries[s][i]] for s in SYNAPSES},
            "efficacy_by_entries_A": {s: [_finite(x) for x in equivalent[s][i]] for s in SYNAPSES}})
    core_lines = []
    for j, c in enumerate(cores):
        mine = core_of == j
        r = fit["rheobase_A"][mine]
        core_lines.append({
            "chip": c.chip, "core": c.core, "biases_from": list(c.biases_from), "dc_levels": [list(x) for x in c.levels],
            "dc_levels_A": list(c.levels_A), "nominal_rheobase_A": c.nominal_rheobase_A, "t_ref_s": c.t_ref_s,
            "base_level": base[j], "fitted": int(np.isfinite(r).sum()),
            "rheobase_median_A": _finite(np.nanmedian(r)) if np.isfinite(r).any() else None,
            "rheobase_cv": _finite(np.nanstd(r) / np.nanmean(r)) if np.isfinite(r).sum() > 1 else None,
            "efficacy_median_A": {s: (_finite(np.nanmedian(efficacy[s][mine])) if np.isfinite(efficacy[s][mine]).any()
                                      else None) for s in SYNAPSES},
            "spread_cv_median": _finite(np.nanmedian(spread_cv[mine])) if np.isfinite(spread_cv[mine]).any() else None,
            # a type whose weight bias is 0 delivers nothing: its "efficacy" is the trial noise, not a measurement
            "weighted": {syn: bias_current_A(placement.board, c.biases, placement.board.weight_bias[syn]) > 0
                         for syn in SYNAPSES}})
    return {"format": FORMAT, "version": VERSION, "chip": {**host.chip, "label": host.label},
            "placement": {"spec": placement.spec, "board": placement.board.name},
            "design": {"settle_s": settle_s, "count_s": count_s, "levels_x_nominal_rheobase": list(LEVELS),
                       "base_rate_hz": BASE_RATE_HZ, "input_rate_hz": INPUT_RATE_HZ,
                       "multiplicities": list(MULTIPLICITIES), "repeats": REPEATS, "records": run_count(),
                       "chip_time_s": run_count() * run_s, "firing_hz": FIRING_HZ,
                       "fit": "r = 1 / (t_ref + tau ln(I / (I - R))), t_ref nominal"},
            "cores": core_lines, "neurons": neurons}


def characterization_lines(document: dict) -> list[str]:
    """What `ringc characterize` prints: per core the fitted rheobase spread, efficacies and spread;
    what could not be measured (neurons not fitted, types that gave no efficacy) said as such."""
    d = document["design"]
    lines = [f"characterized {len(document['neurons'])} neurons ({document['chip']['label']}): "
             f"{len(d['levels_x_nominal_rheobase'])} DC levels x {d['count_s']:g} s, efficacies through "
             f"{', '.join(map(str, d['multiplicities']))} CAM entries at {d['input_rate_hz']:g} Hz, "
             f"{d['repeats']} repeats; {d['records']} records, {d['chip_time_s']:g} s of chip time"]
    for c in document["cores"]:
        mine = [n for n in document["neurons"] if (n["chip"], n["core"]) == (c["chip"], c["core"])]
        unfitted = sum(n["rheobase_A"] is None for n in mine)
        below = sum(n["range"] == "below" for n in mine)
        median = c["rheobase_median_A"]
        rheobase = ("no neuron fired at two levels: nothing fitted" if median is None else
                    f"rheobase median {median * 1e12:.1f} pA (nominal {c['nominal_rheobase_A'] * 1e12:.1f}), "
                    f"CV {c['rheobase_cv']:.3f}" if c["rheobase_cv"] is not None else
                    f"rheobase {median * 1e12:.1f} pA")
        weighted = c.get("weighted", {})
        eff = ", ".join(f"{s} none (its weight bias is 0)" if not weighted.get(s, True) else
                        f"{s} {v * 1e12:+.1f} pA" if v is not None else f"{s} not measured"
                        for s, v in c["efficacy_median_A"].items())
        spread = "-" if c["spread_cv_median"] is None else f"{c['spread_cv_median']:.3f}"
        driven = below > len(mine) / 2
        extra = "".join([f"; {unfitted} not fitted (fired at fewer than two levels)" if unfitted else "",
                         f"; {below} fire at every level (R extrapolated)" if below and not driven else "",
                         f"; {below} of {len(mine)} fire at every level, the lowest included: no onset is left to "
                         "fit (the analog noise drives them), so these onsets are extrapolations, not measurements"
                         if driven else ""])
        lines.append(f"  C{c['chip']}c{c['core']}: {rheobase}{extra}; efficacy per entry {eff}; "
                     f"trial-to-trial rate CV median {spread}")
    return lines


def plot_characterization(path, document: dict, truth: dict | None = None):
    """Histograms of the fitted rheobase per core; the fitted curve over the measured rates of three
    neurons (low, median, high R); with the emulator's truth, fitted vs true rheobase."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ....fileio import write_bytes

    panels = 3 if truth else 2
    fig, axes = plt.subplots(1, panels, figsize=(5 * panels, 4))
    neurons = document["neurons"]
    for c in document["cores"]:
        r = [n["rheobase_A"] * 1e12 for n in neurons if (n["chip"], n["core"]) == (c["chip"], c["core"])
             and n["rheobase_A"] is not None]
        axes[0].hist(r, bins=30, histtype="step", label=f"C{c['chip']}c{c['core']}")
    axes[0].set_xlabel("fitted rheobase through IF_DC_P [pA]")
    axes[0].set_ylabel("neurons")
    axes[0].legend(fontsize=8)
    fitted = sorted((n for n in neurons if n["rheobase_A"] is not None), key=lambda n: n["rheobase_A"])
    levels = {(c["chip"], c["core"]): (np.array(c["dc_levels_A"]), c["t_ref_s"]) for c in document["cores"]}
    for n in [fitted[0], fitted[len(fitted) // 2], fitted[-1]] if fitted else []:
        lv, t_ref = levels[n["chip"], n["core"]]
        grid = np.linspace(lv.min(), lv.max(), 200)
        line, = axes[1].plot(grid * 1e12, lif_rate_hz(grid, n["rheobase_A"], n["tau_s"], t_ref))
        axes[1].plot(lv * 1e12, n["rates_hz"], "o", color=line.get_color(),
                     label=f"C{n['chip']}c{n['core']}n{n['neuron']}")
    axes[1].set_xlabel("IF_DC_P [pA]")
    axes[1].set_ylabel("rate [Hz]")
    axes[1].legend(fontsize=8)
    if truth:
        axes[2].plot(np.array(truth["true_A"]) * 1e12, np.array(truth["fitted_A"]) * 1e12, ".", ms=2)
        axes[2].set_xlabel("emulator's true rheobase [pA]")
        axes[2].set_ylabel("host-fitted rheobase [pA]")
        axes[2].set_title(f"r = {truth['rheobase_correlation']:.3f}")
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    return write_bytes(path, buffer.getvalue())


def correlation(a, b) -> float | None:
    a, b = np.asarray(a, float), np.asarray(b, float)
    keep = np.isfinite(a) & np.isfinite(b)
    if keep.sum() < 3 or np.std(a[keep]) == 0 or np.std(b[keep]) == 0:
        return None
    return float(np.corrcoef(a[keep], b[keep])[0, 1])



def emulator_truth(document: dict, placement: Placement, mismatch_seed: int, mismatch=None) -> dict:
    """How well the host's figures match the emulated chip's own values (which a board cannot give
    and the measurement never reads): the correlation of the fitted rheobase with the true onset
    (emulator.probe.true_dc_rheobase_A), and of each synapse type's efficacy with its true charge
    per pulse in DC units (Igain Iw / Itau of the type, over the neuron's DC mismatch factor; the
    nominal pulse width is common to a core), over the neurons where both exist."""
    from ..emulator.params import params_at
    from ..emulator.probe import dc_mismatch, true_dc_rheobase_A

    board = placement.board
    biases = {(c.chip, c.core): c.biases for c in plan_cores(placement)}
    addresses = [(n["chip"], n["core"], n["neuron"]) for n in document["neurons"]]
    per_neuron = [biases[a[0], a[1]] for a in addresses]
    true_r = true_dc_rheobase_A(board, addresses, per_neuron, mismatch_seed, mismatch)
    fitted = np.array([np.nan if n["rheobase_A"] is None else n["rheobase_A"] for n in document["neurons"]])
    p = params_at(board, addresses, per_neuron, mismatch_seed, mismatch)
    m_dc = dc_mismatch(board, addresses, mismatch_seed, mismatch)
    efficacy = {}
    for k, syn in enumerate(SYNAPSES):
        measured = np.array([np.nan if n["efficacy_A"][syn] is None else n["efficacy_A"][syn]
                             for n in document["neurons"]])
        efficacy[syn] = correlation(np.abs(measured), p.syn_igain[k] * p.syn_w_ratio[k] / m_dc)
    return {"rheobase_correlation": correlation(fitted, true_r),
            "rheobase_fitted_over_true_median": _finite(np.nanmedian(fitted / true_r)) if np.isfinite(fitted).any()
            else None,
            "efficacy_correlation": efficacy, "true_A": [float(x) for x in true_r],
            "fitted_A": [float(x) for x in fitted]}


MAX_CHARACTERIZATION_BYTES = 64 * 2**20


def read_characterization(path, placement: Placement, chip: dict | None) -> dict:
    """A characterization.json checked against what it is used for: `ringc characterize`'s format
    and version, measured on `chip` (the same host kind, board and mismatch seed; None: any chip, as
    for `ringc fit-board`, which fits the chip it was measured on), of exactly the
    cores this placement's ring may use (plan_cores) with their DC levels, every neuron of them
    once with finite, positive figures or null. Errors name the file and the field (exit 2)."""
    from ....errors import DataFileError, Problem
    from ....readers import read_json

    file = str(path)

    def fail(where: str, message: str) -> DataFileError:
        return DataFileError([Problem(file, None, None, where, message)])

    data = read_json(path, "a characterization", MAX_CHARACTERIZATION_BYTES, DataFileError)
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise DataFileError([Problem(file, 1, 1, "format", f"expected a {FORMAT!r} file (what `ringc characterize` "
                                                            "writes)")])
    if data.get("version") != VERSION:
        raise fail("version", f"expected version {VERSION} (got {data.get('version')!r:.40})")
    measured = data.get("chip")
    if not isinstance(measured, dict):
        raise fail("chip", "expected the chip it was measured on (host, board, mismatch seed)")
    if chip is not None and any(measured.get(k) != chip[k] for k in ("host", "board", "mismatch_seed")):
        got = {k: measured.get(k) for k in ("host", "board", "mismatch_seed")} if isinstance(measured, dict) else measured
        raise fail("chip", f"expected a characterization of this chip ({chip['host']}, board {chip['board']}, "
                           f"mismatch seed {chip['mismatch_seed']}; got {got!r:.120}): another chip's figures do "
                           "not apply")
    cores = plan_cores(placement)
    listed = data.get("cores")
    want = [(c.chip, c.core, [list(x) for x in c.levels]) for c in cores]
    got_cores = [(c.get("chip"), c.get("core"), c.get("dc_levels")) for c in listed] \
        if isinstance(listed, list) and all(isinstance(c, dict) for c in listed) else None
    if got_cores != want:
        raise fail("cores", f"expected the cores this placement's ring may use, "
                            f"{', '.join(f'C{c}c{k}' for c, k, _ in want)}, measured at their DC levels (a "
                            "characterization of another placement or biases, or an edited file)")
    neurons = data.get("neurons")
    addresses = board_addresses(placement.board, [(c.chip, c.core) for c in cores])
    if not isinstance(neurons, list) or len(neurons) != len(addresses):
        raise fail("neurons", f"expected {len(addresses)} neurons, every neuron of those cores once")
    def number(value, low: float = 0.0) -> bool:
        return isinstance(value, (int, float)) and not isinstance(value, bool) and bool(np.isfinite(value)) \
            and value >= low

    for j, c in enumerate(listed):
        levels_A = c.get("dc_levels_A")
        if not (isinstance(levels_A, list) and len(levels_A) == len(cores[j].levels_A)
                and all(number(x) and abs(x / want_x - 1) < 1e-6 for x, want_x in zip(levels_A, cores[j].levels_A))):
            raise fail(f"cores[{j}].dc_levels_A", f"expected the {len(cores[j].levels_A)} currents of its DC levels "
                                                   f"(these biases' nominal ones)")
    for i, (n, address) in enumerate(zip(neurons, addresses)):
        if not isinstance(n, dict) or (n.get("chip"), n.get("core"), n.get("neuron")) != address:
            raise fail(f"neurons[{i}]", f"expected C{address[0]}c{address[1]}n{address[2]} (the neurons in address "
                                        "order, each once)")
        rates = n.get("rates_hz")
        if not (isinstance(rates, list) and len(rates) == len(LEVELS) and all(number(r) for r in rates)):
            raise fail(f"neurons[{i}].rates_hz", f"expected {len(LEVELS)} rates (Hz, finite, >= 0), one per DC level")
        for key in ("rheobase_A", "tau_s"):
            value = n.get(key)
            if value is not None and not (isinstance(value, (int, float)) and not isinstance(value, bool)
                                          and np.isfinite(value) and value > 0):
                raise fail(f"neurons[{i}].{key}", f"expected a positive number or null (got {value!r:.40})")
        if (n.get("rheobase_A") is None) != (n.get("tau_s") is None):
            raise fail(f"neurons[{i}]", "expected rheobase_A and tau_s both fitted or both null")
    for j, c in enumerate(listed):
        value = c.get("nominal_rheobase_A")
        if not (isinstance(value, (int, float)) and not isinstance(value, bool) and np.isfinite(value)
                and abs(value / cores[j].nominal_rheobase_A - 1) < 1e-6):
            raise fail(f"cores[{j}].nominal_rheobase_A", f"expected {cores[j].nominal_rheobase_A:.6g} (these "
                                                          f"biases' nominal onset; got {value!r:.40})")
    if not any(n["rheobase_A"] for n in neurons):
        raise fail("neurons", "expected fitted neurons: none has a rheobase (nothing was characterized)")
    _check_design_and_measurements(data, fail, number)
    return data


MAX_RECORD_S = 10.0           # a design's settle and count times (this module's: SETTLE_S, COUNT_S)


def _check_design_and_measurements(data: dict, fail, number) -> None:
    """The rest of what `ringc characterize` writes and its readers use (trim, offsets, fit-board,
    which repeats the document's own design): the design (record timing; this version's levels,
    repeats and multiplicities), each neuron's base rates, spread and efficacies, each core's
    weighted types."""
    design = data.get("design")
    if not isinstance(design, dict) or not all(number(design.get(k)) and 0 < design.get(k) <= MAX_RECORD_S
                                               for k in ("settle_s", "count_s")):
        raise fail("design", f"expected settle_s and count_s (s, above 0, at most {MAX_RECORD_S:g}): the records' "
                             "timing")
    if design.get("levels_x_nominal_rheobase") != list(LEVELS) or design.get("repeats") != REPEATS \
            or design.get("multiplicities") != list(MULTIPLICITIES):
        raise fail("design", "expected this ringc's levels, repeats and multiplicities (`ringc characterize` of "
                             "this version)")
    for j, c in enumerate(data["cores"]):
        if not (isinstance(c.get("weighted"), dict) and all(isinstance(c["weighted"].get(t), bool) for t in SYNAPSES)):
            raise fail(f"cores[{j}].weighted", f"expected true/false for each of {', '.join(SYNAPSES)}")
    for i, n in enumerate(data["neurons"]):
        base = n.get("base_rates_hz")
        if not (isinstance(base, list) and len(base) == REPEATS and all(number(r) for r in base)):
            raise fail(f"neurons[{i}].base_rates_hz", f"expected {REPEATS} rates (Hz, finite, >= 0)")
        if n.get("spread_cv") is not None and not number(n["spread_cv"]):
            raise fail(f"neurons[{i}].spread_cv", "expected a number >= 0 or null")
        eff = n.get("efficacy_A")
        if not (isinstance(eff, dict) and all(t in eff and (eff[t] is None or number(eff[t], -np.inf))
                                              for t in SYNAPSES)):
            raise fail(f"neurons[{i}].efficacy_A", f"expected a number or null for each of {', '.join(SYNAPSES)}")
