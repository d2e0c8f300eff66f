"""Round trip of `ringc fit-board`: characterize emulated chips whose board the fit is not given,
fit, and compare with the hidden values.

    python examples/fit_board_round_trip.py [--short] [VARIANT ...]

Four hidden board variants (each moves every fitted unknown away from the bundled board's value,
in different directions; hidden_d held out from the fit's development), one emulated chip each
(mismatch seeds 7, 8, 9, 10; the fit's own emulated
chips are fit_board.FIT_SEED and CHECK_SEED). The placement is the bundled ring40 compiled for the
bundled board: the host writes the same biases to every chip, and each chip turns them into its own
currents. --short records 0.4 s instead of 1.2 s (the fit repeats whatever design it is given)."""
from __future__ import annotations

import argparse
import time

from ringc.backends.dynapse1 import compile_placement, load_board
from ringc.backends.dynapse1.experiments import characterize as ch
from ringc.backends.dynapse1.experiments import fit_board as fb
from ringc.backends.dynapse1.experiments.host import EmulatorHost
from ringc.backends.dynapse1.hardware.unknowns import with_values
from ringc.spec import load_spec

NEURON = fb.NEURON_FAMILIES
SYNAPSE = ("mismatch_synapse_weight", "mismatch_synapse_gain", "mismatch_synapse_tau")
VARIANTS = {   # hidden values: name -> (leak, dc, exc, inh, membrane CV, dc CV, synapse CV, noise A)
    "hidden_a": (1.4e-4, 0.8, 5.0e-4, 3.0e-4, 0.12, 0.15, 0.25, 1.5e-10),
    "hidden_b": (7.0e-5, 1.3, 3.0e-4, 6.0e-4, 0.25, 0.25, 0.15, 0.6e-10),
    "hidden_c": (1.2e-4, 1.1, 2.5e-4, 2.5e-4, 0.08, 0.30, 0.10, 2.2e-10),
    # held out: added after the fit's last change (a-c were looked at while the fit was written)
    "hidden_d": (9.0e-5, 0.6, 4.0e-4, 2.0e-4, 0.18, 0.10, 0.30, 1.2e-10),
}


def hidden_board(base, name, values):
    leak, dc, exc, inh, cv_neuron, cv_dc, cv_syn, noise = values
    return with_values(base, {"leak_factor": leak, "dc_factor": dc, "excitatory_weight_factor": exc,
                              "inhibitory_weight_factor": inh, **{u: cv_neuron for u in NEURON},
                              "mismatch_dc_input": cv_dc, **{u: cv_syn for u in SYNAPSE}, "membrane_noise_A": noise},
                       name)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--short", action="store_true", help="0.4 s records instead of 1.2 s")
    parser.add_argument("variants", nargs="*", help=f"some of {', '.join(VARIANTS)} (default: all)")
    args = parser.parse_args()
    if set(args.variants) - set(VARIANTS):
        parser.error(f"unknown variant(s) {sorted(set(args.variants) - set(VARIANTS))}: expected {', '.join(VARIANTS)}")
    timing = {"settle_s": 0.1, "count_s": 0.3} if args.short else {}
    base = load_board()
    placement = compile_placement(load_spec("specs/dynapse1_ring40.yaml"), base).placement
    print("| variant | " + " | ".join(p.name for p in fb.PARAMETERS) + " | wall s |")
    print("| --- |" + " --- |" * (len(fb.PARAMETERS) + 1))
    for seed, (name, values) in zip((7, 8, 9, 10), VARIANTS.items()):
        if args.variants and name not in args.variants:
            continue
        start = time.perf_counter()
        document = ch.characterize(EmulatorHost(hidden_board(base, name, values), seed), placement, **timing)
        result = fb.fit(document, placement, base)
        cells = [f"{v:.3g} -> {result.values[p.name]:.3g} +- {result.sd[p.name]:.2g} ({result.values[p.name] / v:.2f})"
                 for p, v in zip(fb.PARAMETERS, values)]
        print(f"| {name} (chip {seed}) | " + " | ".join(cells) + f" | {time.perf_counter() - start:.0f} |", flush=True)
        print(f"<!-- {result.emulated_characterizations} emulated characterizations, {result.steps} steps; not matched "
              f"within 3 SE: {', '.join(result.unmatched()) or 'none'}; statistics "
              "measured / fitted: " + ", ".join(f"{n} {m:.4g}/{f:.4g}" for n, m, f in
                                                zip(fb.STATISTICS, result.measured, result.simulated)) + " -->",
              flush=True)


if __name__ == "__main__":
    main()
