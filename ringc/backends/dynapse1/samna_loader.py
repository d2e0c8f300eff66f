"""Program a DYNAP-SE1 board with samna from a ringc placement, run the cue and the velocity
connections, record spikes.

`ringc compile --target dynapse1 -o DIR` copies this file verbatim to DIR/samna/load_on_board.py.
It needs only samna (its DYNAP-SE1 API, samna 0.17 as INI's dynapse1utils pins it), numpy and
the placement.json of DIR (one folder up). Every table is written straight from the placement:
the CAM entries (listen_core_id, listen_neuron_id, syn_type) slot by slot, the SRAM destinations
(target_chip_id, in_use, virtual_core_id, core_mask, sx, sy, dx, dy) in the slots the board leaves
free, so rings spread over chips with virtual cores work (cAER's netparser cannot express them).

    import load_on_board as board
    model = board.open_board()
    state = board.configure(model)                 # CAM, SRAM, biases, the cue on the FPGA
    board.set_velocity(model, state, 4)            # k = +4: four velocity connections per neuron
    events = board.record(model, state, 3.0)       # [(chip_id, core_id, neuron_id, timestamp_us)]
    board.write_events("recording.csv", events)    # `ringc decode --placement ... --events ...`

`python load_on_board.py` runs the paper's translation protocol on the first board found: 2 s
without velocity connections (cue in the first 1 s), 7 s at k = +K, 3 s without, and writes
recording.csv beside this file. The API used (field and method names) is samna's DYNAP-SE1 API as
INI's dynapse1utils / netgen and the paper group's scripts use it. Known hazards (INI's notes):
apply_configuration resets the biases, so they are sent again after every apply; with repeat mode
off the FPGA plays a preloaded stimulus twice (the recording is cut at the run's end)."""
import json
import os
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
PLACEMENT = os.path.join(HERE, os.pardir, "placement.json")


def fpga(placement):
    """The board's FPGA figures the placement was made for (its target section): the ISI unit is
    isi_base clock cycles (900 at 90 MHz: 10 us); ISIs below 2^16 - 1, fewer than 2^15 - 1 events."""
    f = placement["target"]["fpga"]
    return {"isi_base": int(f["isi_base"]), "tick_s": f["isi_base"] / f["clock_hz"],
            "max_isi_ticks": int(f["isi_max_ticks"]), "max_events": int(f["max_stimulus_events"])}


def load_placement(path=PLACEMENT):
    with open(path, encoding="utf-8") as handle:
        placement = json.load(handle)
    if placement.get("format") != "ringc.dynapse1.placement":
        raise ValueError(f"{path}: expected a ringc DYNAP-SE1 placement (format ringc.dynapse1.placement)")
    return placement


def sram_slots(placement):
    """The SRAM slots a neuron's destinations go to, in order: those the board does not reserve."""
    reserved = set(placement["target"].get("reserved_sram", []))
    return [slot for slot in range(placement["target"]["sram_per_neuron"]) if slot not in reserved]


def _syn_types():
    import samna.dynapse1 as se1

    return {name: getattr(se1.Dynapse1SynType, name) for name in ("AMPA", "NMDA", "GABA_A", "GABA_B")}


def write_cam(config, placement):
    """Every placed neuron's CAM slot i <- the placement's cam[i]: tag = core * 256 + neuron of the
    source (or of the FPGA spike generator), so listen_core_id = tag // 256, listen_neuron_id = tag % 256."""
    syn = _syn_types()
    for record in placement["neurons"]:
        if len(record["cam"]) > placement["target"]["cam_per_neuron"]:
            raise ValueError(f"C{record['chip']}c{record['core']}n{record['neuron']}: {len(record['cam'])} CAM entries, "
                             f"{placement['target']['cam_per_neuron']} on the chip (the design-rule check refuses this)")
        neuron = config.chips[record["chip"]].cores[record["core"]].neurons[record["neuron"]]
        for slot, entry in enumerate(record["cam"]):
            cam = neuron.synapses[slot]
            cam.listen_core_id = entry["tag"] // 256
            cam.listen_neuron_id = entry["tag"] % 256
            cam.syn_type = syn[entry["syn"]]


