"""The chip measured from the host, spikes only (issue 28): `characterize` written against the host
interface (apply a configuration, record T s) measures each neuron's onset, time constant, synaptic
efficacies and trial spread; the same code runs on the emulator, through samna (the strict
stand-in, events produced by the emulator from what samna was told), and through a host that
exposes nothing but those two calls."""
from __future__ import annotations

import importlib.util
import json

import numpy as np
import pytest
from helpers import RING40_SPEC, FakeClock

from ringc.backends.dynapse1 import compile_placement, load_board
from ringc.backends.dynapse1.emulator.chip import SPIKE_DTYPE
from ringc.backends.dynapse1.emulator.params import params_at
from ringc.backends.dynapse1.emulator.probe import rate_estimate_hz, true_dc_rheobase_A
from ringc.backends.dynapse1.experiments import characterize as ch
from ringc.backends.dynapse1.experiments.host import EmulatorHost, SamnaHost
from ringc.backends.dynapse1.hardware.placement import Placement
from ringc.cli import main
from ringc.errors import NothingMeasured
from ringc.spec import load_spec


@pytest.fixture(scope="module")
def placement():
    return compile_placement(load_spec(RING40_SPEC), load_board()).placement


class OnlyTheHost:
    """A chip behind exactly the two host operations: nothing else (no emulator object, no
    parameters) is reachable from the code that measures."""

    __slots__ = ("_apply", "_record", "board", "label", "chip")

    def __init__(self, inner):
        self._apply, self._record = inner.apply, inner.record
        self.board, self.label, self.chip = inner.board, inner.label, dict(inner.chip)

    def apply(self, configuration):
        self._apply(configuration)

    def record(self, duration_s, k_steps=()):
        return self._record(duration_s, k_steps)


def test_the_fit_recovers_an_lif_neurons_onset_and_time_constant():
    """Rates from the LIF's period written here, T = t_ref + tau ln(I / (I - R)), at the design's
    levels: the fit returns R within 2 % and tau within 5 % for every neuron with a silent level."""
    rng = np.random.default_rng(3)
    n, t_ref = 200, 2e-3
    true_r = rng.uniform(100e-12, 220e-12, n)
    true_tau = rng.uniform(0.01, 0.03, n)
    levels = np.tile(np.array(ch.LEVELS) * 140e-12, (n, 1))
    above = levels > true_r[:, None]
    rates = np.zeros_like(levels)
    rates[above] = 1.0 / (t_ref + true_tau[:, None].repeat(levels.shape[1], 1)[above]
                          * np.log(levels[above] / (levels[above] - true_r[:, None].repeat(levels.shape[1], 1)[above])))
    fit = ch.fit_f_i(levels, rates, t_ref)
    inside = fit["range"] == "in"
    assert inside.sum() == n
    assert np.max(np.abs(fit["rheobase_A"] / true_r - 1)) < 0.02
    assert np.max(np.abs(fit["tau_s"] / true_tau - 1)) < 0.05


def test_the_emulators_true_onset_is_where_its_noise_free_rate_starts(placement):
    """true_dc_rheobase_A (the soma's drift condition) against a bisection on the quadrature rate."""
    board = load_board()
    cores = ch.plan_cores(placement)
    addresses = [(cores[0].chip, cores[0].core, n) for n in (0, 17, 101, 230)]
    biases = [cores[0].biases] * len(addresses)
    truth = true_dc_rheobase_A(board, addresses, biases, 4)
    nominal = ch.bias_current_A(board, cores[0].biases, "IF_DC_P")
    for i, address in enumerate(addresses):
        p = params_at(board, [address], [cores[0].biases], 4)
        m_dc = p.idc[0] / nominal
        lo, hi = 0.2 * truth[i], 3.0 * truth[i]
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            p.idc[:] = mid * m_dc
            lo, hi = (lo, mid) if rate_estimate_hz(p)[0] > 0 else (mid, hi)
        assert abs(hi / truth[i] - 1) < 1e-3, (address, hi, truth[i])


