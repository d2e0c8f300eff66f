"""Program a DYNAP-SE1 board with samna from a ringc placement, run the cue and the velocity
connections, record spikes.

`ringc compile --target dynapse1 -o DIR` copies this file verbatim to DIR/samna/load_on_board.py
(README.md beside it says what each file is). It needs only samna (its DYNAP-SE1 API, samna 0.17
as INI's dynap-se1 README pins it) and the placement.json of DIR (one folder up). Every table is
written straight from the placement: the CAM entries (listen_core_id, listen_neuron_id, syn_type)
slot by slot, the SRAM destinations (target_chip_id, in_use, virtual_core_id, core_mask, sx, sy,
dx, dy) in the slots the board leaves free, so rings spread over chips with virtual cores work
(cAER's netparser cannot express them), and each used core's 25 biases in the configuration's
parameter groups, so every apply carries them.

    import load_on_board as board
    model = board.open_board()
    state = board.configure(model)                 # CAM, SRAM, biases, the cue on the FPGA
    board.set_velocity(model, state, 4)            # k = +4: four velocity connections per neuron
    events = board.record(model, state, 3.0)       # [(chip_id, core_id, neuron_id, timestamp_us)]
    board.write_events("recording.csv", events)    # `ringc decode --placement ... --events ...`

`python load_on_board.py` runs the paper's translation protocol on the first board found: 2 s
without velocity connections (cue in the first 1 s), 7 s at k = +K, 3 s without, and writes
recording.csv beside this file, its first line the metadata `ringc decode` reads. `--check` stops
before a board is opened. The API used (field and method names) is samna's DYNAP-SE1 API as INI's
dynapse1utils / netgen and the paper group's scripts use it (sources: ringc's docs/samna.md).
Known hazards (INI's notes): a new configuration overrides the biases, so they are copied into it
(and sent again after the apply); with repeat mode off the FPGA plays a preloaded stimulus twice
(the generator is stopped when the cue ends, the recording cut at the run's end).

Length (over 500 lines): this file must stand alone, since it is copied beside a placement as
load_on_board.py with samna and placement.json its only inputs; every call a board session makes
through samna is here."""
import argparse
import json
import math
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
PLACEMENT = os.path.join(HERE, os.pardir, "placement.json")
RECORDING = os.path.join(HERE, "recording.csv")
WRITTEN_FOR = (0, 17)        # samna 0.17: INI's dynap-se1 README ("Install Samna version 0.17", 0.17.4 on macOS)
MAX_PLACEMENT_BYTES = 256 * 2**20
METADATA_PREFIX = "# ringc-recording: "
INSTALL = ("install SynSense's samna 0.17 (`pip install samna==0.17`; PyPI's wheels are stubs that fetch the package "
           "from SynSense's index, see https://synsense-sys-int.gitlab.io/samna)")


class BundleError(Exception):
    """A missing samna, a bad placement file or output path: one line, exit 2."""


def require_samna():
    """Import samna's DYNAP-SE1 modules; returns a warning about its version, or None. samna.__version__
    is how SynSense's Rockpool tells a usable samna from a leftover stub (rockpool/utilities/
    backend_management.py, check_samna_available); this loader compares its major.minor with 0.17."""
    try:
        import samna
        import samna.device  # noqa: F401
        import samna.dynapse1  # noqa: F401
        import samna.graph  # noqa: F401
    except ImportError as exc:
        raise BundleError(f"samna's DYNAP-SE1 API is not importable here ({exc}): {INSTALL}") from None
    return version_warning(getattr(samna, "__version__", None))


def version_warning(version):
    """None when `version` is samna 0.17.x; otherwise what may differ."""
    written = ".".join(map(str, WRITTEN_FOR))
    if not isinstance(version, str):
        return f"samna has no __version__: cannot tell whether it is samna {written}, which this loader was written against"
    parts = version.split(".")
    try:
        major_minor = (int(parts[0]), int(parts[1]))
    except (IndexError, ValueError):
        return f"samna {version!r}: not a version this loader can read; it was written against samna {written}"
    if major_minor != WRITTEN_FOR:
        return (f"samna {version}: this loader was written against samna {written} (INI's dynap-se1 README); "
                "samna.dynapse1's names may differ in this one, and configure() stops if a field does not take")
    return None


