"""Fit a board file's unknowns (hardware/unknowns.py) from a chip's characterization: simulated moments.

A characterization (characterize.py) holds, per neuron, an f-I curve fitted with the LIF shape
(onset and time constant), the trial-to-trial spread at one level, and the DC-equivalent current of
one CAM entry per synapse type. Eight summary statistics of it move each with mainly one unknown
(a ninth, the correlation of onset and time constant, separates the two neuron CVs):

| statistic (over the characterized neurons)             | unknown it fits                      |
| ln median fitted time constant                         | leak_factor (IF_TAU1/TAU2/AHTAU_N)   |
| ln median onset / the core's nominal onset             | dc_factor (IF_DC_P)                  |
| ln median efficacy, AMPA and NMDA (geometric mean)     | excitatory_weight_factor             |
| ln median efficacy, GABA_B                             | inhibitory_weight_factor             |
| CV of the fitted time constants (per core, robust)     | mismatch_membrane                    |
| CV of the onsets (per core, robust)                    | mismatch_dc_input                    |
| CV of the efficacies (per core and type, robust)       | mismatch_synapse (weight, gain, tau) |
| median trial-to-trial rate CV at the base level        | membrane_noise_A                     |

The fit emulates the same characterization (the document's own design and the placement's biases) on
a chip of the board under test and moves the eight values until its nine statistics are the measured
ones: a Jacobian by finite differences at the start, then Gauss-Newton steps (each at most two
difference steps, halved up to twice where it does not lower the misfit; Broyden updates of the
Jacobian after every run, measured afresh where no step lowers the misfit), each value kept inside
its range; then the Jacobian afresh at the fit. The emulated chip's mismatch seed is the fit's own
(FIT_SEED): a real chip's seed is unknown, and nine statistics over every neuron of four cores
hardly depend on which chip the neurons come from (the last step repeats on a second seed to say how
much). Uncertainty: the measured statistics' standard errors (a bootstrap over neurons) plus the
seed's share, through the inverse of the Jacobian at the fit (a linear estimate: where two unknowns
trade against each other, as the three mismatch CVs do under strong noise, the figures can match at
values far from the chip's; README gives the round trip's figures).

Not identifiable from a characterization, so kept as the board assumes (and said so):
- gain_factor: the onset in DC units is set by the leak, the DC factor and IF_THR_N together; the
  DC factor takes it all;
- pulse_factor, synapse_tau_factor: an efficacy is charge per pulse (weight x width, over the
  synapse's time constant): the weight factors take it;
- refractory_factor: the f-I fit holds the refractory period at its nominal value;
- the refractory, threshold, adaptation and NMDA-gate mismatch: set equal to the membrane's (the
  characterization has no statistic of their own)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..hardware.board import Board
from ..hardware.placement import Placement
from ..hardware.unknowns import BY_NAME, UNKNOWNS, value, with_values
from . import characterize as ch
from .host import EmulatorHost

FIT_SEED = 1_000_003          # the fit's own emulated chip (a real chip's seed is unknown)
CHECK_SEED = 1_000_033        # the second chip of the last step: how much the seed moves the statistics
MAX_STEPS = 8
BOOTSTRAPS = 200
MIN_BASE_RATE_HZ = 10.0       # the spread is taken where a neuron fires enough to have one


def emulated_characterizations() -> int:
    """At most how many characterizations a fit emulates: the start, two Jacobians, three tries per
    step, the second chip."""
    return 2 + 2 * len(PARAMETERS) + 3 * MAX_STEPS


@dataclass(frozen=True)
class Parameter:
    """One fitted value: the unknowns it sets (all to the same value), in log space or not, and the
    finite-difference step in that space."""

    name: str
    unknowns: tuple[str, ...]
    log: bool
    step: float
    scale: float = 1.0        # linear parameters: fitted in units of scale


NEURON_FAMILIES = ("mismatch_membrane", "mismatch_refractory", "mismatch_spike_threshold", "mismatch_adaptation",
                   "mismatch_nmda_gate")
PARAMETERS = (
    Parameter("leak_factor", ("leak_factor",), True, 0.4),
    Parameter("dc_factor", ("dc_factor",), True, 0.4),
    Parameter("excitatory_weight_factor", ("excitatory_weight_factor",), True, 0.4),
    Parameter("inhibitory_weight_factor", ("inhibitory_weight_factor",), True, 0.4),
    Parameter("mismatch_membrane", NEURON_FAMILIES, False, 0.05),
    Parameter("mismatch_dc_input", ("mismatch_dc_input",), False, 0.05),
    Parameter("mismatch_synapse", ("mismatch_synapse_weight", "mismatch_synapse_gain", "mismatch_synapse_tau"),
              False, 0.05),
    Parameter("membrane_noise_A", ("membrane_noise_A",), False, 0.5, 1e-10),
)
STATISTICS = ("ln_tau", "ln_onset", "ln_efficacy_exc", "ln_efficacy_inh", "cv_tau", "cv_onset", "cv_efficacy",
              "spread", "corr_onset_tau")
"""STATISTICS[j] is PARAMETERS[j]'s own (j < 8); the last separates the membrane's mismatch (it moves
onset and time constant together, so they correlate) from the DC input's (the onset alone)."""
NOT_IDENTIFIABLE = {
    "gain_factor": "the onset in DC units is set by the leak, the DC factor and IF_THR_N together: dc_factor takes it",
    "pulse_factor": "an efficacy is charge per pulse (weight x width): the weight factors take it",
    "synapse_tau_factor": "an efficacy is charge over the synapse's time constant: the weight factors take it",
    "refractory_factor": "the f-I fit holds the refractory period at its nominal value",
    **{name: "no statistic of its own: set equal to mismatch_membrane" for name in NEURON_FAMILIES[1:]},
}


