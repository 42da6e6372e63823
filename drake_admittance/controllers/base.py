"""The port contract shared by every controller in the diagram.

Every controller, shipped or written by a user, declares (n joints):

- inputs ``q_r`` [n, rad], ``v_r`` [n, rad/s], ``a_r`` [n, rad/s²]: the
  reference and its derivatives (the admittance model's output, or q_d);
- input ``x`` [2n]: the plant state (q [rad], q̇ [rad/s]);
- input ``tau_ext_hat`` [n, N·m]: the estimated external torque;
- input ``xi`` [n, N·m]: the saturation compensator's state (zeros when the
  compensator is off);
- output ``tau`` [n, N·m]: the command before saturation;
- output ``e_v`` [n, rad/s]: e_v = q̇_r + K (q_r − q) − q̇, the compensator's
  input.

A controller may ignore inputs it does not need; they are still connected.

**Members** (``num_members`` K, for an ensemble of K robots in one
diagram): every port above is K times as wide, member-major (joint i of
member k at entry k n + i), except ``x`` [2Kn], the ensemble plant's state
[q_0, …, q_{K−1}, q̇_0, …, q̇_{K−1}]. The law's signals are then K rows
s = [q, q̇, q_r, q̇_r, q̈_r] (5n each, member k's row k, flattened), and a
single run is K = 1 of the same code. The adaptive NN controller runs on
this axis; the model-based controllers are single runs (K = 1).

**Sampled-data mode** (``sample_period`` h > 0, Baxter's torque loop: 1 ms),
the model of a controller running on the robot's 1 kHz computer. At every
t_k = k h the controller samples the plant state and the reference,
s_k = [x, q_r, q̇_r, q̈_r](t_k), computes τ_k from s_k (with τ̂_ext and ξ
read at t_k) and holds both until t_{k+1}: the ``tau`` output is τ_k, with
no delay between sampling and command. Every law that uses the errors
(e_v, α, α̇, the RBF features, the weight updates) uses s_k, so the
controller's continuous states (the network weights) integrate their update
law exactly over each period with its inputs held. Nothing the plant sees
then depends on its state between samples, so the control law's high gains
no longer make the continuous dynamics stiff; the price is the discrete
loop's own stability limit (``tracking_law.sampled_loop_factors``;
docs/paper.md, Sampled-data controller).
Discrete state: three groups, [s_k (5Kn), whatever a subclass holds with
it], τ_k (Kn) and e_v at s_k (Kn); the ``tau`` and ``e_v`` output ports are
the second and third groups themselves.

**Direct output** (``direct_output``, for a discrete-time plant whose time
step is the control period). A discrete plant steps at t_k from the values
its inputs have before the events at t_k, when the held τ would still be
τ_{k−1}: the plant would apply each command one period late. With
``direct_output`` the ``tau`` output is instead the law evaluated at the
present inputs (and the present weights), which at t_k is τ_k, the command
the sampling event computes and holds; so the discrete plant applies τ_k
over [t_k, t_{k+1}], as the continuous plant does. Between samples the
output then reads the plant's next state (a discrete plant shows x_{k+1}
after its step at t_k); only logs see that, and the log at t_k shows τ_k
where the held output shows τ_{k−1}.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer

from drake_admittance.controllers.tracking_law import TrackingGains, tracking_torque


class ControllerBase(LeafSystem):
    """Declares the controller port contract; subclasses implement
    :meth:`calc_torque` and, if they have one, their own state.

    ``K`` is the per-joint gain of the sliding variable e_v ([n], or
    [num_members, n] per member); ``num_members`` the number K of members
    (see the module docstring).
    """

    def __init__(self, n: int, K: np.ndarray, sample_period: float = 0.0,
                 held_size: int = 0, direct_output: bool = False, num_members: int = 1):
        super().__init__()
        self._n = n
        self._num_members = int(num_members)
        Kn = self._num_members * n
        self._K = np.asarray(K, dtype=float)
        # [K, K] per member row, for [e_q, q̇_r − q̇] side by side.
        gain = np.broadcast_to(self._K, (self._num_members, n))
        self._K2 = np.concatenate([gain, gain], axis=1)
        self._sample_period = float(sample_period)
        self._direct_output = bool(direct_output) and self._sample_period > 0
        self._q_r = self.DeclareVectorInputPort("q_r", Kn)
        self._v_r = self.DeclareVectorInputPort("v_r", Kn)
        self._a_r = self.DeclareVectorInputPort("a_r", Kn)
        self._x = self.DeclareVectorInputPort("x", 2 * Kn)
        self._tau_ext_hat = self.DeclareVectorInputPort("tau_ext_hat", Kn)
        self._xi = self.DeclareVectorInputPort("xi", Kn)
        if self._sample_period > 0:
            # Three groups: [s_k (5Kn), what a subclass holds too
            # (held_size), and with direct output t_k], τ_k (Kn) and e_v at
            # s_k (Kn), which the ``tau`` (or ``tau_held``) and ``e_v``
            # output ports read without a Python call.
            self._held_size = held_size
            self._sample_size = 5 * Kn + held_size + (1 if self._direct_output else 0)
            self._sample_index = self.DeclareDiscreteState(self._sample_size)
            self._tau_index = self.DeclareDiscreteState(Kn)
            self._e_v_index = self.DeclareDiscreteState(Kn)
            self.DeclarePeriodicDiscreteUpdateEvent(
                self._sample_period, 0.0, self._update_sample
            )

    @property
    def num_members(self) -> int:
        """The number K of members the ports carry (1: a single run)."""
        return self._num_members

    @property
    def sample_period(self) -> float:
        """The sampling period h [s]; zero in continuous time."""
        return self._sample_period

    def signal_tickets(self) -> set:
        """The dependency tickets of the signals the law's errors use: the
        inputs x, q_r, q̇_r, q̈_r in continuous time, the sample s_k when
        sampled."""
        if self._sample_period > 0:
            return {self.discrete_state_ticket(self._sample_index)}
        return self._tickets(self._x, self._q_r, self._v_r, self._a_r)

    def signals(self, context) -> np.ndarray:
        """[q, q̇, q_r, q̇_r, q̈_r (n each)] per member (5Kn, member k's at
        5kn) the law uses: the inputs, or s_k when sampled."""
        if self._sample_period > 0:
            return context.get_discrete_state(self._sample_index).value()[
                : 5 * self._num_members * self._n]
        return self._read_signals(context)

    def _read_signals(self, context) -> np.ndarray:
        K, n = self._num_members, self._n
        x = self._x.Eval(context).reshape(2, K, n)
        return np.concatenate([
            x[0], x[1], self._q_r.Eval(context).reshape(K, n),
            self._v_r.Eval(context).reshape(K, n), self._a_r.Eval(context).reshape(K, n),
        ], axis=1).reshape(-1)

    def _write_sample(self, context, sample: np.ndarray, tau: np.ndarray,
                      e_v: np.ndarray) -> None:
        """Writes the sample [s_k, held entries] of this context into
        ``sample``, τ_k into ``tau`` and e_v at s_k into ``e_v``: s_k from
        the inputs (with direct output, the law at the present inputs
        computed them), the rest by :meth:`_write_held`."""
        n = self._num_members * self._n
        end = 5 * n + self._held_size
        if self._direct_output:
            present = self._present_cache.Eval(context)
            sample[: 5 * n] = present[0]
            self._write_held(context, present, tau, e_v, sample[5 * n:end])
            sample[end] = context.get_time()
        else:
            signals = self._read_signals(context)
            sample[: 5 * n] = signals
            self._write_held(context, (signals,), tau, e_v, sample[5 * n:end])

    def _write_held(self, context, present: tuple, tau: np.ndarray, e_v: np.ndarray,
                    out: np.ndarray) -> None:
        """Writes τ_k into ``tau``, e_v into ``e_v`` and the held entries
        into ``out``, from :meth:`calc_sample` at the signals ``present[0]``
        (with direct output ``present`` is :meth:`_present_law`'s result, τ_k
        its second entry; a subclass may write them in place instead)."""
        e_v[:] = self._error_terms(present[0])[1].reshape(-1)
        if self._direct_output and out.size == 0:
            tau[:] = present[1]
            return
        parts = self.calc_sample(context, present[0])
        tau[:] = parts[0]
        start = 0
        for part in parts[1:]:
            out[start : start + part.size] = part
            start += part.size
        if start != out.size:
            raise ValueError(
                f"{self.get_name()}: calc_sample gave {start + tau.size} entries, "
                f"the sample holds {out.size + tau.size}"
            )

    def calc_sample(self, context, signals: np.ndarray) -> tuple[np.ndarray, ...]:
        """What the sampling event holds besides s_k: (τ_k,) and, in a
        subclass that declared ``held_size``, more arrays after it."""
        return (self.calc_torque(context, signals),)

    def held(self, context) -> np.ndarray:
        """The subclass's held entries of the sample (after s_k)."""
        start = 5 * self._num_members * self._n
        return context.get_discrete_state(self._sample_index).value()[
            start:start + self._held_size]

    def held_torque(self, context) -> np.ndarray:
        """τ_k, the command the last sampling event computed and holds."""
        return context.get_discrete_state(self._tau_index).value()

    def _update_sample(self, context, discrete_state) -> None:
        self._write_sample(context, discrete_state.get_mutable_value(self._sample_index),
                           discrete_state.get_mutable_value(self._tau_index),
                           discrete_state.get_mutable_value(self._e_v_index))

    def initialize_sample(self, context) -> None:
        """Sets s_k and τ_k from this context's inputs, as the sampling
        event at t = 0 does (the diagram calls it after setting the plant
        state, so derivatives evaluated before the first step agree)."""
        if self._sample_period > 0:
            Kn = self._num_members * self._n
            sample, tau, e_v = np.empty(self._sample_size), np.empty(Kn), np.empty(Kn)
            self._write_sample(context, sample, tau, e_v)
            context.SetDiscreteState(self._sample_index, sample)
            context.SetDiscreteState(self._tau_index, tau)
            context.SetDiscreteState(self._e_v_index, e_v)

    def _declare_outputs(self, tau_prerequisites) -> None:
        """Declares ``tau`` with the given prerequisites (in sampled-data
        mode: the sample only) and ``e_v``, which depends on the law's signals
        only."""
        Kn = self._num_members * self._n
        if self._direct_output:
            tau_prerequisites = set(tau_prerequisites) | {
                self.discrete_state_ticket(self._sample_index),
                self.discrete_state_ticket(self._tau_index), self.time_ticket()}
            # The law at the present inputs, for the output at a sample time
            # and for the sampling event there.
            self._present_cache = self.DeclareCacheEntry(
                description="the control law at the present inputs",
                value_producer=ValueProducer(
                    allocate=lambda: AbstractValue.Make(object()),
                    calc=lambda context, value: value.set_value(self._present_law(context)),
                ),
                prerequisites_of_calc=set(tau_prerequisites),
            )
            self.DeclareVectorOutputPort(
                "tau", Kn, self._calc_tau, prerequisites_of_calc=tau_prerequisites)
            self.DeclareStateOutputPort("tau_held", self._tau_index)
        elif self._sample_period > 0:
            self.DeclareStateOutputPort("tau", self._tau_index)
        else:
            self.DeclareVectorOutputPort(
                "tau", Kn, self._calc_tau, prerequisites_of_calc=set(tau_prerequisites))
        if self._sample_period > 0:
            self.DeclareStateOutputPort("e_v", self._e_v_index)
        else:
            self.DeclareVectorOutputPort(
                "e_v", Kn, self._calc_e_v, prerequisites_of_calc=self.signal_tickets())

    def _tracking_torque(self, context, gains: TrackingGains, e_q: np.ndarray,
                         e_v: np.ndarray, model_terms: np.ndarray) -> np.ndarray:
        """Eq. (26) with this context's ξ and τ̂_ext (see
        :func:`tracking_law.tracking_torque`), in the shape of e_q ([n], or
        [K, n] per member)."""
        shape = e_q.shape
        tau_ext_hat = (self._tau_ext_hat.Eval(context).reshape(shape)
                       if gains.tau_ext_feedforward else None)
        return tracking_torque(gains, e_q, e_v, model_terms,
                               self._xi.Eval(context).reshape(shape), tau_ext_hat)

    def _tickets(self, *ports) -> set:
        return {self.input_port_ticket(p.get_index()) for p in ports}

    @property
    def num_joints(self) -> int:
        return self._n

    def errors(self, context, signals: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """q, q̇, e_q, e_v, α and α̇ of eq. (25) from :meth:`signals` (or the
        given [q, q̇, q_r, q̇_r, q̈_r] per member), each Kn wide, member-major."""
        n = self._n
        if signals is None:
            signals = self.signals(context)
        e_q, e_v, rates = self._error_terms(signals)
        rows = np.reshape(signals, (self._num_members, 5 * n))
        return {
            "q": rows[:, :n].reshape(-1),
            "v": rows[:, n:2 * n].reshape(-1),
            "e_q": e_q.reshape(-1),
            "alpha": rates[:, :n].reshape(-1),
            "e_v": e_v.reshape(-1),
            "alpha_dot": rates[:, n:].reshape(-1),
        }

    def _error_terms(self, signals: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(e_q, e_v [K, n], [α, α̇] [K, 2n]) of eq. (25) from the rows
        [q, q̇, q_r, q̇_r, q̈_r] of the members:
        [e_q, q̇_r − q̇] = [q_r, q̇_r] − [q, q̇] and
        [α, α̇] = [q̇_r, q̈_r] + K [e_q, q̇_r − q̇], each in one array operation."""
        n = self._n
        signals = signals.reshape(self._num_members, 5 * n)
        differences = signals[:, 2 * n:4 * n] - signals[:, :2 * n]
        rates = signals[:, 3 * n:5 * n] + self._K2 * differences
        return differences[:, :n], rates[:, :n] - signals[:, n:2 * n], rates

    def _calc_e_v(self, context, output) -> None:
        output.SetFromVector(self._error_terms(self.signals(context))[1].reshape(-1))

    @property
    def direct_output(self) -> bool:
        """Whether ``tau`` is the law at the present inputs in sampled mode
        (for a discrete plant; see the module docstring)."""
        return self._direct_output

    def _present_law(self, context) -> tuple:
        """(signals, τ) of the law at the present inputs (direct output); a
        subclass may add what its sampling event holds besides."""
        signals = self._read_signals(context)
        return signals, self.calc_torque(context, signals)

    def _calc_tau(self, context, output) -> None:
        if self._direct_output:
            # At the next sample time, before its event: the law now (τ_k);
            # else the τ held (between samples, e.g. an integrator's stages).
            t_k = context.get_discrete_state(self._sample_index).value()[-1]
            if context.get_time() >= t_k + (1.0 - 1e-6) * self._sample_period:
                output.SetFromVector(self._present_cache.Eval(context)[1])
                return
            output.SetFromVector(context.get_discrete_state(self._tau_index).value())
        else:
            output.SetFromVector(self.calc_torque(context))

    def calc_torque(self, context, signals: np.ndarray | None = None
                   ) -> np.ndarray:  # pragma: no cover - abstract
        """The control law τ [Kn, N·m] at this context, from :meth:`signals`
        or the given [q, q̇, q_r, q̇_r, q̈_r] per member."""
        raise NotImplementedError
