"""Robot-side gravity compensation, as Baxter's torque mode adds it."""

from __future__ import annotations

from pydrake.systems.framework import LeafSystem

from drake_admittance.nominal_model import NominalModel


class GravityCompensation(LeafSystem):
    """Adds the nominal gravity torque to the (saturated) user command.

    Baxter in torque mode adds g(q) from its own model to the user's command
    unless the user switches it off. This block models that, after the
    saturation of the user's command::

        τ_a = Sat(τ) + G_nom(q)

    where G_nom(q) = −τ_g(q) is the nominal model's gravity torque. The
    observer must then receive τ_a, the total torque the actuators deliver.

    Ports (n joints): inputs ``tau`` [n, N·m] (the saturated command) and
    ``x`` [2n] (plant state); output ``tau_applied`` [n, N·m], with direct
    feedthrough from both.
    """

    def __init__(self, model: NominalModel):
        super().__init__()
        n = model.n
        self._model = model
        self._n = n
        self._tau = self.DeclareVectorInputPort("tau", n)
        self._x = self.DeclareVectorInputPort("x", 2 * n)
        self.DeclareVectorOutputPort("tau_applied", n, self._calc)

    def _calc(self, context, output) -> None:
        q = self._x.Eval(context)[: self._n]
        output.SetFromVector(self._tau.Eval(context) + self._model.gravity(q))