def load_placement(path=PLACEMENT):
    """placement.json, bounded (size, nesting, number length) before it is trusted."""
    try:
        if not os.path.isfile(path):
            raise BundleError(f"{path}: expected a ringc placement.json (`ringc compile SPEC --target dynapse1 -o DIR`)")
        if os.path.getsize(path) > MAX_PLACEMENT_BYTES:
            raise BundleError(f"{path}: larger than {MAX_PLACEMENT_BYTES >> 20} MB; not a placement")
        with open(path, encoding="utf-8") as handle:
            placement = json.load(handle)
    except (OSError, UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise BundleError(f"{path}: cannot read it as JSON ({type(exc).__name__}: {str(exc)[:200]})") from None
    if not isinstance(placement, dict) or placement.get("format") != "ringc.dynapse1.placement":
        raise BundleError(f"{path}: expected a ringc DYNAP-SE1 placement (format ringc.dynapse1.placement)")
    missing = [k for k in ("target", "neurons", "cores", "spike_generators", "velocity") if k not in placement]
    if missing:
        raise BundleError(f"{path}: expected the sections {', '.join(missing)} of a placement")
    return placement


def fpga(placement):
    """The board's FPGA figures the placement was made for (its target section): the ISI unit is
    isi_base clock cycles (900 at 90 MHz: 10 us); ISIs below 2^16 - 1, fewer than 2^15 - 1 events."""
    f = placement["target"]["fpga"]
    return {"isi_base": int(f["isi_base"]), "tick_s": f["isi_base"] / f["clock_hz"],
            "max_isi_ticks": int(f["isi_max_ticks"]), "max_events": int(f["max_stimulus_events"])}


def top_weights(placement):
    """[(chip, core, name)] of the weight biases (PS_WEIGHT_*) set at the top of their range (coarse 7,
    fine 255). ringc puts a weight's current at its maximum and the synapse gain (NPDPI*_THR) where the
    weight needs it (ringc/backends/dynapse1/biases.py), so such a weight has no headroom left in its bias."""
    target = placement["target"]
    top = (len(target.get("coarse_max_current_A", [0] * 8)) - 1, int(target.get("fine_steps", 256)) - 1)
    names = sorted(set(target.get("weight_bias", {}).values())) or [
        "PS_WEIGHT_EXC_F_N", "PS_WEIGHT_EXC_S_N", "PS_WEIGHT_INH_F_N", "PS_WEIGHT_INH_S_N"]
    return [(c["chip"], c["core"], name) for c in sorted(placement["cores"], key=lambda c: (c["chip"], c["core"]))
            for name in names if tuple(c["biases"].get(name, ())) == top]


def weight_lines(placement):
    """What the loader prints before it programs a board: the weights at the top of their range."""
    found = top_weights(placement)
    if not found:
        return ["no weight bias is at the top of its range"]
    cores = {}
    for chip, core, name in found:
        cores.setdefault(f"C{chip}c{core}", []).append(name)
    listed = "; ".join(f"{where}: {', '.join(names)}" for where, names in cores.items())
    return [f"weight biases at the top of their range (coarse 7, fine 255): {listed}",
            "  (ringc puts a weight at its largest current and sets the synapse gain NPDPI*_THR_* for the weight it "
            "needs; a chip whose synapses are weaker has no headroom in these biases: raise the gain bias)"]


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


def write_biases(config, placement):
    """Each used core's 25 biases into the configuration's parameter group, so an apply carries them
    (INI: a new configuration overrides the biases; dynapse1utils' apply_biases_from_configuration
    copies them into it). Values are set in place: param_map hands out a copy of the map whose values
    are the group's parameters, so `param_map[name] = Dynapse1Parameter(...)` is lost (INI's
    basic_test_no_utils.py: "not work")."""
    for core in placement["cores"]:
        params = config.chips[core["chip"]].cores[core["core"]].parameter_group.param_map
        for name, (coarse, fine) in core["biases"].items():
            params[name].coarse_value = int(coarse)
            params[name].fine_value = int(fine)


def written_differences(config, placement):
    """What the configuration holds that the placement does not say (read back field by field): a field
    that does not take in this samna shows here before the board is programmed."""
    syn, slots, out = _syn_types(), sram_slots(placement), []
    for r in placement["neurons"]:
        neuron = config.chips[r["chip"]].cores[r["core"]].neurons[r["neuron"]]
        where = f"C{r['chip']}c{r['core']}n{r['neuron']}"
        for slot, entry in enumerate(r["cam"]):
            cam = neuron.synapses[slot]
            if (cam.listen_core_id, cam.listen_neuron_id) != divmod(entry["tag"], 256) or cam.syn_type != syn[entry["syn"]]:
                out.append(f"{where} CAM {slot}")
        for slot, entry in zip(slots, r["sram"]):
            d = neuron.destinations[slot]
            got = (d.target_chip_id, d.virtual_core_id, d.core_mask, int(d.sx), int(d.sy), d.dx, d.dy)
            want = tuple(int(entry[k]) for k in ("target_chip", "virtual_core", "core_mask", "sx", "sy", "dx", "dy"))
            if got != want or not d.in_use:
                out.append(f"{where} SRAM {slot}")
    for core in placement["cores"]:
        group = config.chips[core["chip"]].cores[core["core"]].parameter_group
        for name, (coarse, fine) in core["biases"].items():
            p = group.get_parameter_by_name(name)
            if (p.coarse_value, p.fine_value) != (int(coarse), int(fine)):
                out.append(f"C{core['chip']}c{core['core']} {name}")
    return out


def build_configuration(placement):
    """A samna Dynapse1Configuration holding the placement's CAM, SRAM and biases, read back."""
    import samna.dynapse1 as se1

    config = se1.Dynapse1Configuration()
    write_cam(config, placement)
    write_sram(config, placement)
    write_biases(config, placement)
    wrong = written_differences(config, placement)
    if wrong:
        raise RuntimeError(f"samna did not keep {len(wrong)} values written into the configuration (first: "
                           f"{', '.join(wrong[:3])}): this samna's API differs from the one this loader was written for")
    return config


def send_biases(model, placement, config):
    """Each used core's parameter group (the configuration's) sent on its own, after an apply."""
    for core in placement["cores"]:
        model.update_parameter_group(config.chips[core["chip"]].cores[core["core"]].parameter_group,
                                     core["chip"], core["core"])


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
        count = int(math.ceil((stop - start) / (ticks * tick_s) - 1e-9))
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
    """Write every table and the biases into one configuration, apply it, send the biases once more,
    load the cue; returns the state set_velocity and record need."""
    placement = placement or load_placement()
    config = build_configuration(placement)
    model.apply_configuration(config)
    send_biases(model, placement, config)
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
    """Rewrite the reserved velocity CAM slots for signed k and apply the configuration.

    samna's documented API has no call that writes single CAM entries: apply_configuration(config)
    writes the whole board, apply_configuration_by_chip / _by_core are for a network on one chip or
    core only (samna's "Classes and methods", Dynapse1Model). So a change applies the whole
    configuration; it holds the biases in its parameter groups (write_biases), so the cores are never
    left on samna's defaults between the apply and the parameter groups sent after it."""
    syn = _syn_types()
    placement, config = state["placement"], state["config"]
    for (chip, core, neuron, slot), (tag, kind) in velocity_slots(placement, k).items():
        cam = config.chips[chip].cores[core].neurons[neuron].synapses[slot]
        cam.listen_core_id, cam.listen_neuron_id, cam.syn_type = tag // 256, tag % 256, syn[kind]
    model.apply_configuration(config)
    send_biases(model, placement, config)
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


def recording_metadata(protocol, duration_s, k, placement_path, out_path, placement=None):
    """What `ringc decode` needs to know of a recording (its first line): the protocol, its length,
    the k it ran at, that it is a board's (no mismatch seed), the placement, relative to the recording,
    and its rings' names (decode refuses a recording of other rings)."""
    placement_path, folder = os.path.abspath(placement_path), os.path.dirname(os.path.abspath(out_path))
    try:
        where = os.path.relpath(placement_path, folder)
    except ValueError:                     # another drive (Windows)
        where = placement_path
    return {"protocol": protocol, "duration_s": float(duration_s), "k": int(k), "mismatch_seed": None,
            "source": "board", "placement": where.replace(os.sep, "/"),
            **({"placement_rings": [r["name"] for r in placement["rings"]]} if placement else {})}


def check_output(path):
    """The recording's path: a regular file (or none yet) in a folder that exists."""
    folder = os.path.dirname(os.path.abspath(path))
    if os.path.isdir(path):
        raise BundleError(f"{path}: expected a file to write the recording to (it is a folder)")
    if os.path.lexists(path) and not os.path.isfile(path) or os.path.islink(path):
        raise BundleError(f"{path}: expected a regular file (it is a device, FIFO or link); give another -o")
    if not os.path.isdir(folder) or not os.access(folder, os.W_OK | os.X_OK):
        raise BundleError(f"{path}: cannot write there ({folder} is not a writable folder)")


def write_events(path, events, metadata=None):
    """The recording as ringc reads it: with metadata, a first line `# ringc-recording: {json}`; then
    chip_id, core_id, neuron_id, timestamp [us]. Written to a temporary name, then renamed."""
    temporary = f"{path}.{os.getpid()}.tmp"
    try:
        with open(temporary, "w", encoding="utf-8") as handle:
            if metadata is not None:
                handle.write(METADATA_PREFIX + json.dumps(metadata, sort_keys=False) + "\n")
            handle.write("chip_id [index],core_id [index],neuron_id [index],timestamp [us]\n")
            for chip, core, neuron, timestamp in events:
                handle.write(f"{chip},{core},{neuron},{timestamp}\n")
        os.replace(temporary, path)
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)
    return path


