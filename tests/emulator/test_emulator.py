"""DYNAP-SE1 emulator: the placement file drives it, exactly as the chip would."""
from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest
from helpers import RING40_SPEC

from ringc.backends.dynapse1 import Placement, compile_placement, load_board
from ringc.backends.dynapse1.emulator import Chip, HostSchedule, cue_trains
from ringc.backends.dynapse1.emulator.router import SYN_INDEX, Router
from ringc.backends.dynapse1.experiments.protocols import ChipSession, drift, velocity_sweep
from ringc.backends.dynapse1.hardware.board import hops
from ringc.cli import main
from ringc.errors import InputError
from ringc.spec import load_spec

BOARD = load_board()


@pytest.fixture(scope="module")
def placement():
    return compile_placement(load_spec(RING40_SPEC), BOARD).placement


def cue(placement, population=3, duration_s=1.0):
    angle = math.radians(placement.rings[0]["population_angle_deg"][population])
    return cue_trains(placement, "dynapse1_ring40", angle, 0.0, duration_s)


def test_router_delivers_exactly_the_intended_connections_when_idle(placement):
    """k = 0: every velocity slot is idle and delivers nothing; the rest is `connections`."""
    router = Router(placement)
    d = router.deliveries(0)
    got = {}
    for s in range(router.n_sources):
        for e in range(d.indptr[s], d.indptr[s + 1]):
            got[s, int(d.post[e]), int(d.syn[e])] = int(d.count[e])
    gen = {f"gen:{g}": router.n_neurons + j for j, g in enumerate(router.generator_ids)}
    want = {}
    for c in placement.connections:
        pre = gen[c["pre"]] if isinstance(c["pre"], str) else router.index[tuple(c["pre"])]
        want[pre, router.index[tuple(c["post"])], SYN_INDEX[c["syn"]]] = c["count"]
    assert got == want


def test_router_adds_exactly_the_ranked_velocity_connections(placement):
    router = Router(placement)
    base = router.deliveries(0)
    for k in (3, -5):
        d = router.deliveries(k)
        assert d.count.sum() - base.count.sum() == len(placement.neurons) * abs(k)
        entries = router.velocity_entries(k)
        assert {v["direction"] for v in entries} == {int(np.sign(k))} and max(v["rank"] for v in entries) == abs(k)


def test_same_seed_same_spikes_other_seed_other_chip(placement):
    schedule = HostSchedule(trains=cue(placement))
    a = Chip(placement, mismatch_seed=4).run(2.0, schedule, noise_seed=1)
    b = Chip(placement, mismatch_seed=4).run(2.0, schedule, noise_seed=1)
    c = Chip(placement, mismatch_seed=5).run(2.0, schedule, noise_seed=1)
    assert len(a.events) > 1000 and np.array_equal(a.events, b.events)
    assert not np.array_equal(a.events, c.events)
    assert a.events.dtype.names == ("chip", "core", "neuron", "t_us")


def test_aliasing_injected_into_the_tables_changes_the_activity(placement):
    """A neuron on chip 1 with a ring neuron's id, routed into the ring's core: its
    spikes reach that ring neuron's listeners, as on the chip (CAM clash)."""
    edited = placement.document_copy()
    twin = copy.deepcopy(edited["neurons"][5])
    twin.update(chip=1, cam=[], sram=[{"target_chip": 0, "core_mask": 1, "virtual_core": 0, **hops(BOARD, 1, 0)}],
                ring="", bias_group="twin")
    edited["neurons"].append(twin)
    edited["cores"].append({**copy.deepcopy(edited["cores"][0]), "chip": 1, "bias_group": "twin"})
    aliased = Placement(edited, BOARD)
    schedule = HostSchedule(trains=cue(placement))
    clean = Chip(placement, 2).run(2.0, schedule, noise_seed=1)
    dirty = Chip(aliased, 2).run(2.0, schedule, noise_seed=1)
    ring = dirty.neuron_index < len(placement.neurons)
    assert np.bincount(clean.neuron_index, minlength=40).tolist() != \
        np.bincount(dirty.neuron_index[ring], minlength=40).tolist()


def test_idle_slots_deliver_nothing_even_if_written_into_the_file(placement):
    """Removing the idle velocity slots from the CAMs changes nothing at k = 0."""
    edited = placement.document_copy()
    for r in edited["neurons"]:
        r["cam"] = r["cam"][:-8]
    edited["velocity"]["connections"] = []
    stripped = Placement(edited, BOARD)
    schedule = HostSchedule(trains=cue(placement))
    a = Chip(placement, 3).run(1.5, schedule, noise_seed=2)
    b = Chip(stripped, 3).run(1.5, schedule, noise_seed=2)
    assert np.array_equal(a.events, b.events)