def _robust_cv(x: np.ndarray) -> float:
    """1.4826 MAD / median: a CV that one failed fit does not move."""
    x = x[np.isfinite(x)]
    if len(x) < 8:
        return float("nan")
    median = np.median(x)
    return float(1.4826 * np.median(np.abs(x - median)) / median) if median > 0 else float("nan")


def _columns(document: dict) -> dict[str, np.ndarray]:
    """Per neuron: its core's index, onset / the core's nominal onset, tau, spread, base rate, efficacies."""
    cores = {(c["chip"], c["core"]): j for j, c in enumerate(document["cores"])}
    nominal = np.array([c["nominal_rheobase_A"] for c in document["cores"]])
    neurons = document["neurons"]

    def numbers(key):
        return np.array([np.nan if n.get(key) is None else n[key] for n in neurons], dtype=float)

    core = np.array([cores[n["chip"], n["core"]] for n in neurons])
    out = {"core": core, "onset": numbers("rheobase_A") / nominal[core], "tau": numbers("tau_s"),
           "spread": numbers("spread_cv"), "base": np.array([np.mean(n["base_rates_hz"]) for n in neurons])}
    for syn in ch.SYNAPSES:
        weighted = np.array([document["cores"][j]["weighted"][syn] for j in core])
        eff = np.array([np.nan if n["efficacy_A"][syn] is None else n["efficacy_A"][syn] for n in neurons], dtype=float)
        eff = -eff if syn.startswith("GABA") else eff          # an inhibitory entry lowers the DC equivalent
        out[f"eff_{syn}"] = np.where(weighted & (eff > 0), eff, np.nan)
    return out


def _per_core_cv(x: np.ndarray, core: np.ndarray) -> float:
    cvs = [_robust_cv(x[core == j]) for j in np.unique(core)]
    cvs = [c for c in cvs if np.isfinite(c)]
    return float(np.mean(cvs)) if cvs else float("nan")


def _ln_median(x: np.ndarray) -> float:
    x = x[np.isfinite(x) & (x > 0)]
    return float(np.log(np.median(x))) if len(x) else float("nan")


def _per_core_correlation(x: np.ndarray, y: np.ndarray, core: np.ndarray) -> float:
    """The mean over cores of the correlation of ln x and ln y (neurons where both exist)."""
    out = []
    for j in np.unique(core):
        mine = (core == j) & np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
        if mine.sum() >= 8:
            out.append(float(np.corrcoef(np.log(x[mine]), np.log(y[mine]))[0, 1]))
    return float(np.mean(out)) if out else float("nan")


