"""samna.graph.EventFilterGraph and the sink: sequential([source, "Dynapse1NeuronSelect", sink])."""
from __future__ import annotations


class _NeuronSelect:
    __slots__ = ("_neurons",)

    def __init__(self):
        self._neurons = None

    def set_neurons(self, neurons):
        if not all(isinstance(n, tuple) and len(n) == 3 for n in neurons):
            raise TypeError("set_neurons: expected a list of (chip, core, neuron) tuples")
        self._neurons = set(neurons)

    @property
    def neurons(self):
        return self._neurons


class BasicSinkNode_dynapse1_dynapse1_event:  # noqa: N801  (samna's name)
    __slots__ = ("_source", "_selector", "_graph")

    def __init__(self):
        self._source, self._selector, self._graph = None, None, None

    def get_events(self):
        """What the board sent since the last call (the selected neurons' only), as samna's sink does."""
        if self._source is None or not self._running():
            return []
        selected = self._selector.neurons or set()
        events = [s for s in self._source._buffer if (s.chip_id, s.core_id, s.neuron_id) in selected]
        self._source._buffer = []
        return events

    def _running(self):
        return self._graph is not None and self._graph._started


class EventFilterGraph:
    __slots__ = ("_started",)

    def __init__(self):
        self._started = False

    def sequential(self, nodes):
        source, name, sink = nodes
        if name != "Dynapse1NeuronSelect" or not isinstance(sink, BasicSinkNode_dynapse1_dynapse1_event):
            raise ValueError("sequential: this stand-in knows [source, 'Dynapse1NeuronSelect', sink]")
        selector = _NeuronSelect()
        sink._source, sink._selector, sink._graph = source, selector, self
        return source, selector, sink

    def start(self):
        self._started = True

    def stop(self):
        self._started = False
