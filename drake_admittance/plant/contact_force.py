"""The total contact force the environment exerts on the robot, in world."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.systems.framework import LeafSystem


class RobotContactForce(LeafSystem):
    """Sums the point-contact forces between the world (the obstacle is
    welded to it) and the robot's bodies.

    Drake's ``PointPairContactInfo.contact_force()`` is the force on body B,
    expressed in world; a pair whose body A is the robot's counts with the
    opposite sign. Pairs between two robot bodies are left out. The result
    is the net force of the environment on the robot [3, N], world frame: in
    the shipped wall scenarios it is the hand's (gripper, hand and wrist
    housing all touch the box).

    Meant for logging: its input is the plant's contact results, which a
    periodic VectorLogSink evaluates only at its publish times.

    Ports: input ``contact_results`` (abstract ContactResults); output
    ``f_contact`` [3, N].

    Given the model ``instances`` of K robots in one plant (an ensemble's
    members), the output is 3 K wide: entries 3k … 3k + 2 are the force on
    the bodies of ``instances[k]`` alone.
    """

    def __init__(self, plant: MultibodyPlant, instances=None):
        super().__init__()
        self._world = plant.world_body().index()
        self._input = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults()))
        if instances is None:
            self.DeclareVectorOutputPort("f_contact", 3, self._calc)
            return
        self._member_of = {body: k for k, instance in enumerate(instances)
                           for body in plant.GetBodyIndices(instance)}
        self._K = len(instances)
        self.DeclareVectorOutputPort("f_contact", 3 * self._K, self._calc_members)

    def _calc(self, context, output) -> None:
        results = self._input.Eval(context)
        total = np.zeros(3)
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            a, b = info.bodyA_index(), info.bodyB_index()
            if a == self._world and b != self._world:
                total += info.contact_force()
            elif b == self._world and a != self._world:
                total -= info.contact_force()
        output.SetFromVector(total)

    def _calc_members(self, context, output) -> None:
        results = self._input.Eval(context)
        total = np.zeros((self._K, 3))
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            a, b = info.bodyA_index(), info.bodyB_index()
            if a == self._world and b in self._member_of:
                total[self._member_of[b]] += info.contact_force()
            elif b == self._world and a in self._member_of:
                total[self._member_of[a]] -= info.contact_force()
        output.SetFromVector(total.reshape(-1))