def open_board():
    """The first DYNAP-SE1 board samna finds."""
    import samna
    import samna.device

    devices = samna.device.get_unopened_devices()
    if not devices:
        raise RuntimeError("samna finds no unopened board (is it plugged in, and not opened by another program?)")
    return samna.device.open_device(devices[0])


def translation_k(placement):
    """K: the largest velocity connection rank (all connections of one direction present)."""
    return max((c["rank"] for c in placement["velocity"]["connections"]), default=0)


def translation(model, placement=None, out=RECORDING, placement_path=PLACEMENT):
    """The paper's translation protocol: k = 0 for 2 s (cue 0-1 s), k = +K for 7 s, k = 0 for 3 s."""
    state = configure(model, placement)
    k_max = translation_k(state["placement"])
    events = record(model, state, 12.0, k_steps=[(2.0, k_max), (9.0, 0)])
    metadata = recording_metadata("translation", 12.0, k_max, placement_path, out, state["placement"])
    return write_events(out, events, metadata), len(events)


def parser():
    out = argparse.ArgumentParser(
        prog="load_on_board.py", add_help=False,
        description="Program the first DYNAP-SE1 board samna finds from ringc's placement.json, run the paper's "
                    "translation protocol (cue 0-1 s, k = 0 to 2 s, k = +K to 9 s, k = 0 to 12 s) and write the "
                    "recording. Needs samna 0.17 (SynSense); README.md beside this file says what was checked.")
    out.add_argument("-h", "--help", action="store_true", help="show this help and exit")
    out.add_argument("--placement", default=PLACEMENT, help="the placement (default: ../placement.json)")
    out.add_argument("-o", "--output", default=RECORDING, help="the recording to write (default: recording.csv here)")
    out.add_argument("--check", action="store_true", help="check samna, the placement and the output path, build the "
                     "configuration, print the weights at the top of their range, and stop before opening a board")
    return out


