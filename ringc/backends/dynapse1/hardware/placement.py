"""The DYNAP-SE1 placement: one object from the placer to the design-rule check, the report,
the file writers and the emulator.

A Placement is the placement.json document (DESIGN.md; its schema is placement_file.py) and
the board it was made for, with the indexes every reader needs computed once, when first
asked for, from the raw tables through the routing rule (routing.sent_tags):

- `index`: (chip, core, neuron) -> position of its (first) record; positions number the
  neurons, then the spike generators, as sources (`source_names`);
- `arriving`: (chip, core) -> tag -> the sources sending it there, one item per delivery;
- `velocity_slots`: position -> the CAM slots the host writes at run time;
- `intended`: (pre, post, syn) -> pulses per spike that `connections` asks for.

The records are the document's plain dicts, read-only by contract (the indexes depend on
them): to change a placement, edit `document_copy()` and make a new Placement, or use
`with_velocity()`."""
from __future__ import annotations

import copy
import json
from collections import defaultdict
from functools import cached_property
from pathlib import Path

from .board import Board
from .routing import sent_tags

FORMAT = "ringc.dynapse1.placement"
VERSION = 1

Key = tuple  # (chip, core, neuron)


def key_of(record: dict) -> Key:
    return record["chip"], record["core"], record["neuron"]


class Placement:
    def __init__(self, document: dict, board: Board):
        self.document = document
        self.board = board

    # --- the document's sections -------------------------------------------------------------
    @property
    def spec(self) -> str:
        return self.document.get("spec", "")

    @property
    def rings(self) -> list[dict]:
        return self.document["rings"]

    @property
    def neurons(self) -> list[dict]:
        return self.document["neurons"]

    @property
    def cores(self) -> list[dict]:
        return self.document["cores"]

    @property
    def spike_generators(self) -> list[dict]:
        return self.document["spike_generators"]

    @property
    def velocity(self) -> dict:
        return self.document["velocity"]

    @property
    def velocity_connections(self) -> list[dict]:
        return self.document["velocity"]["connections"]

    @property
    def connections(self) -> list[dict]:
        return self.document["connections"]

    @property
    def unplaced(self) -> list[dict]:
        return self.document.get("unplaced", [])

    def ring(self, name: str | None = None) -> dict:
        """The ring record called `name` (None: the first)."""
        if name is None:
            return self.rings[0]
        for record in self.rings:
            if record["name"] == name:
                return record
        raise KeyError(f"no ring {name!r} in this placement (rings: {[r['name'] for r in self.rings]})")

    # --- indexes, built once -----------------------------------------------------------------
    @cached_property
    def index(self) -> dict[Key, int]:
        out: dict[Key, int] = {}
        for i, r in enumerate(self.neurons):
            out.setdefault(key_of(r), i)
        return out

    @cached_property
    def records(self) -> dict[Key, dict]:
        return {k: self.neurons[i] for k, i in self.index.items()}

    @cached_property
    def source_names(self) -> list:
        """Source i's name: a neuron's (chip, core, neuron), then "gen:<id>" for each generator."""
        return [key_of(r) for r in self.neurons] + [f"gen:{g['id']}" for g in self.spike_generators]

    @cached_property
    def arriving(self) -> dict[tuple[int, int], dict[int, list[int]]]:
        out: dict[tuple[int, int], dict[int, list[int]]] = {}
        for chip, core, tag, source in sent_tags(self.neurons, self.spike_generators, self.board.cores_per_chip):
            out.setdefault((chip, core), {}).setdefault(tag, []).append(source)
        return out

    @cached_property
    def velocity_slots(self) -> dict[int, set[int]]:
        """Neuron position -> its velocity CAM slots (connections naming an unplaced neuron are left out)."""
        out: dict[int, set[int]] = {}
        for v in self.velocity_connections:
            i = self.index.get(tuple(v["neuron"]))
            if i is not None:
                out.setdefault(i, set()).add(v["cam_slot"])
        return out

    def velocity_slots_of(self, k: Key) -> set[int]:
        """The velocity CAM slots of the neuron at k (of its first record, if k is placed twice)."""
        return self.velocity_slots.get(self.index.get(k), set())

    @cached_property
    def intended(self) -> defaultdict:
        out = defaultdict(int)
        for c in self.connections:
            pre = c["pre"] if isinstance(c["pre"], str) else tuple(c["pre"])
            out[pre, tuple(c["post"]), c["syn"]] += c["count"]
        return out

    # --- new placements ----------------------------------------------------------------------
    def document_copy(self) -> dict:
        """A deep copy of the document to edit (then `Placement(edited, board)`)."""
        return copy.deepcopy(self.document)

    def with_velocity(self, **changes) -> "Placement":
        """The same placement with fields of its `velocity` section changed (calibration)."""
        return Placement({**self.document, "velocity": {**self.velocity, **changes}}, self.board)

    def with_neurons(self, neurons: list[dict]) -> "Placement":
        return Placement({**self.document, "neurons": neurons}, self.board)

    def to_json(self) -> str:
        """Compact per record (one neuron per line) so diffs and greps stay readable."""
        parts = []
        for key, value in self.document.items():
            if isinstance(value, list) and value:
                body = ",\n".join("    " + json.dumps(item, separators=(",", ":")) for item in value)
                parts.append(f'  {json.dumps(key)}: [\n{body}\n  ]')
            else:
                parts.append(f"  {json.dumps(key)}: {json.dumps(value, separators=(',', ':'))}")
        return "{\n" + ",\n".join(parts) + "\n}\n"

    def write(self, path: str | Path) -> Path:
        from ....fileio import write_text

        return write_text(path, self.to_json())
