"""Checks across fields of a valid spec: each field is in range on its own, but together they
make a run that cannot mean anything (an error) or that is legal and probably not what the
author meant (a warning). Both are located like every other spec problem.

Errors: a time step that is not shorter than the run or than a time constant (the
first-order update then overshoots instead of decaying), a cue that starts after the run,
joint limits outside (-180, 180] deg (the decoded angle lives there). Warnings: dt above a
tenth of a time constant (the Euler error grows with dt/tau), a readout step or PVA window
shorter than dt, a velocity that starts after the run, a kernel of zeros, fewer than 20
neurons (the paper's size sweep: tracking degrades below about 60)."""
from __future__ import annotations

import math
from dataclasses import dataclass

from .models import ConstantVelocity, Spec

MIN_NEURONS_WITHOUT_WARNING = 20
DT_FRACTION_OF_TAU = 0.1


@dataclass(frozen=True)
class Finding:
    path: tuple            # where in the YAML document (as the loader's positions)
    message: str


def _ms(seconds: float) -> str:
    """A time as the spec author would write it: seconds from 1 s on, else milliseconds."""
    return f"{seconds:g} s" if seconds >= 1 else f"{seconds * 1e3:g} ms"


def _network_findings(spec: Spec) -> tuple[list[Finding], list[Finding]]:
    """The sections shared by every ring: simulation."""
    sim = spec.simulation
    errors = []
    if sim.dt >= sim.duration:
        errors.append(Finding(("simulation", "dt"), f"expected dt shorter than simulation.duration (got dt "
                                                    f"{_ms(sim.dt)}, duration {_ms(sim.duration)}): not one step"))
    return errors, []


def _ring_findings(spec: Spec, at) -> tuple[list[Finding], list[Finding]]:
    """One ring's sections against the network's time step and duration; at(section) is the
    YAML path of that section for this ring (a joint's own, or the top level)."""
    errors, warnings = [], []
    dt, duration = spec.simulation.dt, spec.simulation.duration
    neuron = spec.ring.neuron
    for name in ("tau_m", "tau_syn"):
        tau = getattr(neuron, name)
        if dt >= tau:
            errors.append(Finding(at("ring") + ("neuron", name), f"expected {name} longer than simulation.dt (got "
                                  f"{name} {_ms(tau)}, dt {_ms(dt)}): a step longer than the time constant "
                                  f"overshoots instead of decaying; make dt at most {_ms(tau * DT_FRACTION_OF_TAU)}"))
        elif dt > tau * DT_FRACTION_OF_TAU:
            warnings.append(Finding(at("ring") + ("neuron", name), f"{name} {_ms(tau)} is under 10 steps of dt "
                                    f"{_ms(dt)}: the Euler step's error grows with dt/{name}; make dt at most "
                                    f"{_ms(tau * DT_FRACTION_OF_TAU)}"))
    if spec.ring.neurons < MIN_NEURONS_WITHOUT_WARNING:
        warnings.append(Finding(at("ring") + ("neurons",), f"a ring of {spec.ring.neurons} neurons holds a coarse "
                                f"bump (the paper's size sweep: the error grows below about 60 neurons)"))
    cue = spec.cue
    if cue.start >= duration:
        errors.append(Finding(at("cue") + ("start",), f"expected the cue to start before the run ends (got start "
                              f"{_ms(cue.start)}, simulation.duration {_ms(duration)}): no bump would form"))
    v = spec.velocity
    if isinstance(v, ConstantVelocity) and v.start is not None and v.start >= duration:
        warnings.append(Finding(at("velocity") + ("start",), f"the velocity starts at {_ms(v.start)}, after the "
                                f"run ends ({_ms(duration)}): it never moves the bump"))
    for name in ("step", "pva_window"):
        if getattr(spec.readout, name) < dt:
            warnings.append(Finding(at("readout") + (name,), f"readout.{name} {_ms(getattr(spec.readout, name))} is "
                                    f"shorter than dt {_ms(dt)}: samples repeat; make it at least {_ms(dt)}"))
    k = spec.kernel
    if k.g_inh == 0 and k.g_cos == 0 and k.g_sin == 0:
        warnings.append(Finding(at("kernel"), "every kernel gain is 0: no recurrent weights, so no bump holds and "
                                "velocity moves nothing"))
    limits = spec.joint_limits
    if limits is not None:
        for name in ("lower", "upper"):
            value = getattr(limits, name)
            if not -math.pi < value <= math.pi:
                errors.append(Finding(at("joint_limits") + (name,), f"expected joint limits within (-180, 180] deg "
                                      f"(got {name} {math.degrees(value):g} deg): the decoded angle lives there; "
                                      "measure the joint from a zero inside its range"))
    return errors, warnings


def findings(spec: Spec) -> tuple[list[Finding], list[Finding]]:
    """(errors, warnings) of the whole spec: the network's, and every ring's (each joint's)."""
    errors, warnings = _network_findings(spec)
    joints = spec.joints or ()
    for index, joint_spec in enumerate(spec.joint_specs()):
        own = joints[index].model_fields_set if joints else set()

        def at(section: str, index=index, own=own) -> tuple:
            return ("joints", index, section) if section in own else (section,)

        more_errors, more_warnings = _ring_findings(joint_spec, at)
        errors += [f for f in more_errors if f not in errors]          # a shared section is reported once
        warnings += [f for f in more_warnings if f not in warnings]
    return errors, warnings