def test_time_step_above_a_tenth_of_a_millisecond_is_refused(placement):
    with pytest.raises(InputError):
        Chip(placement, dt_s=2e-4)


@pytest.mark.parametrize("duration", [float("nan"), -0.5, float("inf"), "1 s"])
def test_a_duration_that_is_not_seconds_is_refused_before_any_step(placement, duration):
    with pytest.raises(InputError, match="expected a finite number of seconds >= 0"):
        Chip(placement).run(duration)


def test_bump_persists_after_the_cue_and_drifts_at_most_one_population(placement):
    """Default biases and CV 0.2 mismatch, three chips, every population cued: 1 s cue, 5 s free."""
    pooled, lost = [], []
    for seed in (0, 1, 2):
        result = drift(ChipSession(placement, mismatch_seed=seed))
        pooled += [e for window in result["error_populations"] for e in window]
        lost.append(result["bump_lost_fraction"])
    assert lost == [0.0, 0.0, 0.0]
    assert np.median(pooled) <= 1.0


@pytest.mark.long
def test_speed_rises_with_connections_and_stops_when_they_are_removed(placement):
    session = ChipSession(placement, mismatch_seed=1)
    sweep = velocity_sweep(session, repetitions=1)
    means = [x["mean_deg_s"] for x in sweep["per_k"]]
    assert abs(means[0]) < 1.0                                    # k = 0: the bump stays
    assert all(b >= a - 5.0 for a, b in zip(means, means[1:]))    # monotonic (5 deg/s tolerance)
    assert means[-1] > 500.0
    moving = sweep["weighted_fit_moving"]
    assert moving is not None and moving["slope_deg_s_per_connection"] > 100.0
    _, trace = session.run(12.0, 0, k_steps=[(2.0, 6), (9.0, 0)])
    from ringc.analysis.populations import angular_speed

    assert math.degrees(angular_speed(trace, 2.5, 9.0)) > 500.0
    assert abs(math.degrees(angular_speed(trace, 9.5, 12.0))) < 5.0   # removed: it stops


def test_negative_k_moves_the_bump_the_other_way(placement):
    from ringc.analysis.populations import angular_speed

    session = ChipSession(placement, mismatch_seed=1)
    forward = angular_speed(session.run(9.0, 0, k_steps=[(2.0, 6)])[1], 2.5, 9.0)
    backward = angular_speed(session.run(9.0, 0, k_steps=[(2.0, -6)])[1], 2.5, 9.0)
    assert forward > 0 > backward


@pytest.mark.long
def test_cli_protocol_calibrate_and_track(tmp_path, capsys):
    out = tmp_path / "chip"
    assert main(["run", str(RING40_SPEC), "--target", "dynapse1", "--protocol", "translation", "-o", str(out),
                 "--plot"]) == 0
    result = json.loads((out / "translation.json").read_text())
    assert result["phases"]["translation"]["speed_deg_s"] > 100 and (out / "translation.png").stat().st_size > 0
    assert main(["compile", str(RING40_SPEC), "--target", "dynapse1", "-o", str(out)]) == 0
    capsys.readouterr()
    assert main(["calibrate", "--placement", str(out / "placement.json"), "--repetitions", "1", "--mismatch-seed", "1",
                 "--allow-nonlinear"]) == 0
    printed = capsys.readouterr().out
    assert "emulated chip: mismatch seed 1 (--mismatch-seed)" in printed
    calibrated = json.loads((out / "placement.json").read_text())
    k_max = max(int(k) for k in calibrated["velocity"]["speed_table_deg_s"])
    assert f"  {-k_max}: " in printed and f"  {k_max}: " in printed      # the table's -K..K, as stored
    assert calibrated["velocity"]["deg_per_s_per_connection"] > 0
    assert main(["check", str(out / "placement.json")]) == 0       # still passes the DRC
    velocity = tmp_path / "v.csv"
    velocity.write_text("time [s],velocity [deg/s]\n0,0\n1.5,2000\n3,0\n")
    capsys.readouterr()
    assert main(["run", "--target", "dynapse1", "--placement", str(out / "placement.json"), "--velocity",
                 str(velocity), "--duration", "4", "--mismatch-seed", "1"]) == 0
    assert "error vs truth: MAE" in capsys.readouterr().out


