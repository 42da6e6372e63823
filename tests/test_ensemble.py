"""Ensembles: each batched system at K = 3 with different parameters per
member against three K = 1 instances of the unbatched system, and a K = 4
study-mode ensemble of baxter_admittance against its 4 runs alone."""

import copy

import numpy as np
import pytest
from member_axis_helpers import (
    H,
    N,
    close,
    member,
    member_state,
    nominal_models,
    update,
)

from drake_admittance.controllers.adaptive_nn import AdaptiveNNConfig, AdaptiveNNController
from drake_admittance.ensemble.diagram import build_ensemble, check_members
from drake_admittance.plant.robot_plant import (
    BAXTER,
    PlantConfig,
    joint_position_limits,
    make_nominal_plant,
)
from drake_admittance.systems.external_torque import ExternalTorqueSource, LinearStateTorque
from drake_admittance.systems.momentum_observer import MomentumObserver, MomentumObserverConfig


@pytest.fixture(scope="module")
def models():
    return nominal_models()


def _states(rng, K, at_rest=None):
    q = np.array(BAXTER.q0) + rng.uniform(-0.3, 0.3, (K, N))
    v = rng.uniform(-1.0, 1.0, (K, N))
    if at_rest is not None:
        v[at_rest] = 0.0
    return q, v


def test_nominal_terms_of_all_members_from_one_plant(models):
    singles, batched = models
    rng = np.random.default_rng(0)
    q, v = _states(rng, 3, at_rest=1)
    p, coriolis_t, G = batched.observer_terms(q, v)
    D_previous = batched.mass_matrix(q + 1e-3 * v)
    p_s, g_s, D_s = batched.sample_terms(q, v, D_previous, H)
    for k, single in enumerate(singles):
        for got, expected in zip((p[k], coriolis_t[k], G[k]),
                                 single.observer_terms(q[k], v[k]), strict=True):
            close(got, expected)
        close(batched.damping[k], single.damping)
        for got, expected in zip((p_s[k], g_s[k], D_s[k]),
                                 single.sample_terms(q[k], v[k], D_previous[k], H), strict=True):
            close(got, expected)
    assert not np.array_equal(D_s[0], D_s[1])  # the members' models differ


def _nn_configs():
    configs = []
    for k in range(3):
        c = AdaptiveNNConfig(K=[10.0 + k], K_v=[5.0, 6.0, 5.0, 4.0, 1.0, 1.0, 1.0 + k],
                             K_s=[2.0 - 0.5 * k], boundary_width=[0.05 * (k + 1)],
                             robust_term="boundary_layer", weight_update="per_period")
        c.D.theta, c.C.delta = [0.01 * (k + 1)], [15.0 - 5.0 * k]
        c.G.delta = [0.0] if k == 2 else [15.0]  # δ = 0: the a = 0 limit
        c.rbf.v_max, c.rbf.width_factor = 1.5 + k, 1.0 + 0.2 * k
        configs.append(c)
    return configs


def _fix_inputs(systems, contexts, batched, batched_context, rng, K):
    """Random inputs, the same for member k of ``batched`` and single k."""
    values = {name: rng.uniform(-1, 1, (K, N)) for name in
              ("q_r", "v_r", "a_r", "tau_ext_hat", "xi")}
    q, v = _states(rng, K)
    for name, value in values.items():
        batched.GetInputPort(name).FixValue(batched_context, value.reshape(-1))
    batched.GetInputPort("x").FixValue(batched_context, np.concatenate([q, v]).reshape(-1))
    for k, (system, context) in enumerate(zip(systems, contexts, strict=True)):
        for name, value in values.items():
            system.GetInputPort(name).FixValue(context, value[k])
        system.GetInputPort("x").FixValue(context, np.concatenate([q[k], v[k]]))