def write_sram(config, placement):
    """Every placed neuron's destinations, in the slots sram_slots() names, marked in use."""
    slots = sram_slots(placement)
    for record in placement["neurons"]:
        if len(record["sram"]) > len(slots):
            raise ValueError(f"C{record['chip']}c{record['core']}n{record['neuron']}: {len(record['sram'])} SRAM entries, "
                             f"{len(slots)} free slots (the design-rule check refuses this)")
        neuron = config.chips[record["chip"]].cores[record["core"]].neurons[record["neuron"]]
        for slot, entry in zip(slots, record["sram"]):
            destination = neuron.destinations[slot]
            destination.target_chip_id = entry["target_chip"]
            destination.in_use = True
            destination.virtual_core_id = entry["virtual_core"]
            destination.core_mask = entry["core_mask"]
            destination.sx, destination.sy = entry["sx"], entry["sy"]
            destination.dx, destination.dy = entry["dx"], entry["dy"]


def send_biases(model, placement):
    """Each used core's 25 biases as its parameter group (values set in place: assigning a new
    Dynapse1Parameter into param_map does not take, INI's notes)."""
    import samna.dynapse1 as se1

    for core in placement["cores"]:
        group = se1.Dynapse1ParameterGroup()
        for name, (coarse, fine) in core["biases"].items():
            group.param_map[name].coarse_value = int(coarse)
            group.param_map[name].fine_value = int(fine)
        model.update_parameter_group(group, core["chip"], core["core"])


def stimulus(placement, start_s=0.0):
    """The FPGA spike generators' regular trains (placement spike_generators' schedules) as
    (time_s, generator) pairs in time order; isi_ticks 0 is a silent generator."""
    tick_s, limit = fpga(placement)["tick_s"], fpga(placement)["max_events"]
    events = []
    for generator in placement["spike_generators"]:
        schedule = generator.get("schedule") or {}
        ticks = int(schedule.get("isi_ticks") or 0)
        if schedule.get("kind") != "regular" or ticks <= 0:
            continue
        start, stop = start_s + schedule["start_s"], start_s + schedule["stop_s"]
        count = int(np.ceil((stop - start) / (ticks * tick_s) - 1e-9))
        events += [(start + i * ticks * tick_s, generator) for i in range(count)]
    events.sort(key=lambda event: (event[0], event[1]["id"]))
    if len(events) > limit:
        raise ValueError(f"{len(events)} FPGA events: the spike generator holds at most {limit}")
    return events


def cue_end_s(placement):
    """When the last FPGA train ends: the generator is stopped then (a stimulus played without
    repeat runs twice otherwise, INI's notes)."""
    return max((g["schedule"]["stop_s"] for g in placement["spike_generators"] if g.get("schedule")), default=0.0)


def fpga_events(placement, start_s=0.0):
    """samna FpgaSpikeEvents of stimulus(): neuron_id = generator id, isi in ticks since the previous
    event (the first: since start), the generator's target chip and core mask."""
    import samna.dynapse1 as se1

    figures = fpga(placement)
    out, previous = [], 0
    for time_s, generator in stimulus(placement, start_s):
        tick = int(round(time_s / figures["tick_s"]))
        isi = tick - previous
        if isi > figures["max_isi_ticks"]:
            raise ValueError(f"an ISI of {isi} ticks ({isi * figures['tick_s']:g} s) exceeds the FPGA's "
                             f"{figures['max_isi_ticks']}: start the cue earlier")
        event = se1.FpgaSpikeEvent()
        event.core_mask = generator["core_mask"]
        event.target_chip = generator["target_chip"]
        event.neuron_id = generator["id"]
        event.isi = isi
        out.append(event)
        previous = tick
    return out


def load_cue(model, placement):
    """Preload the cue into the FPGA spike generator (variable ISI mode, no repeat)."""
    generator = model.get_fpga_spike_gen()
    generator.set_variable_isi_mode(True)
    generator.preload_stimulus(fpga_events(placement))
    generator.set_isi_multiplier(fpga(placement)["isi_base"])
    generator.set_repeat_mode(False)
    return generator


def configure(model, placement=None):
    """Write every table from the placement, send the biases, load the cue; returns the state
    set_velocity and record need."""
    import samna.dynapse1 as se1

    placement = placement or load_placement()
    config = se1.Dynapse1Configuration()
    write_cam(config, placement)
    write_sram(config, placement)
    model.apply_configuration(config)
    send_biases(model, placement)           # after the apply, which resets them
    generator = load_cue(model, placement)
    return {"placement": placement, "config": config, "generator": generator, "k": 0}


def velocity_slots(placement, k):
    """{(chip, core, neuron, cam slot): (tag, syn)} of the velocity CAM slots at signed k: a
    connection is present when its direction is sign(k) and its rank <= |k|; otherwise the slot
    keeps its resting entry (placement cam[slot], a tag no neuron sends)."""
    resting = {(r["chip"], r["core"], r["neuron"]): r["cam"] for r in placement["neurons"]}
    out = {}
    for c in placement["velocity"]["connections"]:
        where = (*c["neuron"], c["cam_slot"])
        rest = resting[tuple(c["neuron"])][c["cam_slot"]]
        out.setdefault(where, (rest["tag"], rest["syn"]))
        if k != 0 and c["direction"] == (1 if k > 0 else -1) and c["rank"] <= abs(k):
            out[where] = (c["tag"], c["syn"])
    return out