def statistics_of(columns: dict[str, np.ndarray], rows: np.ndarray | None = None) -> np.ndarray:
    """The statistics (STATISTICS order) of the neurons `rows` (all by default)."""
    c = columns if rows is None else {k: v[rows] for k, v in columns.items()}
    exc = [_ln_median(c[f"eff_{s}"]) for s in ("AMPA", "NMDA")]
    exc = [e for e in exc if np.isfinite(e)]
    spread = c["spread"][(c["base"] >= MIN_BASE_RATE_HZ) & np.isfinite(c["spread"])]
    return np.array([
        _ln_median(c["tau"]), _ln_median(c["onset"]), float(np.mean(exc)) if exc else float("nan"),
        _ln_median(c["eff_GABA_B"]), _per_core_cv(c["tau"], c["core"]), _per_core_cv(c["onset"], c["core"]),
        float(np.nanmean([_per_core_cv(c[f"eff_{s}"], c["core"]) for s in ("AMPA", "NMDA", "GABA_B")])),
        float(np.median(spread)) if len(spread) else float("nan"),
        _per_core_correlation(c["onset"], c["tau"], c["core"])])


def statistics(document: dict) -> np.ndarray:
    return statistics_of(_columns(document))


def bootstrap_covariance(document: dict, seed: int = 0) -> np.ndarray:
    """The statistics' covariance from the neurons measured (resampled with replacement): several
    come from the same f-I fits, so they are not independent."""
    columns = _columns(document)
    rng = np.random.default_rng(seed)
    n = len(columns["core"])
    draws = np.array([statistics_of(columns, rng.integers(0, n, n)) for _ in range(BOOTSTRAPS)])
    return np.cov(np.nan_to_num(draws), rowvar=False)


def parameter_values(board: Board) -> np.ndarray:
    """The board's fitted values in the fit's space (log or units of scale)."""
    out = []
    for p in PARAMETERS:
        v = value(board, BY_NAME[p.unknowns[0]])
        out.append(np.log(v) if p.log else v / p.scale)
    return np.array(out)


def _bounds(p: Parameter) -> tuple[float, float]:
    u = BY_NAME[p.unknowns[0]]
    return (np.log(u.low), np.log(u.high)) if p.log else (u.low / p.scale, u.high / p.scale)


def board_at(base: Board, x: np.ndarray, fitted: np.ndarray | None = None, name: str | None = None) -> Board:
    """The base board with PARAMETERS set to x (only those `fitted` marks; the others as the base has them)."""
    values = {}
    for j, (p, xi) in enumerate(zip(PARAMETERS, x)):
        if fitted is None or fitted[j]:
            v = float(np.exp(xi)) if p.log else float(xi) * p.scale
            values.update({u: v for u in p.unknowns})
    return with_values(base, values, name)


def simulate(base: Board, x: np.ndarray, fitted: np.ndarray, placement: Placement, design: dict,
             seed: int = FIT_SEED) -> np.ndarray:
    """The statistics of the same characterization on an emulated chip of board_at(base, x, fitted);
    all NaN where that chip sends no spike (a trial point the fit must reject, not a failure)."""
    from ....errors import NothingMeasured

    host = EmulatorHost(board_at(base, x, fitted), seed)
    try:
        document = ch.characterize(host, placement, settle_s=design["settle_s"], count_s=design["count_s"])
    except NothingMeasured:
        return np.full(len(STATISTICS), np.nan)
    return statistics(document)


@dataclass
class BoardFit:
    board: Board                     # the fitted board (its `fitted:` section not yet written)
    values: dict[str, float]         # per fitted parameter
    sd: dict[str, float]             # one standard error, the value's units
    unmeasured: list[str]            # parameters whose statistic the document does not give (kept as the board had)
    measured: np.ndarray             # the document's statistics
    simulated: np.ndarray            # the fitted board's, on FIT_SEED
    measured_sd: np.ndarray
    seed_shift: np.ndarray           # CHECK_SEED's statistics minus FIT_SEED's at the fit
    steps: int
    emulated_characterizations: int

    def unmatched(self) -> list[str]:
        """The statistics the fitted board misses by more than 3 standard errors (measured and seed)."""
        se = np.sqrt(self.measured_sd ** 2 + self.seed_shift ** 2 / 2)
        return [name for name, m, s, e in zip(STATISTICS, self.measured, self.simulated, se)
                if np.isfinite(m) and not abs(m - s) <= 3 * e]      # a statistic the fitted board does not give too