def main(argv=None):
    """Exit 0 done, 1 no board or a run that recorded nothing, 2 samna missing or a bad placement/path."""
    command = parser()
    try:
        args = command.parse_args(argv)
    except SystemExit as exc:              # argparse's own message is already printed
        return int(exc.code or 0)
    if args.help:
        command.print_help()
    try:
        warning = require_samna()
        if args.help:
            return 0
        placement = load_placement(args.placement)
        check_output(args.output)
        try:
            build_configuration(placement)
            fpga_events(placement)
        except (KeyError, TypeError, IndexError, ValueError, AttributeError) as exc:
            raise BundleError(f"{args.placement}: not a placement this loader can program ({type(exc).__name__}: "
                              f"{str(exc)[:200]})") from None
    except BundleError as exc:
        print(f"load_on_board.py: {exc}", file=sys.stderr)
        return 2
    except RuntimeError as exc:
        print(f"load_on_board.py: {exc}", file=sys.stderr)
        return 2
    if warning:
        print(f"load_on_board.py: warning: {warning}", file=sys.stderr)
    print("\n".join(weight_lines(placement)))
    if args.check:
        print(f"checked: samna, {args.placement} and {args.output}; no board opened")
        return 0
    try:
        path, count = translation(open_board(), placement, args.output, args.placement)
    except KeyboardInterrupt:
        print("load_on_board.py: interrupted; no recording written", file=sys.stderr)
        return 130
    except (RuntimeError, ValueError, OSError) as exc:
        print(f"load_on_board.py: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {path}: {count} spikes; decode with `ringc decode --placement {args.placement} --events {path}`")
    if not count:
        print("load_on_board.py: the board sent no spike of a placed neuron: nothing was measured", file=sys.stderr)
    return 0 if count else 1


if __name__ == "__main__":
    sys.exit(main())