def set_velocity(model, state, k):
    """Rewrite the reserved velocity CAM slots for signed k and apply (then the biases again)."""
    syn = _syn_types()
    placement, config = state["placement"], state["config"]
    for (chip, core, neuron, slot), (tag, kind) in velocity_slots(placement, k).items():
        cam = config.chips[chip].cores[core].neurons[neuron].synapses[slot]
        cam.listen_core_id, cam.listen_neuron_id, cam.syn_type = tag // 256, tag % 256, syn[kind]
    model.apply_configuration(config)
    send_biases(model, placement)
    state["k"] = k


def spikes(events):
    """(chip_id, core_id, neuron_id, timestamp_us) of the Spike events (other event types dropped)."""
    return [(e.chip_id, e.core_id, e.neuron_id, e.timestamp) for e in events if hasattr(e, "neuron_id")]


def start_run(model, state):
    """A neuron-select graph on the placed neurons, the board's clock reset, what it buffered
    dropped, the cue started; returns (graph, sink, wall start)."""
    import samna
    import samna.graph

    graph = samna.graph.EventFilterGraph()
    sink = samna.BasicSinkNode_dynapse1_dynapse1_event()
    _, selector, _ = graph.sequential([model.get_source_node(), "Dynapse1NeuronSelect", sink])
    selector.set_neurons([(r["chip"], r["core"], r["neuron"]) for r in state["placement"]["neurons"]])
    graph.start()
    model.get_dynapse1_api().reset_timestamp()
    sink.get_events()                                   # drop what came before the reset
    state["generator"].start()
    state["cue_running"] = True
    return graph, sink, time.monotonic()


def poll(state, sink, elapsed_s):
    """The spikes since the last poll; stops the cue once its trains have ended."""
    if state.get("cue_running") and elapsed_s >= cue_end_s(state["placement"]):
        state["generator"].stop()
        state["cue_running"] = False
    return spikes(sink.get_events())


def stop_run(state, graph):
    state["generator"].stop()
    state["cue_running"] = False
    graph.stop()


def record(model, state, seconds, k_steps=(), poll_s=0.01):
    """Start the cue and record the placed neurons for `seconds`; k_steps: [(t_s, k)] velocity
    changes during the run. Returns [(chip_id, core_id, neuron_id, timestamp_us)], timestamps from
    the start of the run, in time order."""
    graph, sink, start = start_run(model, state)
    steps = sorted(k_steps)
    events = []
    try:
        while (now := time.monotonic() - start) < seconds:
            while steps and steps[0][0] <= now:
                set_velocity(model, state, steps.pop(0)[1])
            events += poll(state, sink, now)
            time.sleep(poll_s)
        events += poll(state, sink, seconds)
    finally:
        stop_run(state, graph)
    return sorted((e for e in events if e[3] <= seconds * 1e6), key=lambda e: e[3])


def write_events(path, events):
    """The recording as ringc reads it: chip_id, core_id, neuron_id, timestamp [us]."""
    with open(path, "w", encoding="utf-8") as handle:
        handle.write("chip_id [index],core_id [index],neuron_id [index],timestamp [us]\n")
        for chip, core, neuron, timestamp in events:
            handle.write(f"{chip},{core},{neuron},{timestamp}\n")
    return path


def open_board():
    """The first DYNAP-SE1 board samna finds."""
    import samna
    import samna.device

    devices = samna.device.get_unopened_devices()
    if not devices:
        raise RuntimeError("samna finds no unopened board (is it plugged in, and not opened by another program?)")
    return samna.device.open_device(devices[0])


def translation(model, placement=None, out=os.path.join(HERE, "recording.csv")):
    """The paper's translation protocol: k = 0 for 2 s (cue 0-1 s), k = +K for 7 s, k = 0 for 3 s."""
    state = configure(model, placement)
    k_max = max((c["rank"] for c in state["placement"]["velocity"]["connections"]), default=0)
    events = record(model, state, 12.0, k_steps=[(2.0, k_max), (9.0, 0)])
    return write_events(out, events), len(events)


if __name__ == "__main__":
    path, count = translation(open_board())
    print(f"wrote {path}: {count} spikes; decode with `ringc decode --placement {PLACEMENT} --events {path}`")
