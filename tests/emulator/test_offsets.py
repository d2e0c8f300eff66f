"""Per-neuron offset trims (issue 28, experiments/offsets.py): CAM entries from tonic neurons of a
spare core, counted from the chip's own measurements, bring the ring neurons' rates alone
together; the trim type is one nothing else on the ring uses; the reserve counts against the CAM;
the tables always deliver what `connections` says."""
from __future__ import annotations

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


@pytest.mark.long
def test_offset_trims_bring_the_ring_neurons_rates_together_through_the_host_alone(monkeypatch):
    """Measured through a host that has only apply and record: the chosen neurons' rates alone at
    the operating point spread with a CV of about 0.3 on a CV-0.2 chip; four rounds of trims bring
    the spread beyond the counts' noise below half of that, each neuron within its slots."""
    monkeypatch.setattr(offsets, "ROUNDS", 4)
    spec = load_spec(TRIM_SPEC)
    board = load_board()
    host = OnlyTheHost(EmulatorHost(board, 2))
    document = ch.characterize(host, compile_placement(spec, board).placement)
    chosen = compile_placement(spec, board, profile=trim.excitability_profile(document)).placement
    point = trim.set_operating_point(chosen, document)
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
    assert result.record["records"] == offsets.REPEATS * len(result.rounds) <= offsets.REPEATS * 6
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
    assert code in (0, 1)
    assert "offset trims (GABA_A entries from tonic neurons, up to 12 per ring neuron" in out
    assert "before (median DC, no trim)" in out and "round 1:" in out
    assert "offset trims " in out.split("chip time:")[1].splitlines()[0]       # its records are chip time too
    kept = load_placement(tmp_path / "t" / "placement.json")
    offsets_record = kept.document["trim"]["offsets"]
    assert offsets_record["synapse"] == "GABA_A" and len(offsets_record["sources"]) == 2
    assert offsets_record["records"] == offsets.REPEATS * len(offsets_record["rounds"])
    assert sum(r["role"] == "tonic" for r in kept.neurons) == 2 * offsets.TONIC_SOURCES
    assert not _errors(kept)
