"""Design-rule findings: one record per violated rule instance.

Codes are stable (documented in README); `where` names the object in user
terms (ring, population, angle), `hw` in hardware terms (netgen's C<chip>c<core>n<id>)."""
from __future__ import annotations

from dataclasses import asdict, dataclass

ERROR, WARNING = "error", "warning"

RULES = {
    "DRC100": "placement: the ring does not fit the allowed chips",
    "DRC101": "neuron ids: chip/core/neuron in range, each placed once, neurons per core",
    "DRC102": "CAM overflow: fan-in entries per neuron (recurrent + input + velocity reserve)",
    "DRC103": "SRAM limit: target chips per source neuron",
    "DRC104": "SRAM: one entry per target chip",
    "DRC105": "SRAM geometry: hop/sign fields, core mask and virtual core",
    "DRC106": "CAM clash: two sources send the same tag into one core",
    "DRC107": "neuron 0 of core 0 (tag 0) used as a source",
    "DRC108": "bias set: one complete, valid bias set per used core",
    "DRC109": "spike generators: ids, tags, count, ISI and stimulus length",
    "DRC110": "round trip: connectivity from the raw CAM/SRAM tables equals `connections`",
    "DRC111": "velocity slots: one connection per slot, idle while idle, deliver exactly their pre when set",
    "DRC112": "kernel: a ring has recurrent synapses at all",
    "DRC201": "route crosses from the left chips [0, 2] to the right chips [1, 3] (warning)",
    "DRC202": "kernel: the realised kernel's relative RMS error exceeds 20% (warning)",
    "DRC204": "cAER netparser cannot express the placement's virtual cores: network.txt is not written (warning)",
    "DRC203": "coarsening: the chip mapping has another neuron count than the spec's ring (warning)",
}


@dataclass(frozen=True)
class Violation:
    code: str
    severity: str
    message: str
    where: str = ""
    hw: str = ""
    used: int | None = None
    limit: int | None = None
    remedy: str = ""

    def as_dict(self) -> dict:
        return {k: v for k, v in asdict(self).items() if v not in ("", None)}

    def line(self) -> str:
        numbers = f" ({self.used}/{self.limit})" if self.used is not None and self.limit is not None else ""
        where = ", ".join(x for x in (self.hw, self.where) if x)
        text = f"{self.code} {self.severity}: {self.message}{numbers}"
        if where:
            text += f" [{where}]"
        if self.remedy:
            text += f"; fix: {self.remedy}"
        return text


def hw_name(chip: int, core: int, neuron: int | None = None) -> str:
    """netgen's naming: C<chip>c<core>n<neuron>."""
    return f"C{chip}c{core}" + ("" if neuron is None else f"n{neuron}")
