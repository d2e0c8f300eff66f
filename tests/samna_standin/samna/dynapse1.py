"""samna.dynapse1 as documented: Dynapse1Configuration -> chips[4].cores[4].neurons[256], each
neuron with synapses[64] (CAM) and destinations[4] (SRAM); parameter groups of 25 biases;
FpgaSpikeEvent; Dynapse1SynType; Spike.

Strict where samna is (docs/samna.md, "How strict the stand-in is"): every object has a fixed set
of fields (samna's classes are C++ bindings: assigning a misspelt name raises AttributeError);
`Dynapse1SynType` is an enum that never equals an int; `Dynapse1ParameterGroup.param_map` hands out
a new dict on every read, whose values are the group's own parameters (so
`param_map[name].coarse_value = c` takes and `param_map[name] = Dynapse1Parameter(...)` is lost, as
INI's basic_test_no_utils.py marks them "ok" and "not work"), and assigning a whole map copies it
(dynapse1utils' apply_biases_from_configuration)."""
from __future__ import annotations

import enum

PARAMETER_NAMES = (
    "IF_THR_N", "PS_WEIGHT_INH_S_N", "PS_WEIGHT_INH_F_N", "PS_WEIGHT_EXC_S_N", "PS_WEIGHT_EXC_F_N", "IF_RFR_N",
    "IF_TAU1_N", "IF_AHTAU_N", "IF_CASC_N", "IF_TAU2_N", "IF_BUF_P", "IF_AHTHR_N", "NPDPIE_THR_S_P", "NPDPIE_THR_F_P",
    "NPDPII_THR_F_P", "NPDPII_THR_S_P", "IF_NMDA_N", "IF_DC_P", "IF_AHW_P", "NPDPII_TAU_S_P", "NPDPII_TAU_F_P",
    "NPDPIE_TAU_F_P", "NPDPIE_TAU_S_P", "R2R_P", "PULSE_PWLK_P")


class Dynapse1SynType(enum.Enum):
    """A bound C++ enum: `Dynapse1SynType.AMPA == 3` is False (only `int(...)` / `.value` give the code)."""

    GABA_B = 0
    GABA_A = 1
    NMDA = 2
    AMPA = 3

    def __int__(self):
        return self.value


class _Checked:
    """Fields with documented ranges: writing another name, or a value out of range, raises."""

    __slots__ = ()
    _ranges: dict = {}

    def __setattr__(self, name, value):
        if name not in self._ranges:
            raise AttributeError(f"{type(self).__name__} has no field {name!r}")
        kind, low, high = self._ranges[name]
        if kind is Dynapse1SynType:
            if not isinstance(value, Dynapse1SynType):
                raise TypeError(f"{name}: expected a Dynapse1SynType (got {value!r})")
        elif kind is bool:
            if not isinstance(value, (bool, int)) or int(value) not in (0, 1):
                raise TypeError(f"{name}: expected a bool (got {value!r})")
            value = bool(value)
        elif kind is str:
            if not isinstance(value, str):
                raise TypeError(f"{name}: expected a str (got {value!r})")
        else:
            if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
                raise ValueError(f"{name}: expected an integer {low}..{high} (got {value!r})")
        object.__setattr__(self, name, value)


class Dynapse1Synapse(_Checked):
    """A CAM entry: the (core, neuron) tag it listens to and its synapse type. An unwritten entry
    listens to core 0 neuron 0 as NMDA (netgen counts such a slot free)."""

    __slots__ = ("listen_core_id", "listen_neuron_id", "syn_type")
    _ranges = {"listen_core_id": (int, 0, 3), "listen_neuron_id": (int, 0, 255),
               "syn_type": (Dynapse1SynType, None, None)}

    def __init__(self):
        self.listen_core_id, self.listen_neuron_id, self.syn_type = 0, 0, Dynapse1SynType.NMDA


class Dynapse1Destination(_Checked):
    """An SRAM entry; sx: 0 east / 1 west, sy: 0 north / 1 south, dx/dy hops; unused: chip 16."""

    __slots__ = ("target_chip_id", "in_use", "virtual_core_id", "core_mask", "sx", "sy", "dx", "dy")
    _ranges = {"target_chip_id": (int, 0, 16), "in_use": (bool, None, None), "virtual_core_id": (int, 0, 3),
               "core_mask": (int, 0, 15), "sx": (bool, None, None), "sy": (bool, None, None), "dx": (int, 0, 3),
               "dy": (int, 0, 3)}

    def __init__(self):
        self.target_chip_id, self.in_use, self.virtual_core_id, self.core_mask = 16, False, 0, 0
        self.sx, self.sy, self.dx, self.dy = False, False, 0, 0


class _Lazy:
    """A fixed-length list whose items are made on first access (16384 neurons x 68 entries)."""

    __slots__ = ("_length", "_make", "_items")

    def __init__(self, length, make):
        self._length, self._make, self._items = length, make, {}

    def __len__(self):
        return self._length

    def __getitem__(self, index):
        if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < self._length:
            raise IndexError(f"index {index!r} out of range 0..{self._length - 1}")
        if index not in self._items:
            self._items[index] = self._make(index)
        return self._items[index]

    def touched(self):
        return dict(self._items)


