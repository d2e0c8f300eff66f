"""Per-neuron offset trims (issue 28, experiments/offsets.py): CAM entries from tonic neurons of a
spare core, counted from the chip's own measurements, bring the ring neurons' rates alone
together; the trim type is one nothing else on the ring uses; the reserve counts against the CAM;
the tables always deliver what `connections` says."""
from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import ROOT
from test_characterize import OnlyTheHost

from ringc.backends.dynapse1 import compile_placement, load_board
from ringc.backends.dynapse1.drc import drc
from ringc.backends.dynapse1.experiments import characterize as ch
from ringc.backends.dynapse1.experiments import offsets, trim
from ringc.backends.dynapse1.experiments.host import EmulatorHost
from ringc.backends.dynapse1.violations import ERROR
from ringc.spec import load_spec

TRIM_SPEC = ROOT / "specs" / "dynapse1_ring120_trim.yaml"
NECK_SPEC = ROOT / "specs" / "dynapse1_neck_tuned.yaml"


def _errors(placement):
    return [v for v in drc(placement) if v.severity == ERROR]


def _with_dynapse1(spec, **changes):
    d1 = spec.targets.dynapse1.model_validate({**spec.targets.dynapse1.model_dump(), **changes})
    return spec.model_copy(update={"targets": spec.targets.model_copy(update={"dynapse1": d1})})


def test_the_trim_synapse_must_be_one_the_ring_does_not_use():
    spec = load_spec(TRIM_SPEC)
    with pytest.raises(ValueError, match="trim.synapse GABA_B: the ring already uses it.*GABA_A"):
        _with_dynapse1(spec, trim={"cam_slots": 12, "synapse": "GABA_B"})
    with pytest.raises(ValueError, match="trim.synapse AMPA: the ring already uses it"):
        _with_dynapse1(spec, trim={"cam_slots": 12, "synapse": "AMPA"})        # the cue's type
    _with_dynapse1(spec, trim={"cam_slots": 0, "synapse": "GABA_B"})           # no slots: nothing to share


def test_the_trim_reserve_counts_against_the_cam_until_it_is_filled():
    """The neck ring's pattern uses 40 of 64 entries: 30 trim slots would not fit, and the design
    rules say so at compile time, not when `ringc trim` writes the entries."""
    spec = _with_dynapse1(load_spec(NECK_SPEC), trim={"cam_slots": 30})
    overflow = [v for v in _errors(compile_placement(spec, load_board()).placement) if v.code == "DRC102"]
    assert overflow and "30 trim reserve" in overflow[0].message and overflow[0].used == 70
    fits = _with_dynapse1(load_spec(NECK_SPEC), trim={"cam_slots": 24})
    assert not _errors(compile_placement(fits, load_board()).placement)


def test_trim_entries_replace_the_last_ones_and_the_tables_deliver_them():
    placement = compile_placement(load_spec(TRIM_SPEC), load_board()).placement
    keys = offsets.ring_keys(placement)
    core = next(c for c in placement.cores if (c["chip"], c["core"]) == keys[0][:2])
    coarse, fine = (offsets.Sources(0, c, (5, 9), (rate, rate), {"chip": 0, "core": c, "bias_group": f"tonic-{c}",
                                                                 "biases": dict(core["biases"])})
                    for c, rate in ((2, 100.0), (3, 25.0)))
    first = offsets.with_trims(placement, [coarse, fine], {keys[0]: (5, 3), keys[1]: (2, 0)}, "GABA_A")
    again = offsets.with_trims(first, [coarse, fine], {keys[0]: (1, 2)}, "GABA_A")
    records = {(r["chip"], r["core"], r["neuron"]): r for r in again.neurons}
    tags = [e["tag"] for e in records[keys[0]]["cam"] if e["syn"] == "GABA_A"]
    assert tags == [2 * 256 + 5, 3 * 256 + 5, 3 * 256 + 9]          # one coarse, two fine, dealt in turn
    assert sum(e["syn"] == "GABA_A" for e in records[keys[1]]["cam"]) == 0
    assert [(r["core"], r["neuron"]) for r in again.neurons if r["role"] == "tonic"] == [(2, 5), (2, 9), (3, 5), (3, 9)]
    assert not _errors(again), _errors(again)[:3]          # the round trip: tables == connections
    alone = offsets.alone_configuration(offsets.with_trims(placement, [coarse], {keys[0]: (3,)}, "GABA_A"), "GABA_A")
    cams = {(r["chip"], r["core"], r["neuron"]): r["cam"] for r in alone.neurons}
    assert [e["syn"] for e in cams[keys[0]]] == ["GABA_A"] * 3 and cams[keys[1]] == []
    assert not alone.spike_generators and not _errors(alone)
    # a table that delivers what `connections` does not say is named with the tonic neuron (it raised)
    broken = again.document_copy()
    broken["connections"] = [c for c in broken["connections"] if tuple(c["pre"]) != (0, 3, 9)]
    missing = [v for v in _errors(type(again)(broken, again.board)) if v.code == "DRC110"]
    assert missing and all(v.where.startswith("tonic -> ring") for v in missing), missing


