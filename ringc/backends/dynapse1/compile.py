"""Spec(s) -> Placement + every design-rule finding, for one board.

Pipeline: lower -> coarsen -> kernels -> boundary -> quantize -> populations (verify()
after each) -> ring plans -> place -> route -> drc. Several specs (one ring per
joint) can share a board: rings are placed in the order given."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...errors import InputError, Problem
from ...ir import lower
from ...passes import BOUNDARY, KERNELS, Pass, run_passes
from ...spec.models import Dynapse1Options, Spec
from .coarsen import coarsen_pass
from .drc import drc
from .hardware.board import Board
from .hardware.placement import Placement
from .pattern import populations_pass
from .place import place
from .plan import ring_plans
from .profile import selection_cv
from .quantize import quantize_pass
from .route import build_placement
from .violations import ERROR, WARNING, Violation


@dataclass
class Compiled:
    placement: Placement
    violations: list[Violation]
    selection: list[dict] = field(default_factory=list)   # with a profile: per ring, the chosen neurons' rate CV

    @property
    def board(self) -> Board:
        return self.placement.board

    @property
    def errors(self) -> list[Violation]:
        return [v for v in self.violations if v.severity == ERROR]

    @property
    def fits(self) -> bool:
        return not self.errors


def cam_budget(board: Board, options: Dynapse1Options) -> int:
    """CAM entries left for the recurrent kernel after the velocity reserve, the cue slots and the
    trim reserve."""
    return board.cam_per_neuron - options.velocity.max_connections - options.cue.cam_slots - options.trim.cam_slots


def dynapse1_passes(options: Dynapse1Options, board: Board) -> tuple[Pass, ...]:
    """coarsen -> kernels -> boundary -> quantize -> populations, with this spec's mapping and this
    board's CAM budget."""
    return (Pass("coarsen", coarsen_pass(options.populations, options.neurons_per_population)),
            KERNELS, BOUNDARY,
            Pass("quantize", quantize_pass(max(cam_budget(board, options), 0), options.velocity.max_connections,
                                           kernel_split(options), options.velocity.reach)),
            Pass("populations", populations_pass(options, board.cam_per_neuron)))


def kernel_split(options: Dynapse1Options) -> str:
    """How quantize splits the kernel: the layout's, or sign where the ring is an explicit CAM
    pattern (ei_pool) and the quantised kernel only gives the velocity table its ranks."""
    return "sign" if options.layout == "ei_pool" else options.layout


def compile_placement(specs: list[Spec] | Spec, board: Board, spec_files: list[str] | None = None,
                      profile: dict | None = None, profile_seed: int | None = None) -> Compiled:
    """profile: (chip, core, neuron) -> rate alone (`ringc probe`): choose the ring's physical neurons
    by it (profile.py) and report their rate CV beside the CV of the neurons taken in id order;
    profile_seed: the chip (mismatch seed) it was measured on, recorded in the placement (`measured_on`)
    so that later chip commands run that chip, not another."""
    specs = [specs] if isinstance(specs, Spec) else list(specs)
    files = spec_files or [f"<spec {s.name}>" for s in specs]
    # a multi-joint spec is one ring per joint on the board
    files = [f for spec, f in zip(specs, files) for _ in spec.joint_specs()]
    specs = [joint for spec in specs for joint in spec.joint_specs()]
    names = [s.name for s in specs]
    if len(set(names)) != len(names):
        raise InputError([Problem(f, None, None, "name", f"expected distinct ring names on one board (got {n!r} twice)")
                          for f, n in zip(files, names) if names.count(n) > 1][:1])
    plans = []
    for spec, file in zip(specs, files):
        options = spec.targets.dynapse1
        ir = run_passes(lower(spec), dynapse1_passes(options, board))
        plans += ring_plans(ir, options, board, file)
    placed, cores, refusals = place(plans, board, profile)
    placement = build_placement(board, plans, placed, cores, "+".join(names), [v.as_dict() for v in refusals])
    selection = _selection(plans, board, placed, profile) if profile else []
    if profile and profile_seed is not None:
        placement = placement.with_measurement("profile", profile_seed)
    return Compiled(placement, check_placement(placement) + coarsening_warnings(specs), selection)


def _selection(plans, board: Board, placed: dict, profile: dict) -> list[dict]:
    """Per placed ring: the rate CV (from the profile) of its chosen neurons, of the neurons the
    placer takes without a profile, and the spread of its populations' summed rates."""
    in_order, _, _ = place(plans, board)
    out = []
    for plan in plans:
        if plan.name not in placed:
            continue

        def rates(p):
            return np.array([profile.get((int(c), int(k), int(n)), np.nan) for c, k, n in zip(p.chip, p.core, p.neuron)])

        chosen, plain = rates(placed[plan.name])[:plan.size], rates(in_order[plan.name])[:plan.size]
        sums = chosen.reshape(plan.populations, plan.neurons_per_population).sum(axis=1)
        measured = chosen[np.isfinite(chosen)]
        out.append({"ring": plan.name, "rate_cv": selection_cv(list(measured)),
                    "rate_cv_id_order": selection_cv(list(plain[np.isfinite(plain)])),
                    "population_sum_cv": selection_cv(list(sums)) if np.all(np.isfinite(sums)) else None,
                    "median_rate_hz": float(np.median(measured)) if len(measured) else 0.0,
                    "silent": int(np.sum(measured <= 0)), "unmeasured": int(len(chosen) - len(measured))})
    return out


def coarsening_warnings(specs: list[Spec]) -> list[Violation]:
    """DRC203: `check` must not say a clean FITS while the chip runs another ring than the spec's."""
    out = []
    for spec in specs:
        o = spec.targets.dynapse1
        size = o.populations * o.neurons_per_population
        if size != spec.ring.neurons:
            out.append(Violation("DRC203", WARNING, f"ring {spec.name}: the spec's {spec.ring.neurons} neurons become "
                                 f"{o.populations} populations x {o.neurons_per_population} = {size} neurons on the chip",
                                 where=f"ring {spec.name}", remedy="set targets.dynapse1.populations and "
                                 "neurons_per_population to match ring.neurons, or accept the coarser ring"))
    return out


def check_placement(placement: Placement) -> list[Violation]:
    """DRC100 for each ring that could not be placed, then every design rule."""
    refusals = [Violation(**u) for u in placement.unplaced]
    return refusals + drc(placement)