def test_tracking_without_calibration_is_a_clear_input_error(tmp_path, capsys):
    velocity = tmp_path / "v.csv"
    velocity.write_text("time [s],velocity [deg/s]\n0,0\n1.5,20\n")
    assert main(["run", str(RING40_SPEC), "--target", "dynapse1", "--velocity", str(velocity), "--duration", "2"]) == 2
    err = capsys.readouterr().err
    assert f"ringc calibrate {RING40_SPEC} --target dynapse1 -o cal" in err and "--placement cal/placement.json" in err


def test_run_and_calibrate_without_input_are_input_errors(capsys):
    assert main(["run"]) == 2
    assert main(["calibrate"]) == 2
    assert main(["run", "--target", "dynapse1", "--placement", "missing.json"]) == 2
    assert "missing.json" in capsys.readouterr().err


@pytest.mark.long
def test_compare_prints_brian2_and_the_chip_side_by_side(placement, tmp_path, capsys):
    path = placement.with_velocity(deg_per_s_per_connection=430.0).write(tmp_path / "placement.json")
    velocity = tmp_path / "v.csv"
    velocity.write_text("time [s],velocity [deg/s]\n0,0\n1.2,60\n2.2,0\n")
    capsys.readouterr()
    assert main(["run", str(RING40_SPEC), "--compare", "--placement", str(path), "--velocity", str(velocity),
                 "--duration", "3", "-o", str(tmp_path / "cmp")]) == 0
    captured = capsys.readouterr()
    out = captured.out
    assert "Brian2" in out and "DYNAP-SE1 emu" in out and "MAE (deg)" in out and "calibrated now" not in out
    assert "Brian2: simulating 3 s" in captured.err and "simulating 3 s 100.0%" in captured.err     # not silent
    assert "DYNAP-SE1 emulator: tracking 3 s" in captured.err
    result = json.loads((tmp_path / "cmp" / "compare.json").read_text())
    assert result["brian2"]["neurons"] == result["dynapse1"]["neurons"] == 40


def test_a_batch_of_runs_gives_each_run_s_own_spikes(placement):
    """run_batch: B copies of the chip in one compiled call, each with its own k(t), cue, initial
    state and analog noise, give exactly the spikes of B separate runs."""
    chip = Chip(placement, mismatch_seed=2)
    schedules = [HostSchedule([(0.5, 4), (1.2, 0)], cue(placement, 0)), HostSchedule([], cue(placement, 5)),
                 HostSchedule([(0.3, -8)], cue(placement, 7))]
    seeds = [11, None, 13]
    alone = [chip.run(1.5, s, init_seed=seed, noise_seed=seed or 0) for s, seed in zip(schedules, seeds)]
    together = chip.run_batch(1.5, schedules, seeds, [seed or 0 for seed in seeds])
    assert BOARD.layout.membrane_noise_A > 0          # with analog noise on
    for a, b in zip(alone, together):
        assert len(a.events) > 100 and np.array_equal(a.events, b.events)
    session = ChipSession(placement, mismatch_seed=2)
    jobs = [(0, [(0.5, 4)], 3), (4, [], 4)]
    for (q, steps, seed), (run, _) in zip(jobs, session.run_many(1.5, jobs)):
        assert np.array_equal(run.events, session.run(1.5, q, steps, seed=seed)[0].events)


def test_a_host_reset_silences_the_ring_then_a_cue_restarts_it_where_cued(placement):
    """HostSchedule.resets: IF_TAU1_N at its maximum on the ring's cores (the group's reset) stops
    every spike within a few ms; afterwards a cue at another population starts the bump there
    (where frozen mismatch may then move it: README).
    Outside the reset the spikes are those of a run without it."""
    session = ChipSession(placement, mismatch_seed=1)
    plain, _ = session.run(4.0, 0, seed=2)
    reset, trace = session.run(4.0, 0, later_cues=[(float(session.angles[5]), 2.3, 0.5)], resets=[(2.0, 2.3)],
                               seed=2)
    assert np.array_equal(reset.time_s[reset.time_s < 2.0], plain.time_s[plain.time_s < 2.0])
    assert np.sum((plain.time_s >= 2.02) & (plain.time_s < 2.3)) > 0
    assert np.sum((reset.time_s >= 2.02) & (reset.time_s < 2.3)) == 0
    during_cue = trace.counts[int(2.3 / 0.05):int(2.8 / 0.05)].sum(axis=0)     # later, mismatch may move it
    assert during_cue.argmax() in (4, 5, 6), during_cue