def fit(document: dict, placement: Placement, base: Board, progress=None) -> BoardFit:
    """The fitted values of PARAMETERS for the chip `document` measured (module docstring).
    PARAMETERS[j] is the one STATISTICS[j] mainly moves; one the document does not give (a type
    without weight on these cores, no neuron firing at the base level) is left as the board had it."""
    from ....errors import InputError

    design = document["design"]
    target = statistics(document)
    usable = np.isfinite(target)
    fitted = usable[:len(PARAMETERS)].copy()
    measured_cov = bootstrap_covariance(document)
    measured_sd = np.sqrt(np.diag(measured_cov))
    low, high = np.array([_bounds(p) for p in PARAMETERS]).T
    runs = 0

    def sim(x, seed=FIT_SEED):
        nonlocal runs
        runs += 1
        if progress:
            progress(1)
        return simulate(base, x, fitted, placement, design, seed)

    start = parameter_values(base)
    x = np.where(fitted, np.clip(start, low, high), start)
    s = sim(x)
    if not np.isfinite(s[usable]).all():
        raise InputError(f"the starting board {base.name}'s emulated chip gives no "
                         f"{', '.join(n for n, u, v in zip(STATISTICS, usable, s) if u and not np.isfinite(v))} "
                         "under this characterization's design: start the fit from another --target")
    steps = np.array([p.step for p in PARAMETERS])

    def jacobian_at(x, s):
        return _jacobian(sim, x, s, fitted, steps, high)

    weight = 1.0 / np.maximum(measured_sd, 1e-6)

    def misfit(stats):
        terms = (target - stats)[usable] * weight[usable]
        return float(np.sum(terms ** 2)) if np.isfinite(terms).all() else float("inf")

    jac = jacobian_at(x, s)
    measured_at = x.copy()                  # where jac was last measured (Broyden moves it from there)
    measured_jac = jac.copy()
    done = 0
    while done < MAX_STEPS:
        residual = np.where(usable, target - s, 0.0)
        if np.all(np.abs(residual[usable]) <= 2 * measured_sd[usable] + 1e-12):
            break
        delta = np.zeros(len(PARAMETERS))
        a = (jac * weight[:, None])[np.ix_(usable, fitted)]
        delta[fitted] = np.linalg.lstsq(a, (residual * weight)[usable], rcond=None)[0]
        delta /= max(1.0, float(np.max(np.abs(delta) / (2 * steps))))   # at most two difference steps, same direction
        for shrink in (1.0, 0.5, 0.25):                        # keep a step that lowers the misfit, or a part of it
            x_new = np.where(fitted, np.clip(x + shrink * delta, low, high), x)
            s_new = sim(x_new)
            dx, ds = x_new - x, np.nan_to_num(s_new - s)
            if dx @ dx > 0 and np.isfinite(s_new).all():      # Broyden's update: the Jacobian learns from every run
                jac += np.outer(ds - jac @ dx, dx) / (dx @ dx)
            if misfit(s_new) < misfit(s):
                break
        else:
            if np.array_equal(measured_at, x):
                break                                          # none lowers it on a measured Jacobian: as close as it gets
            jac = jacobian_at(x, s)                            # the updated one may have drifted: measure it again
            measured_at, measured_jac = x.copy(), jac.copy()
            continue
        x, s = x_new, s_new
        done += 1
    if not np.array_equal(measured_at, x):
        measured_jac = jacobian_at(x, s)     # the Jacobian at the fit, afresh, for the uncertainty
    seed_shift = np.nan_to_num(sim(x, CHECK_SEED) - s)
    cov = _covariance(measured_jac, measured_cov, seed_shift, usable, fitted)
    values, sd = _values_and_sd(x, cov)
    unmeasured = [p.name for p, f in zip(PARAMETERS, fitted) if not f]
    return BoardFit(board_at(base, x, fitted), values, sd, unmeasured, target, s, measured_sd, seed_shift, done, runs)


def _jacobian(sim, x: np.ndarray, s: np.ndarray, fitted: np.ndarray, steps: np.ndarray, high: np.ndarray) -> np.ndarray:
    """d statistics / d values at x (statistics s) by forward differences (backward at a range's top),
    one emulated characterization per fitted value."""
    jac = np.zeros((len(STATISTICS), len(PARAMETERS)))
    for j in np.flatnonzero(fitted):
        h = steps[j] if x[j] + steps[j] <= high[j] else -steps[j]
        xj = x.copy()
        xj[j] += h
        jac[:, j] = np.nan_to_num((sim(xj) - s) / h)     # a statistic an emulated chip did not give: no slope
    return jac