def test_a_trim_value_fits_its_slots_and_the_bisection_finds_a_monotone_neurons_value():
    """value // 4 coarse + value % 4 fine entries never exceed the free slots, and one more value
    would; the bisection finds, for a neuron whose rate falls by 1 Hz per step from 35 Hz (20 Hz at
    value 15), that value in a few readings, noise-free or with readings that miss by a standard
    error; with the rate between two values it settles on one of them."""
    for free in range(0, 13):
        top = offsets.largest_value(free, 4)
        assert all(v // 4 + v % 4 <= free for v in range(top + 1)) and top >= free
        assert (top + 1) // 4 + (top + 1) % 4 > free or any(v // 4 + v % 4 > free for v in range(top + 2))
    assert offsets.largest_value(12, 4) == 42 and offsets.largest_value(12, 1) == 12

    def find(value, noise, answer=15.0, sem=1.0, readings=8):
        rng = np.random.default_rng(0)
        low, high, top, seen = 0, 30, 30, []
        for _ in range(readings):
            rate = 20.0 + answer - value + noise * rng.standard_normal()
            seen.append(value)
            value, low, high = offsets.bisect(value, low, high, top, rate, sem, 20.0)
        return value, seen

    assert find(0, 0.0, sem=0.4)[0] == 15 and find(30, 0.0, sem=0.4)[0] == 15     # a step is 2.5 SEM
    assert abs(find(3, 1.0)[0] - 15) <= 2
    # the rate between two values, readings precise: it settles on one of the two and stays there
    value, seen = find(0, 0.0, answer=15.3, sem=0.1, readings=10)
    assert value in (15, 16) and seen[-3:] == [value] * 3, seen
    assert offsets.bisect(7, 0, 30, 30, 20.0, 0.0, 20.0) == (7, 7, 7)     # on the rate, no noise: settled


def test_tonic_sources_never_send_a_tag_the_rings_cores_listen_to():
    """Chosen by rate, but never the neuron whose tag an idle velocity slot listens to (C0c3n255:
    tag 1023): its spikes would reach the ring's velocity synapses."""
    placement = compile_placement(load_spec(TRIM_SPEC), load_board()).placement
    rates = np.full(256, 50.0)
    rates[255], rates[1:9] = 100.0, 90.0
    document = {"cores": [{"chip": 0, "core": 3, "biases_from": [0, 0], "dc_levels": [[2, 100]]}],
                "neurons": [{"chip": 0, "core": 3, "neuron": n, "rates_hz": [float(rates[n])]} for n in range(256)]}
    sources = offsets.tonic_sources(document, placement)
    assert 255 not in sources.neurons and sorted(sources.neurons) == list(range(1, 9))
    assert sources.core_record["biases"]["IF_DC_P"] == [2, 100]


@pytest.mark.long
def test_offset_trims_bring_the_ring_neurons_rates_together_through_the_host_alone(monkeypatch):
    """Measured through a host that has only apply and record: the chosen neurons' rates alone at
    the operating point spread with a CV of about 0.3 on a CV-0.2 chip; four rounds of trims bring
    the spread beyond the counts' noise below half of that, each neuron within its slots."""
    monkeypatch.setattr(offsets, "ROUNDS", 4)
    spec = load_spec(TRIM_SPEC)
    board = load_board()
    emulated, recorded = EmulatorHost(board, 2), []

    class Counted:              # every record the trim asks for, counted on its way to the chip
        board, label, chip, apply = emulated.board, emulated.label, emulated.chip, emulated.apply

        def record(self, duration_s, k_steps=()):
            recorded.append(duration_s)
            return emulated.record(duration_s, k_steps)

    host = OnlyTheHost(Counted())
    document = ch.characterize(host, compile_placement(spec, board).placement)
    chosen = compile_placement(spec, board, profile=trim.excitability_profile(document)).placement
    point = trim.set_operating_point(chosen, document)
    recorded.clear()
    result = offsets.offset_trim(host, point.placement, document, trim.TRIM_RATE_HZ)
    before, after = result.rounds[0], result.rounds[-1]
    assert before["population_cv_beyond_noise"] > 0.2
    assert after["population_cv_beyond_noise"] < 0.5 * before["population_cv_beyond_noise"], result.rounds
    assert abs(after["rate_median_hz"] - trim.TRIM_RATE_HZ) < 3.0
    records = {(r["chip"], r["core"], r["neuron"]): r for r in result.placement.neurons}
    counts = [sum(e["syn"] == "GABA_A" for e in records[k]["cam"]) for k in offsets.ring_keys(result.placement)]
    assert max(counts) <= 12 and sum(counts) > 100
    tonic = {(r["chip"], r["core"]) for r in result.placement.neurons if r["role"] == "tonic"}
    assert len(tonic) == 2 and tonic.isdisjoint({k[:2] for k in offsets.ring_keys(result.placement)})
    assert result.record["step_ratio"] == offsets.FINE_RATIO
    assert result.record["records"] == len(recorded) and result.record["chip_time_s"] == pytest.approx(sum(recorded))
    assert result.point.cores[0]["dc_A"] > point.cores[0]["dc_A"]       # raised to the quantile, and said so
    tags = {r["core"] * 256 + r["neuron"] for r in result.placement.neurons if r["role"] == "tonic"}
    assert 1023 not in tags and 0 not in tags
    assert not _errors(result.placement)


@pytest.mark.long
def test_ringc_trim_writes_the_offsets_it_set_and_counts_their_chip_time(tmp_path, capsys):
    """The command's path: its lines name the rounds and what was reached, the chip time counts
    the offset records, and the kept placement holds the trim entries, the sources and the record
    (it loads, and passes the design rules, as any placement)."""
    from ringc.backends.dynapse1.hardware.placement_file import load_placement
    from ringc.cli import main

    code = main(["trim", str(TRIM_SPEC), "--mismatch-seed", "3", "--positions", "1", "--keep-failed",
                 "-o", str(tmp_path / "t")])
    out = capsys.readouterr().out
    report = json.loads((tmp_path / "t" / "trim_report.json").read_text())
    assert code == (0 if report["trim"]["accepted"] else 1)
    assert "offset trims (GABA_A entries from tonic neurons, up to 12 per ring neuron" in out
    assert "before (median DC, no trim)" in out and "round 1:" in out
    assert "offset trims " in out.split("chip time:")[1].splitlines()[0]       # its records are chip time too
    kept = load_placement(tmp_path / "t" / "placement.json")
    offsets_record = kept.document["trim"]["offsets"]
    assert offsets_record["synapse"] == "GABA_A" and len(offsets_record["sources"]) == 2
    assert offsets_record["uncorrected"] == (offsets_record["rounds"][-1]["below_uncorrectable"]
                                             + offsets_record["rounds"][-1]["above_at_limit"])
    assert sum(r["role"] == "tonic" for r in kept.neurons) == 2 * offsets.TONIC_SOURCES
    assert not _errors(kept)