@pytest.mark.parametrize("direct", [True, False])
def test_batched_nn_controller_equals_three_single_controllers(direct):
    configs = _nn_configs()
    limits = joint_position_limits(make_nominal_plant(PlantConfig()), BAXTER)
    singles = [AdaptiveNNController(N, c, limits, sample_period=H, direct_output=direct)
               for c in configs]
    batched = AdaptiveNNController(N, configs, [limits] * 3, sample_period=H,
                                   direct_output=direct)
    contexts = [s.CreateDefaultContext() for s in singles]
    context = batched.CreateDefaultContext()
    rng = np.random.default_rng(1)
    _fix_inputs(singles, contexts, batched, context, rng, 3)
    for s, c in zip(singles, contexts, strict=True):
        s.initialize_sample(c)
    batched.initialize_sample(context)
    for step in range(1, 6):
        # The events at t_k read inputs set just before them, then the
        # outputs at t_k + h (with direct output the law at new inputs).
        update(batched, context)
        for s, c in zip(singles, contexts, strict=True):
            update(s, c)
        for c in contexts + [context]:
            c.SetTime(step * H)
        _fix_inputs(singles, contexts, batched, context, rng, 3)
        outputs = {name: batched.GetOutputPort(name).Eval(context)
                   for name in ("tau", "e_v", "weights_norm")}
        for k, (s, c) in enumerate(zip(singles, contexts, strict=True)):
            close(member(outputs["tau"], k), s.GetOutputPort("tau").Eval(c))
            close(member(outputs["e_v"], k), s.GetOutputPort("e_v").Eval(c))
            close(member(outputs["weights_norm"], k, 3),
                   s.GetOutputPort("weights_norm").Eval(c))
        # Between samples, the weights of the exact solution at t_k + h/3.
        for c in contexts + [context]:
            c.SetTime((step + 1.0 / 3.0) * H)
        norms = batched.GetOutputPort("weights_norm").Eval(context)
        for k, (s, c) in enumerate(zip(singles, contexts, strict=True)):
            close(member(norms, k, 3), s.GetOutputPort("weights_norm").Eval(c))
        for c in contexts + [context]:
            c.SetTime(step * H)
    assert np.all(np.asarray(batched.GetOutputPort("weights_norm").Eval(context)) > 0)


@pytest.mark.parametrize("mode, hold", [("sample_difference", True),
                                        ("central_difference", False)])
def test_batched_observer_equals_three_single_observers(models, mode, hold):
    singles_model, batched_model = models
    configs = [MomentumObserverConfig(K_p=[3.2 + k], coulomb_friction=[0.3 * k],
                                      coulomb_velocity_scale=0.01 * (k + 1),
                                      coriolis_transpose=mode) for k in range(3)]
    singles = [MomentumObserver(m, c, sample_period=H, hold_applied_torque=hold)
               for m, c in zip(singles_model, configs, strict=True)]
    batched = MomentumObserver(batched_model, configs, H, hold_applied_torque=hold)
    contexts = [s.CreateDefaultContext() for s in singles]
    context = batched.CreateDefaultContext()
    rng = np.random.default_rng(2)

    def fix():
        q, v = _states(rng, 3)
        tau = rng.uniform(-5, 5, (3, N))
        batched.GetInputPort("x").FixValue(context, np.concatenate([q, v]).reshape(-1))
        batched.GetInputPort("tau_applied").FixValue(context, tau.reshape(-1))
        for k, (s, c) in enumerate(zip(singles, contexts, strict=True)):
            s.GetInputPort("x").FixValue(c, np.concatenate([q[k], v[k]]))
            s.GetInputPort("tau_applied").FixValue(c, tau[k])
        return np.concatenate([q, v]).reshape(-1)

    x0 = fix()
    batched.set_initial_momentum(context, x0)
    for k, (s, c) in enumerate(zip(singles, contexts, strict=True)):
        s.set_initial_momentum(c, member_state(x0, k, 3))
    for step in range(1, 6):
        fix()
        update(batched, context)
        for s, c in zip(singles, contexts, strict=True):
            update(s, c)
        for c in contexts + [context]:
            c.SetTime(step * H)
        estimate = batched.GetOutputPort("tau_ext_hat").Eval(context)
        p_hat = batched.p_hat(context)
        for k, (s, c) in enumerate(zip(singles, contexts, strict=True)):
            close(member(estimate, k), s.GetOutputPort("tau_ext_hat").Eval(c))
            close(p_hat[k], s.p_hat(c))
    assert np.abs(estimate).max() > 0


def test_batched_external_torque_equals_three_single_sources():
    configs = [LinearStateTorque(a=[0.3 + k], b=[0.2 * k], t_on=0.1 * k, t_off=0.1 * k + 0.15)
               for k in range(3)]
    singles = [ExternalTorqueSource(N, c) for c in configs]
    batched = ExternalTorqueSource(N, configs)
    rng = np.random.default_rng(3)
    context = batched.CreateDefaultContext()
    contexts = [s.CreateDefaultContext() for s in singles]
    x = rng.uniform(-1, 1, 6 * N)
    batched.get_input_port().FixValue(context, x)
    for k, (s, c) in enumerate(zip(singles, contexts, strict=True)):
        s.get_input_port().FixValue(c, member_state(x, k, 3))
    for t in (0.0, 0.12, 0.2, 0.26, 0.4):
        for c in contexts + [context]:
            c.SetTime(t)
        tau = batched.get_output_port().Eval(context)
        for k, (s, c) in enumerate(zip(singles, contexts, strict=True)):
            np.testing.assert_array_equal(member(tau, k), s.get_output_port().Eval(c))


