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

import json
from collections import defaultdict
from functools import cached_property
from itertools import chain
from pathlib import Path

import numpy as np

from .board import Board
from .routing import sent_tags

SYN_CODE = {"AMPA": 0, "NMDA": 1, "GABA_A": 2, "GABA_B": 3}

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

    @cached_property
    def _senders(self) -> dict:
        return {}

    def senders(self, chip: int, core: int, tag: int) -> list:
        """The distinct sources (by name) sending `tag` into (chip, core), first delivery first
        (`arriving` keeps one item per delivery: two SRAM entries to one core deliver twice);
        computed once per (chip, core, tag)."""
        key = (chip, core, tag)
        if key not in self._senders:
            names = self.source_names
            self._senders[key] = list(dict.fromkeys(names[s] for s in self.arriving.get((chip, core), {}).get(tag, ())))
        return self._senders[key]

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

    # --- the same, as sorted integer keys (the design-rule check's fast path) ------------------
    # key = (source * n_neurons + post) * 4 + synapse code; sources number as in source_names

    @cached_property
    def intended_keys(self) -> tuple[np.ndarray, np.ndarray] | None:
        """`connections` as (unique keys, summed counts), or None if one names a neuron or a
        generator this placement lacks (the dict form, `intended`, reports those)."""
        n = len(self.neurons)
        gens: dict[str, int] = {}
        for j, g in enumerate(self.spike_generators):
            gens.setdefault(f"gen:{g['id']}", n + j)
        neuron_at = self._neuron_lookup()
        cores = self.board.cores_per_chip
        conns = self.connections
        m = len(conns)
        try:
            pre = np.fromiter((gens[c["pre"]] if isinstance(c["pre"], str) else -1 for c in conns), np.int64, m)
            where = np.fromiter(chain.from_iterable(c["pre"] if not isinstance(c["pre"], str) else (0, 0, 0)
                                                    for c in conns), np.int64, 3 * m).reshape(-1, 3)
            post_where = np.fromiter(chain.from_iterable(c["post"] for c in conns), np.int64, 3 * m).reshape(-1, 3)
        except (KeyError, ValueError, TypeError):
            return None
        syn = np.fromiter((SYN_CODE[c["syn"]] for c in conns), np.int64, m)
        count = np.fromiter((c["count"] for c in conns), np.int64, m)
        neuron_pre = neuron_at(where, cores)
        pre = np.where(pre < 0, neuron_pre, pre)
        post = neuron_at(post_where, cores)
        if np.any(pre < 0) or np.any(post < 0):
            return None
        keys, inverse = np.unique((pre * n + post) * 4 + syn, return_inverse=True)
        return keys, np.bincount(inverse, weights=count).astype(np.int64)

    def _neuron_lookup(self):
        """f(where [m, 3], cores per chip) -> neuron positions (-1 where nothing is placed)."""
        chips = max([r["chip"] for r in self.neurons] + [0]) + 1
        table = np.full(chips * self.board.cores_per_chip * 256 + 1, -1, dtype=np.int64)
        for k, i in self.index.items():
            if 0 <= k[1] < self.board.cores_per_chip and 0 <= k[2] < 256 and k[0] >= 0:
                table[(k[0] * self.board.cores_per_chip + k[1]) * 256 + k[2]] = i

        def lookup(where: np.ndarray, cores: int) -> np.ndarray:
            code = (where[:, 0] * cores + where[:, 1]) * 256 + where[:, 2]
            ok = (where[:, 0] >= 0) & (where[:, 1] >= 0) & (where[:, 1] < cores) & (where[:, 2] >= 0) & \
                 (where[:, 2] < 256) & (code < len(table) - 1)
            return np.where(ok, table[np.where(ok, code, len(table) - 1)], -1)
        return lookup

    def derived_keys(self, excluded: set) -> tuple[np.ndarray, np.ndarray] | None:
        """What the raw CAM and SRAM tables deliver, velocity slots and the (chip, core, tag) in
        `excluded` left out, as (unique keys, pulses per spike); None where a tag reaches a core
        more than once (aliasing, doubled SRAM: the dict form sorts those out)."""
        neurons = self.neurons
        n = len(neurons)
        lengths = np.array([len(r["cam"]) for r in neurons], dtype=np.int64)
        total = int(lengths.sum())
        tags = np.fromiter((c["tag"] for r in neurons for c in r["cam"]), np.int64, total)
        syns = np.fromiter((SYN_CODE[c["syn"]] for r in neurons for c in r["cam"]), np.int64, total)
        post = np.repeat(np.arange(n, dtype=np.int64), lengths)
        keep = np.ones(len(tags), dtype=bool)
        starts = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)
        for i, slots in self.velocity_slots.items():
            for slot in slots:
                if 0 <= slot < lengths[i]:
                    keep[starts[i] + slot] = False
        cores = self.board.cores_per_chip
        core_of = np.array([r["chip"] * cores + r["core"] for r in neurons], dtype=np.int64)
        arriving_tags = [tag for by_tag in self.arriving.values() for tag in by_tag]
        n_tags = max([1024, int(tags.max()) + 1 if len(tags) else 1, *(t + 1 for t in arriving_tags)])
        first = {}
        for (chip, core), by_tag in self.arriving.items():
            for tag, sources in by_tag.items():
                if (chip, core, tag) in excluded:
                    continue
                if len(sources) > 1:
                    return None
                first[(chip * cores + core) * n_tags + tag] = sources[0]
        if not first:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        codes = np.fromiter(first.keys(), dtype=np.int64, count=len(first))
        order = np.argsort(codes)
        codes, sources = codes[order], np.fromiter(first.values(), dtype=np.int64, count=len(first))[order]
        entry = (core_of[post] * n_tags + tags)[keep]
        at = np.searchsorted(codes, entry).clip(0, len(codes) - 1)
        hit = codes[at] == entry
        key = (sources[at[hit]] * n + post[keep][hit]) * 4 + syns[keep][hit]
        keys, counts = np.unique(key, return_counts=True)
        return keys, counts.astype(np.int64)

    # --- new placements ----------------------------------------------------------------------
    def document_copy(self) -> dict:
        """An independent copy of the document to edit (then `Placement(edited, board)`): every
        record its own (the router shares identical CAM entries between neurons)."""
        return json.loads(json.dumps(self.document))

    def with_velocity(self, **changes) -> "Placement":
        """The same placement with fields of its `velocity` section changed (calibration)."""
        return Placement({**self.document, "velocity": {**self.velocity, **changes}}, self.board)

    CALIBRATION_FIELDS = ("deg_per_s_per_connection", "speed_table_deg_s", "calibration")

    def ring_calibration(self, ring: str) -> dict:
        """The velocity calibration of `ring`: its own record on a placement of several rings
        (velocity.rings), the velocity section's fields on a one-ring placement; {} if none."""
        velocity = self.velocity
        if len(self.rings) == 1:
            return {k: velocity.get(k) for k in self.CALIBRATION_FIELDS if velocity.get(k) is not None}
        return dict((velocity.get("rings") or {}).get(ring) or {})

    def with_ring_calibration(self, ring: str, **fields) -> "Placement":
        """The placement with `ring`'s calibration stored where ring_calibration reads it."""
        if len(self.rings) == 1:
            return self.with_velocity(**fields)
        rings = {**(self.velocity.get("rings") or {}), ring: fields}
        return self.with_velocity(rings=rings)

    @property
    def measured_on(self) -> dict:
        """Which chip the placement's measurements belong to: {"mismatch_seed": S, "measurements":
        {"profile": S1, "calibration": S2}} ({} when nothing was measured). A profile's neuron
        choice and a calibration's speed table hold for that chip only (frozen mismatch), so chip
        commands run that chip by default (cli.chip_session._mismatch_seed)."""
        record = dict(self.document.get("measured_on") or {})
        if not record:     # placements calibrated before the record existed: the calibration's own seed
            seeds = {(r.get("calibration") or {}).get("mismatch_seed") for r in self._calibrations()} - {None}
            if len(seeds) == 1:
                seed = seeds.pop()
                record = {"mismatch_seed": seed, "measurements": {"calibration": seed}}
        return record

    def _calibrations(self) -> list[dict]:
        return [self.ring_calibration(r["name"]) for r in self.rings]

    def with_measurement(self, what: str, mismatch_seed: int) -> "Placement":
        """The placement recording that `what` (profile, calibration) was measured on this chip."""
        measurements = {**(self.measured_on.get("measurements") or {}), what: int(mismatch_seed)}
        record = {"mismatch_seed": int(mismatch_seed), "measurements": measurements}
        return Placement({**self.document, "measured_on": record}, self.board)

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