@pytest.mark.long
def test_a_host_with_only_apply_and_record_measures_the_chip(placement):
    """Issue 28's goal: host-measured rheobase correlates >= 0.9 with the emulator's true one; the
    efficacies have the sign of their type and follow the true charge per pulse."""
    host = OnlyTheHost(EmulatorHost(load_board(), 5))
    document = ch.characterize(host, placement)
    truth = ch.emulator_truth(document, placement, 5)
    assert truth["rheobase_correlation"] >= 0.9, truth["rheobase_correlation"]
    assert 0.85 < truth["rheobase_fitted_over_true_median"] < 1.1
    cores = document["cores"]
    assert all(c["efficacy_median_A"]["AMPA"] > 0 and c["efficacy_median_A"]["GABA_B"] < 0 for c in cores)
    assert truth["efficacy_correlation"]["AMPA"] >= 0.8 and truth["efficacy_correlation"]["GABA_B"] >= 0.8, truth
    assert document["chip"] == {"host": "emulator", "board": "dynapse1", "mismatch_seed": 5,
                                "label": "emulated chip, mismatch seed 5"}
    assert document["design"]["records"] == ch.run_count() and len(document["neurons"]) == 4 * 256
    # a type with no weight on these cores printed "+0.5 pA", the trial noise, as if it were an efficacy
    assert "GABA_A none (its weight bias is 0)" in "\n".join(ch.characterization_lines(document))


class SilentBoard:
    board = load_board()
    label = "a board that sends nothing"
    chip = {"host": "samna", "board": "dynapse1", "mismatch_seed": None}

    def apply(self, configuration):
        pass

    def record(self, duration_s, k_steps=()):
        return np.zeros(0, dtype=SPIKE_DTYPE)


def test_a_board_that_sends_nothing_is_nothing_measured_not_a_flat_chip(placement):
    with pytest.raises(NothingMeasured, match="none of the 1024 neurons sent a spike at any of the 16 DC levels"):
        ch.characterize(SilentBoard(), placement)


def test_spikes_of_a_neuron_that_was_not_configured_are_refused(placement):
    class Stray(SilentBoard):
        def record(self, duration_s, k_steps=()):
            events = super().record(duration_s)
            return np.concatenate([events, np.array([(1, 0, 3, 500_000)], dtype=events.dtype)])

    with pytest.raises(Exception, match="C1c0n3, a neuron the characterization did not configure"):
        ch.characterize(Stray(), placement)


# --- the same code through samna ---------------------------------------------------------------------

def _loader(tmp_path, placement):
    from ringc.backends.dynapse1.emit import emit_placement

    compiled = compile_placement(load_spec(RING40_SPEC), load_board())
    emit_placement(compiled, tmp_path)
    spec = importlib.util.spec_from_file_location("load_on_board_characterize", tmp_path / "samna" / "load_on_board.py")
    loader = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(loader)
    return loader


def _what_samna_was_told(model, placement) -> Placement:
    """A placement rebuilt from the stand-in's records alone (its last applied tables, every core's
    parameter group, the FPGA's preloaded events): CAM slot -> tag listen_core * 256 + listen_neuron."""
    tables, groups, fpga = model.applied[-1], model.groups, model.get_fpga_spike_gen()
    neurons = [{"chip": chip, "core": core, "neuron": n, "role": "x",
                "cam": [{"tag": c * 256 + m, "syn": syn} for _, (c, m, syn) in sorted(t["cam"].items())], "sram": []}
               for (chip, core, n), t in sorted(tables.items())]
    touched = sorted({(r["chip"], r["core"]) for r in neurons})
    cores = [{"chip": chip, "core": core, "bias_group": "x", "biases": {k: list(v) for k, v in groups[chip, core].items()}}
             for chip, core in touched]
    tick_s = placement.board.fpga.tick_s
    times, at = {}, 0
    for event in fpga.stimulus:
        at += event.isi
        times.setdefault((event.neuron_id, event.target_chip, event.core_mask), []).append(at * tick_s)
    generators = [{"id": g, "tag": g, "target_chip": chip, "core_mask": mask, "role": "x",
                   "times": t} for (g, chip, mask), t in times.items()]
    document = {"target": placement.document["target"], "rings": [], "neurons": neurons, "cores": cores,
                "spike_generators": generators, "velocity": {"connections": []}, "connections": []}
    return Placement(document, placement.board)