class Dynapse1Neuron:
    __slots__ = ("chip_id", "core_id", "neuron_id", "synapses", "destinations")

    def __init__(self, chip_id, core_id, neuron_id):
        self.chip_id, self.core_id, self.neuron_id = chip_id, core_id, neuron_id
        self.synapses = _Lazy(64, lambda i: Dynapse1Synapse())
        self.destinations = _Lazy(4, lambda i: Dynapse1Destination())


class Dynapse1Parameter(_Checked):
    """Dynapse1Parameter(param_name, coarse_value, fine_value): coarse [0, 8), fine [0, 256)."""

    __slots__ = ("param_name", "coarse_value", "fine_value", "type")
    _ranges = {"param_name": (str, None, None), "coarse_value": (int, 0, 7), "fine_value": (int, 0, 255),
               "type": (str, None, None)}

    def __init__(self, param_name, coarse_value=0, fine_value=0):
        if param_name not in PARAMETER_NAMES:
            raise ValueError(f"Dynapse1Parameter: unknown parameter name {param_name!r}")
        self.param_name, self.type = param_name, param_name[-1]
        self.coarse_value, self.fine_value = coarse_value, fine_value


class Dynapse1ParameterGroup:
    """25 parameters. `param_map` reads as a new dict each time (a pybind11 map property): its values
    are this group's parameters, its keys are not (a new key or value put into it is lost)."""

    __slots__ = ("chip_id", "core_id", "_params")

    def __init__(self):
        self.chip_id, self.core_id = 0, 0
        self._params = {name: Dynapse1Parameter(name) for name in PARAMETER_NAMES}

    @property
    def param_map(self):
        return dict(self._params)

    @param_map.setter
    def param_map(self, mapping):
        """A whole map assigned is converted (copied) into the group: later edits of the source do not reach it."""
        if set(mapping) != set(PARAMETER_NAMES) or not all(isinstance(p, Dynapse1Parameter) for p in mapping.values()):
            raise TypeError("param_map: expected a dict of the 25 names to Dynapse1Parameter")
        self._params = {name: Dynapse1Parameter(name, p.coarse_value, p.fine_value) for name, p in mapping.items()}

    def get_parameter_by_name(self, name):
        return self._params[name]

    def values(self) -> dict:
        """{name: (coarse, fine)}: for the stand-in's records and tests (not samna's API)."""
        return {name: (p.coarse_value, p.fine_value) for name, p in self._params.items()}


class Dynapse1Core:
    __slots__ = ("chip_id", "core_id", "neurons", "parameter_group")

    def __init__(self, chip_id, core_id):
        self.chip_id, self.core_id = chip_id, core_id
        self.neurons = _Lazy(256, lambda n: Dynapse1Neuron(chip_id, core_id, n))
        self.parameter_group = Dynapse1ParameterGroup()

    def __setattr__(self, name, value):
        if name == "parameter_group" and not isinstance(value, Dynapse1ParameterGroup):
            raise TypeError(f"parameter_group: expected a Dynapse1ParameterGroup (got {value!r})")
        object.__setattr__(self, name, value)


class Dynapse1Chip:
    __slots__ = ("chip_id", "cores")

    def __init__(self, chip_id):
        self.chip_id = chip_id
        self.cores = [Dynapse1Core(chip_id, k) for k in range(4)]


class Dynapse1Configuration:
    __slots__ = ("chips",)

    def __init__(self):
        self.chips = [Dynapse1Chip(c) for c in range(4)]


class FpgaSpikeEvent(_Checked):
    __slots__ = ("core_mask", "target_chip", "neuron_id", "isi")
    _ranges = {"core_mask": (int, 0, 15), "target_chip": (int, 0, 3), "neuron_id": (int, 0, 1023),
               "isi": (int, 0, 2 ** 16 - 2)}

    def __init__(self):
        self.core_mask, self.target_chip, self.neuron_id, self.isi = 0, 0, 0, 0


class Spike:
    """An output event: chip_id, core_id, neuron_id (0..255), timestamp in us."""

    __slots__ = ("chip_id", "core_id", "neuron_id", "timestamp")

    def __init__(self, chip_id, core_id, neuron_id, timestamp):
        self.chip_id, self.core_id, self.neuron_id, self.timestamp = chip_id, core_id, neuron_id, timestamp


def tables(config: Dynapse1Configuration) -> dict:
    """What a configuration holds that differs from the defaults, as plain values: {(chip, core,
    neuron): {"cam": {slot: (core, neuron, type name)}, "sram": {slot: (target_chip, in_use,
    virtual_core, core_mask, sx, sy, dx, dy)}}} (for a test to compare)."""
    out = {}
    for chip in config.chips:
        for core in chip.cores:
            for n, neuron in core.neurons.touched().items():
                cam = {slot: (s.listen_core_id, s.listen_neuron_id, s.syn_type.name)
                       for slot, s in neuron.synapses.touched().items()}
                sram = {slot: (d.target_chip_id, d.in_use, d.virtual_core_id, d.core_mask, int(d.sx), int(d.sy),
                               d.dx, d.dy) for slot, d in neuron.destinations.touched().items()}
                out[(chip.chip_id, core.core_id, n)] = {"cam": cam, "sram": sram}
    return out


def biases(config: Dynapse1Configuration) -> dict:
    """{(chip, core): {name: (coarse, fine)}} of every core's parameter group in a configuration."""
    return {(chip.chip_id, core.core_id): core.parameter_group.values() for chip in config.chips for core in chip.cores}
