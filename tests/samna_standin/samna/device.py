"""samna.device: get_unopened_devices(), open_device(info) -> a Dynapse1Model."""
from __future__ import annotations

import copy

from . import dynapse1


class DeviceInfo:
    device_type_name = "Dynapse1DevKit"
    serial_number = "standin"


class Dynapse1FpgaSpikeGen:
    def __init__(self, model=None):
        self.stimulus, self.running, self.repeat_mode, self.variable_isi = [], False, None, None
        self.isi_multiplier = None
        self.model = model

    def preload_stimulus(self, events):
        if not all(isinstance(e, dynapse1.FpgaSpikeEvent) for e in events):
            raise TypeError("preload_stimulus: expected a list of FpgaSpikeEvent")
        if len(events) >= 2 ** 15 - 1:
            raise ValueError("preload_stimulus: at most 2^15 - 2 events")
        self.stimulus = list(events)

    def set_variable_isi_mode(self, on):
        self.variable_isi = bool(on)

    def set_isi_multiplier(self, value):
        self.isi_multiplier = int(value)

    def set_repeat_mode(self, on):
        self.repeat_mode = bool(on)

    def start(self):
        """The cue starts the chip firing: the spikes a test scripted (model.scripted) arrive."""
        self.running = True
        if self.model is not None:
            self.model.buffer += self.model.scripted
            self.model.scripted = []

    def stop(self):
        self.running = False

    def is_running(self):
        return self.running


class Dynapse1Interface:
    def __init__(self):
        self.timestamp_resets = 0

    def reset_timestamp(self):
        self.timestamp_resets += 1


class Dynapse1Model:
    """Records every call a loader makes. `buffer`: events the board has sent and the sink not yet
    delivered (spikes from before a run are there: the first drain drops them); `scripted`: spikes
    a test sets, sent once the FPGA cue starts."""

    def __init__(self):
        self.applied = []            # tables() of each applied configuration
        self.groups = {}             # (chip, core) -> {name: (coarse, fine)}, the last sent
        self.group_updates = 0
        self.buffer, self.scripted = [], []
        self._fpga = Dynapse1FpgaSpikeGen(self)
        self._api = Dynapse1Interface()

    def apply_configuration(self, config):
        if not isinstance(config, dynapse1.Dynapse1Configuration):
            raise TypeError("apply_configuration: expected a Dynapse1Configuration")
        self.applied.append(copy.deepcopy(dynapse1.tables(config)))
        self.groups = {}             # INI's notes: a new configuration resets the biases

    def update_parameter_group(self, group, chip_id, core_id):
        if not (0 <= chip_id <= 3 and 0 <= core_id <= 3):
            raise ValueError(f"update_parameter_group: chip 0..3, core 0..3 (got {chip_id}, {core_id})")
        self.groups[(chip_id, core_id)] = {name: (p.coarse_value, p.fine_value) for name, p in group.param_map.items()}
        self.group_updates += 1

    def get_fpga_spike_gen(self):
        return self._fpga

    def get_dynapse1_api(self):
        return self._api

    def get_source_node(self):
        return self


def get_unopened_devices():
    return [DeviceInfo()]


def open_device(info):
    if not isinstance(info, DeviceInfo):
        raise TypeError("open_device: expected a device info from get_unopened_devices()")
    global LAST_MODEL
    LAST_MODEL = Dynapse1Model()
    return LAST_MODEL


LAST_MODEL = None