class EmulatedBoardThroughSamna(SamnaHost):
    """samna (the stand-in) programmed by the bundle's loader; the spikes its sink returns are the
    emulator's for what samna was told, trial by trial as EmulatorHost numbers them."""

    def __init__(self, loader, model, placement, seed):
        super().__init__(loader, model, placement.board)
        self.placement, self.seed, self.trial = placement, seed, 0

    def record(self, duration_s, k_steps=()):
        import samna

        from ringc.backends.dynapse1.emulator import Chip, HostSchedule
        from ringc.backends.dynapse1.emulator.inputs import Train

        told = _what_samna_was_told(self.model, self.placement)
        trains = [Train(g["id"], np.asarray(g["times"])) for g in told.spike_generators]
        run = Chip(told, self.seed).run(duration_s, HostSchedule(list(k_steps), trains), init_seed=self.trial,
                                        noise_seed=self.trial)
        self.trial += 1
        e = run.events
        self.model.script(after_cue=[samna.dynapse1.Spike(*fields) for fields in zip(
            e["chip"].tolist(), e["core"].tolist(), e["neuron"].tolist(), e["t_us"].tolist())])
        return super().record(duration_s, k_steps)


@pytest.mark.long
def test_characterize_through_samna_gives_what_the_emulator_host_gives(samna, placement, tmp_path, monkeypatch):
    """The bundle's loader writes each configuration into samna (the strict stand-in refuses what samna
    refuses), the spikes come back through samna's sink: the document is the emulator host's. (The
    samna host records one configuration after another; the emulator host spreads them over every
    core with the same trials: this also shows the two give the same spikes.)"""
    loader = _loader(tmp_path, placement)
    monkeypatch.setattr(loader, "time", FakeClock())
    # the two hosts' equality is the point, not the figures: records of 0.4 s instead of 1.2 s
    short = {"settle_s": 0.1, "count_s": 0.3}
    through_samna = ch.characterize(EmulatedBoardThroughSamna(loader, loader.open_board(), placement, 2), placement,
                                    **short)
    direct = ch.characterize(EmulatorHost(load_board(), 2), placement, **short)
    assert through_samna["chip"]["host"] == "samna"
    for key in ("cores", "neurons", "design"):
        assert json.dumps(through_samna[key]) == json.dumps(direct[key]), key


def test_characterize_needs_samna_for_a_board_and_refuses_a_file_as_its_folder(tmp_path, capsys):
    (tmp_path / "file").write_text("x")
    assert main(["characterize", str(RING40_SPEC), "-o", str(tmp_path / "file")]) == 2
    assert "file" in capsys.readouterr().err
    compiled = tmp_path / "chip"
    assert main(["compile", str(RING40_SPEC), "--target", "dynapse1", "-o", str(compiled)]) == 0
    capsys.readouterr()
    assert main(["characterize", "--placement", str(compiled / "placement.json"), "--board", "samna",
                 "-o", str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err
    assert "samna is not importable here" in err and not (tmp_path / "c").exists()
    assert main(["characterize", "--placement", str(compiled / "placement.json"), "--board", "samna",
                 "--mismatch-seed", "3", "-o", str(tmp_path / "c")]) == 2


@pytest.mark.long
def test_a_characterization_stops_within_a_second_of_sigterm_and_writes_nothing(tmp_path):
    """Its records run in threads (record_each): a signal ends the running ones within a piece and the
    queued ones before they start."""
    import signal
    import subprocess
    import sys
    import time

    process = subprocess.Popen([sys.executable, "-m", "ringc.cli", "characterize", str(RING40_SPEC), "-o",
                                str(tmp_path / "c")], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and "emulated chip" not in (process.stdout.readline() or ""):
        pass
    time.sleep(1.5)          # inside the first batch of records
    process.send_signal(signal.SIGTERM)
    sent = time.monotonic()
    _, err = process.communicate(timeout=30)
    assert time.monotonic() - sent < 1.5 and process.returncode == 143, err
    assert "nothing was written" in err and not (tmp_path / "c").exists()