@pytest.mark.parametrize("chunk", [2, 8])
def test_batched_admittance_equals_three_single_admittances(chunk):
    from drake_admittance.ensemble.admittance import EnsembleJointAdmittance
    from drake_admittance.systems.admittance import AdmittanceConfig, JointAdmittance

    configs = [AdmittanceConfig(M_d=[5.0 + k], C_d=[10.0 - 2.0 * k], K_d=[20.0 + 7.0 * k])
               for k in range(3)]
    singles = [JointAdmittance(N, c, sample_period=H, discrete_time=True) for c in configs]
    batched = EnsembleJointAdmittance(N, configs, sample_period=H, discrete_time=True,
                                      chunk=chunk)
    context = batched.CreateDefaultContext()
    contexts = [s.CreateDefaultContext() for s in singles]
    rng = np.random.default_rng(4)
    for _ in range(5):
        for name in ("q_d", "v_d", "a_d", "tau_ext_hat"):
            value = rng.uniform(-1, 1, 3 * N)
            batched.GetInputPort(name).FixValue(context, value)
            for k, (s, c) in enumerate(zip(singles, contexts, strict=True)):
                s.GetInputPort(name).FixValue(c, member(value, k))
        for name in ("q_r", "v_r", "a_r"):
            out = batched.GetOutputPort(name).Eval(context)
            for k, (s, c) in enumerate(zip(singles, contexts, strict=True)):
                np.testing.assert_array_equal(member(out, k), s.GetOutputPort(name).Eval(c))
        update(batched, context)
        for s, c in zip(singles, contexts, strict=True):
            update(s, c)
    assert np.abs(batched.GetOutputPort("a_r").Eval(context)).max() > 0


def _study_members(K):
    from drake_admittance.config.scenario_file import load_scenario, shipped_scenario_file

    _, base = load_scenario(shipped_scenario_file("baxter_admittance"), "baxter_admittance",
                            "{preset: study}")
    members = []
    for k in range(K):
        m = copy.deepcopy(base)
        m.controller.K_v = [5.0 + k, 6.0, 5.0, 4.0, 1.0, 1.0, 1.0]
        m.controller.G.theta = [0.01 * (1 + k)]
        m.observer.K_p = [3.2 + k]
        m.admittance.K_d = [20.0 + 5.0 * k]
        m.q0 = [0.06 + 0.01 * k, -1.0, 1.19, 1.94, -0.67, 1.03, -0.5]
        # Windows inside the horizon, one member's after it.
        m.external_torque.t_on, m.external_torque.t_off = 0.1 * k, 0.1 * k + 0.15
        m.plant.payload_mass = 0.3 * k
        members.append(m)
    return members


def test_ensemble_of_four_equals_the_four_runs_alone():
    """Study mode, 0.3 s: every logged signal of each member equals its run
    alone to 1e-12 of the signal's scale (measured: bit-identical, except
    the weight norms, which sum in another order, at 2e-19 absolute)."""
    from pydrake.systems.analysis import Simulator

    from drake_admittance.runs.run import build

    members = _study_members(4)
    ensemble = build_ensemble(members)
    simulator = Simulator(ensemble.diagram)
    ensemble.initialize(simulator.get_mutable_context())
    simulator.Initialize()
    simulator.AdvanceTo(0.3)
    peak_torques = []
    for k, scenario in enumerate(members):
        alone = build(copy.deepcopy(scenario))
        single = Simulator(alone.diagram)
        alone.initialize(single.get_mutable_context())
        single.Initialize()
        single.AdvanceTo(0.3)
        logs = ensemble.member_logs(simulator.get_context(), k)
        assert set(logs) == set(alone.loggers) | {"t"}
        for name, logger in alone.loggers.items():
            expected = logger.FindLog(single.get_context()).data().T
            assert logs[name].shape == expected.shape
            close(logs[name], expected)
        np.testing.assert_array_equal(logs["x"], alone.loggers["x"].FindLog(
            single.get_context()).data().T)
        peak_torques.append(np.abs(logs["tau_ext"]).max())
    # The torque acted within the horizon on members 0-2, not on member 3.
    assert min(peak_torques[:3]) > 0 and peak_torques[3] == 0


def test_members_that_differ_in_structure_are_refused():
    members = _study_members(2)
    members[1].compensator = None
    check_members(members)
    members[1].plant.time_step = 0.0
    with pytest.raises(ValueError, match=r"members\[1\]\.plant\.time_step"):
        check_members(members)
    members[1].plant.time_step = members[0].plant.time_step
    members[1].control_period = 0.002
    with pytest.raises(ValueError, match=r"members\[1\]\.control_period"):
        check_members(members)
