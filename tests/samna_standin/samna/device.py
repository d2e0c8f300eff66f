"""samna.device: get_unopened_devices(), open_device(info) -> a Dynapse1Model.

The model records what a loader did for a test to read (read-only properties: a loader that
assigns one of them, e.g. `generator.repeat_mode = False` for `set_repeat_mode(False)`, fails
as it would on samna, whose objects have no such field)."""
from __future__ import annotations

import copy

from . import dynapse1


class DeviceInfo:
    __slots__ = ()
    device_type_name = "Dynapse1DevKit"
    serial_number = "standin"


class Dynapse1FpgaSpikeGen:
    __slots__ = ("_stimulus", "_running", "_repeat", "_variable_isi", "_multiplier", "_model")

    def __init__(self, model=None):
        self._stimulus, self._running, self._repeat, self._variable_isi, self._multiplier = [], False, None, None, None
        self._model = model

    def preload_stimulus(self, events):
        if not all(isinstance(e, dynapse1.FpgaSpikeEvent) for e in events):
            raise TypeError("preload_stimulus: expected a list of FpgaSpikeEvent")
        if len(events) >= 2 ** 15 - 1:
            raise ValueError("preload_stimulus: at most 2^15 - 2 events")
        self._stimulus = list(events)

    def set_variable_isi_mode(self, on):
        self._variable_isi = bool(on)

    def set_isi_multiplier(self, value):
        self._multiplier = int(value)

    def get_isi_multiplier(self):
        return self._multiplier

    def set_repeat_mode(self, on):
        self._repeat = bool(on)

    def get_repeat_mode(self):
        return self._repeat

    def start(self):
        """The cue starts the chip firing: the spikes a test scripted (model.script) arrive."""
        self._running = True
        if self._model is not None:
            self._model._buffer += self._model._scripted
            self._model._scripted = []

    def stop(self):
        self._running = False

    def is_running(self):
        return self._running

    # the stand-in's records (not samna's API)
    @property
    def stimulus(self):
        return list(self._stimulus)

    @property
    def variable_isi(self):
        return self._variable_isi


class Dynapse1Interface:
    __slots__ = ("_resets",)

    def __init__(self):
        self._resets = 0

    def reset_timestamp(self):
        self._resets += 1

    @property
    def timestamp_resets(self):
        return self._resets


def _default_biases() -> dict:
    return dynapse1.biases(dynapse1.Dynapse1Configuration())


class Dynapse1Model:
    """Records every call a loader makes. An applied configuration writes its CAM, SRAM and every
    core's parameter group (INI: a new netgen configuration overrides the biases, so they are copied
    into it: dynapse1utils apply_biases_from_configuration); update_parameter_group writes one core's.
    `bias_log`: after each of those calls, what the board's cores hold."""

    __slots__ = ("_applied", "_biases", "_log", "_updates", "_buffer", "_scripted", "_fpga", "_api")

    def __init__(self):
        self._applied = []           # tables() of each applied configuration
        self._biases = _default_biases()
        self._log = []               # ("apply" | "update", {(chip, core): {name: (coarse, fine)}})
        self._updates = 0
        self._buffer, self._scripted = [], []
        self._fpga = Dynapse1FpgaSpikeGen(self)
        self._api = Dynapse1Interface()

    def apply_configuration(self, config):
        if not isinstance(config, dynapse1.Dynapse1Configuration):
            raise TypeError("apply_configuration: expected a Dynapse1Configuration")
        self._applied.append(copy.deepcopy(dynapse1.tables(config)))
        self._biases = dynapse1.biases(config)
        self._log.append(("apply", copy.deepcopy(self._biases)))

    def update_parameter_group(self, group, chip_id, core_id):
        if not isinstance(group, dynapse1.Dynapse1ParameterGroup):
            raise TypeError("update_parameter_group: expected a Dynapse1ParameterGroup")
        if not (0 <= chip_id <= 3 and 0 <= core_id <= 3):
            raise ValueError(f"update_parameter_group: chip 0..3, core 0..3 (got {chip_id}, {core_id})")
        self._biases[(chip_id, core_id)] = group.values()
        self._updates += 1
        self._log.append(("update", copy.deepcopy(self._biases)))

    def get_fpga_spike_gen(self):
        return self._fpga

    def get_dynapse1_api(self):
        return self._api

    def get_source_node(self):
        return self

    # the stand-in's records and test hooks (not samna's API)
    @property
    def applied(self):
        return list(self._applied)

    @property
    def groups(self):
        """{(chip, core): {name: (coarse, fine)}}: what every core holds now."""
        return copy.deepcopy(self._biases)

    @property
    def bias_log(self):
        return list(self._log)

    @property
    def group_updates(self):
        return self._updates

    def script(self, before_run=(), after_cue=()):
        """Spikes the board has sent before the run (the first drain drops them) and those it sends once
        the FPGA cue starts."""
        self._buffer, self._scripted = list(before_run), list(after_cue)


def get_unopened_devices():
    return [DeviceInfo()]


def open_device(info):
    if not isinstance(info, DeviceInfo):
        raise TypeError("open_device: expected a device info from get_unopened_devices()")
    global LAST_MODEL
    LAST_MODEL = Dynapse1Model()
    return LAST_MODEL


LAST_MODEL = None
