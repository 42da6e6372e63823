"""diagram.nesting: systems with continuous state at the top of the diagram,
the rest in ``scheme``, with the numbers of the flat diagram."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, ConstantVectorSource, Gain, Integrator, VectorLogSink

import drake_admittance.diagram.build as build_module
from drake_admittance import build_diagram, load_scenario, simulate
from drake_admittance.diagram.nesting import SCHEME, NestingBuilder


def _wire(builder):
    """ẋ = 2 + 3 x (integrator x at the top when nested), read by two
    state-free systems; the integrator's output also feeds the sum twice."""
    source = builder.AddNamedSystem("source", ConstantVectorSource([2.0]))
    add = builder.AddNamedSystem("add", Adder(2, 1))
    x = builder.AddNamedSystem("x", Integrator(1))
    feedback = builder.AddNamedSystem("feedback", Gain(3.0, 1))
    twice = builder.AddNamedSystem("twice", Adder(2, 1))
    log = builder.AddNamedSystem("log", VectorLogSink(1, 0.01))
    builder.Connect(source.get_output_port(), add.get_input_port(0))
    builder.Connect(feedback.get_output_port(), add.get_input_port(1))
    builder.Connect(add.get_output_port(), x.get_input_port())
    builder.Connect(x.get_output_port(), feedback.get_input_port())
    builder.Connect(x.get_output_port(), twice.get_input_port(0))
    builder.Connect(x.get_output_port(), twice.get_input_port(1))
    builder.Connect(twice.get_output_port(), log.get_input_port())
    return builder.Build(), log


def _logged(diagram, log) -> np.ndarray:
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.2)
    return log.FindLog(simulator.get_context()).data()


def test_the_state_goes_to_the_top_and_the_numbers_stay():
    flat, flat_log = _wire(DiagramBuilder())
    nested, nested_log = _wire(NestingBuilder(DiagramBuilder()))
    assert [s.get_name() for s in nested.GetSystems()] == [SCHEME, "x"]
    scheme = nested.GetSystems()[0]
    assert sorted(s.get_name() for s in scheme.GetSystems()) == [
        "add", "feedback", "log", "source", "twice"]
    # One exported input for the integrator's two readers in 'scheme'
    # (fan-out), one exported output for the integrator's input.
    assert scheme.num_input_ports() == 1 and scheme.num_output_ports() == 1
    values = _logged(nested, nested_log)
    np.testing.assert_array_equal(values, _logged(flat, flat_log))
    # The continuous state in the flat order: the integrator's alone here.
    assert nested.CreateDefaultContext().num_continuous_states() == 1
    # x(t) = (2/3)(e^{3t} − 1), logged twice over.
    t = np.arange(values.shape[1]) * 0.01
    np.testing.assert_allclose(values[0], 2 * (2 / 3) * np.expm1(3 * t), rtol=1e-3, atol=1e-6)


def test_without_continuous_state_the_diagram_is_flat():
    builder = NestingBuilder(DiagramBuilder())
    source = builder.AddNamedSystem("source", ConstantVectorSource([1.0]))
    gain = builder.AddNamedSystem("gain", Gain(2.0, 1))
    builder.Connect(source.get_output_port(), gain.get_input_port())
    assert [s.get_name() for s in builder.Build().GetSystems()] == ["source", "gain"]


def test_a_connection_across_cannot_be_disconnected():
    builder = NestingBuilder(DiagramBuilder())
    source = builder.AddNamedSystem("source", ConstantVectorSource([1.0]))
    x = builder.AddNamedSystem("x", Integrator(1))
    builder.Connect(source.get_output_port(), x.get_input_port())
    with pytest.raises(ValueError, match="crosses into the 'scheme' sub-diagram"):
        builder.Disconnect(source.get_output_port(), x.get_input_port())


@pytest.mark.parametrize("override, top", [
    ("", [SCHEME, "controller"]),
    ("{preset: study}", None),  # the discrete plant: no continuous state, flat
])
def test_a_shipped_scenario_nested_equals_it_flat(monkeypatch, override, top):
    _, config = load_scenario("baxter_admittance", override=override or None)
    nested = build_diagram(config)
    names = [s.get_name() for s in nested.diagram.GetSystems()]
    if top is not None:
        assert names == top
    else:
        assert SCHEME not in names and "plant" in names
    monkeypatch.setattr(build_module, "NestingBuilder", lambda builder: builder)
    flat = build_diagram(config)
    assert SCHEME not in [s.get_name() for s in flat.diagram.GetSystems()]
    # The continuous state in the flat order: [q, v of the plant, the weights].
    contexts = [h.diagram.CreateDefaultContext() for h in (nested, flat)]
    for handles, context in zip((nested, flat), contexts, strict=True):
        handles.initialize(context)
    np.testing.assert_array_equal(*(c.get_continuous_state_vector().CopyToVector()
                                    for c in contexts))
    a = simulate(nested, final_time=0.05).signals
    b = simulate(flat, final_time=0.05).signals
    assert sorted(a) == sorted(b)
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
