"""The wiring's diagram builder: the systems it adds with continuous state at
the top of the diagram, every other system in one sub-diagram, ``scheme``.

A Diagram's continuous state is a ``Supervector`` over its top-level
subsystems' states, and Drake's integrators do their arithmetic on it one
element at a time, each access a binary search over those subsystems
(benchmarks/state_arithmetic.py). In the default mode that arithmetic over
the NN weights (735 continuous states per robot) is most of a run, so the
top of the diagram holds only the systems with continuous state that the
wiring adds (the controller, and a continuous observer or admittance) and
``scheme``: the robot plant, its scene graph and the state-free systems,
whose ports are exported where a connection crosses. When the wiring adds
no system with continuous state (the discrete plant of study mode, a
sampled loop), :meth:`NestingBuilder.Build` builds the flat diagram.

The numbers do not change: the same systems compute the same values, and
the continuous state keeps its flat order (``scheme``'s first, which is
the plant's, then the top systems in the order they were added).

:class:`NestingBuilder` offers the ``DiagramBuilder`` methods the wiring
calls (``AddSystem``, ``AddNamedSystem``, ``Connect``, ``Disconnect``,
``GetSystems``, ``Build``). Code that needs Drake's own builder (the
plant's ``AddMultibodyPlantSceneGraph``) gets ``inner``, the builder of
``scheme``, before the wiring starts.
"""

from __future__ import annotations

from pydrake.systems.framework import Diagram, DiagramBuilder, InputPort, OutputPort, System

SCHEME = "scheme"


class NestingBuilder:
    """Routes each system the wiring adds: with continuous state to the top
    builder, else to ``inner`` (which already holds the plant)."""

    def __init__(self, inner: DiagramBuilder):
        self.inner = inner
        # The top's systems and connections, added to a builder by Build,
        # after ``scheme``: the plant's state stays first, as when flat.
        self._top_systems: list[System] = []
        self._at_top: set[int] = set()
        self._top_connections: list[tuple[OutputPort, InputPort]] = []
        # Exported ports of ``scheme``: an inner input fed from the top, by
        # its source, and an inner output read at the top, by its port.
        self._inputs: dict[tuple[int, int], str] = {}
        self._outputs: dict[tuple[int, int], str] = {}
        self._into_scheme: list[tuple[OutputPort, str]] = []
        self._out_of_scheme: list[tuple[str, InputPort]] = []

    def AddSystem(self, system: System) -> System:  # noqa: N802 (Drake's name)
        if system.num_continuous_states() > 0:
            self._top_systems.append(system)
            self._at_top.add(id(system))
        else:
            self.inner.AddSystem(system)
        return system

    def AddNamedSystem(self, name: str, system: System) -> System:  # noqa: N802
        system.set_name(name)
        return self.AddSystem(system)

    def GetSystems(self) -> list[System]:  # noqa: N802
        return self._top_systems + list(self.inner.GetSystems())

    def _is_top(self, port) -> bool:
        return id(port.get_system()) in self._at_top

    def Connect(self, source: OutputPort, destination: InputPort) -> None:  # noqa: N802
        top_source, top_destination = self._is_top(source), self._is_top(destination)
        if top_source and top_destination:
            self._top_connections.append((source, destination))
        elif not top_source and not top_destination:
            self.inner.Connect(source, destination)
        elif top_source:
            key = _port_key(source)
            if key in self._inputs:
                self.inner.ConnectInput(self._inputs[key], destination)
            else:
                name = _port_name(destination)
                self.inner.ExportInput(destination, name)
                self._inputs[key] = name
                self._into_scheme.append((source, name))
        else:
            key = _port_key(source)
            if key not in self._outputs:
                self._outputs[key] = _port_name(source)
                self.inner.ExportOutput(source, self._outputs[key])
            self._out_of_scheme.append((self._outputs[key], destination))

    def Disconnect(self, source: OutputPort, destination: InputPort) -> None:  # noqa: N802
        if self._is_top(source) != self._is_top(destination):
            raise ValueError(f"cannot disconnect {_port_name(source)} from "
                             f"{_port_name(destination)}: the connection crosses into "
                             f"the '{SCHEME}' sub-diagram")
        if self._is_top(source):
            key = (_port_key(source), _port_key(destination))
            self._top_connections = [(a, b) for a, b in self._top_connections
                                     if (_port_key(a), _port_key(b)) != key]
        else:
            self.inner.Disconnect(source, destination)

    def Build(self) -> Diagram:  # noqa: N802
        """The diagram: flat when no system went to the top, else the top
        systems and ``scheme``."""
        if not self._top_systems:
            return self.inner.Build()
        scheme = self.inner.Build()
        scheme.set_name(SCHEME)
        top = DiagramBuilder()
        top.AddSystem(scheme)
        for system in self._top_systems:
            top.AddSystem(system)
        for source, destination in self._top_connections:
            top.Connect(source, destination)
        for source, name in self._into_scheme:
            top.Connect(source, scheme.GetInputPort(name))
        for name, destination in self._out_of_scheme:
            top.Connect(scheme.GetOutputPort(name), destination)
        return top.Build()


def _port_key(port) -> tuple[int, int]:
    return id(port.get_system()), int(port.get_index())


def _port_name(port) -> str:
    return f"{port.get_system().get_name()}.{port.get_name()}"