def _covariance(jac: np.ndarray, measured_cov: np.ndarray, seed_shift: np.ndarray, usable: np.ndarray,
                fitted: np.ndarray) -> np.ndarray:
    """The fitted values' covariance (in their fit coordinates) from the Jacobian at the fit and the
    statistics' noise: the bootstrap's covariance plus half the squared shift another trial seed
    gives. A value its statistics do not move is marked not fitted (in `fitted`, in place)."""
    noise = measured_cov + np.diag(seed_shift ** 2 / 2 + 1e-12)
    a = jac[np.ix_(usable, fitted)]
    information = a.T @ np.linalg.pinv(noise[np.ix_(usable, usable)]) @ a
    cov = np.full((len(PARAMETERS), len(PARAMETERS)), np.inf)
    cov[np.ix_(fitted, fitted)] = np.linalg.pinv(information)
    moved = np.linalg.norm(a, axis=0) > 1e-9 * max(1e-30, float(np.abs(a).max(initial=0.0)))
    for j, f in zip(np.flatnonzero(fitted), moved):            # a value its statistics do not move: not measured
        if not f:
            fitted[j] = False
    return cov


def _values_and_sd(x: np.ndarray, cov: np.ndarray) -> tuple[dict, dict]:
    """Each parameter's value in its board unit and its standard deviation, from fit coordinates."""
    values, sd = {}, {}
    for j, p in enumerate(PARAMETERS):
        v = float(np.exp(x[j])) if p.log else float(x[j]) * p.scale
        values[p.name] = v
        sd[p.name] = float(v * np.sqrt(cov[j, j])) if p.log else float(np.sqrt(cov[j, j]) * p.scale)
    return values, sd


def fit_lines(result: BoardFit, base: Board) -> list[str]:
    lines = [f"fitted on {result.emulated_characterizations} emulated characterizations ({result.steps} Gauss-Newton "
             "steps; no chip time):"]
    for p in PARAMETERS:
        before = value(base, BY_NAME[p.unknowns[0]])
        tied = f" (also {', '.join(p.unknowns[1:])})" if len(p.unknowns) > 1 else ""
        if p.name in result.unmeasured:
            lines.append(f"  {p.name}: not fitted, the characterization does not give its statistic "
                         f"({STATISTICS[PARAMETERS.index(p)]}); kept at {before:.3g}")
            continue
        lines.append(f"  {p.name} = {result.values[p.name]:.3g} +- {result.sd[p.name]:.2g} "
                     f"(board before: {before:.3g}){tied}")
    unmatched = result.unmatched()
    lines.append("  statistic: measured / fitted board (measured SE, second chip's shift)"
                 + (f"; {len(unmatched)} not matched within 3 standard errors: the values above are where the fit "
                    "stopped, not a match" if unmatched else "; every one matched within 3 standard errors"))
    for name, m, s, e, d in zip(STATISTICS, result.measured, result.simulated, result.measured_sd, result.seed_shift):
        lines.append(f"    {name}: {m:.4g} / {s:.4g} ({e:.2g}, {d:+.2g})" + ("  <- not matched" if name in unmatched
                                                                            else ""))
    lines.append("not identifiable from a characterization:")
    lines += [f"  {name}: {why}" for name, why in NOT_IDENTIFIABLE.items()]
    return lines


def fitted_board(result: BoardFit, name: str, source: str) -> Board:
    """The fitted board named `name`, its `fitted:` section saying what was fitted from `source`."""
    fitted = {}
    for p in PARAMETERS:
        if p.name in result.unmeasured:
            continue
        for u in p.unknowns:
            how = source if u == p.unknowns[0] else f"{source}; tied to {p.unknowns[0]}"
            fitted[u] = {"uncertainty": result.sd[p.name], "source": how}
    data = result.board.model_dump(mode="python")
    data["name"], data["fitted"] = name, {**data.get("fitted", {}), **fitted}   # earlier fits of the others stay
    return Board.model_validate(data)


assert set(NOT_IDENTIFIABLE) | {u for p in PARAMETERS for u in p.unknowns} == {u.name for u in UNKNOWNS}
