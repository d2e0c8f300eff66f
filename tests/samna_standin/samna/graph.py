"""samna.graph.EventFilterGraph and the sink: sequential([source, "Dynapse1NeuronSelect", sink])."""
from __future__ import annotations


class _NeuronSelect:
    def __init__(self):
        self.neurons = None

    def set_neurons(self, neurons):
        if not all(isinstance(n, tuple) and len(n) == 3 for n in neurons):
            raise TypeError("set_neurons: expected a list of (chip, core, neuron) tuples")
        self.neurons = set(neurons)


class BasicSinkNode_dynapse1_dynapse1_event:  # noqa: N801  (samna's name)
    def __init__(self):
        self.source, self.selector, self.graph = None, None, None

    def get_events(self):
        """What the board sent since the last call (the selected neurons' only), as samna's sink does."""
        if self.source is None or not self.running():
            return []
        events = [s for s in self.source.buffer if (s.chip_id, s.core_id, s.neuron_id) in self.selector.neurons]
        self.source.buffer = []
        return events

    def running(self):
        return self.graph is not None and self.graph.started


class EventFilterGraph:
    def __init__(self):
        self.started = False

    def sequential(self, nodes):
        source, name, sink = nodes
        if name != "Dynapse1NeuronSelect" or not isinstance(sink, BasicSinkNode_dynapse1_dynapse1_event):
            raise ValueError("sequential: this stand-in knows [source, 'Dynapse1NeuronSelect', sink]")
        selector = _NeuronSelect()
        sink.source, sink.selector, sink.graph = source, selector, self
        return source, selector, sink

    def start(self):
        self.started = True

    def stop(self):
        self.started = False
