"""Helpers of the member-axis tests (K members against K single
instances): the members' plants, the comparison to rounding, member k's
slice of a K n-wide vector and of a plant state, one periodic update."""

import numpy as np

from drake_admittance.ensemble.plant import make_ensemble_nominal_plant
from drake_admittance.plant.ensemble_nominal import EnsembleNominalModel
from drake_admittance.plant.nominal_model import NominalModel
from drake_admittance.plant.robot_plant import BAXTER, PlantConfig, make_nominal_plant

H = 0.001
N = 7
# The bound "to rounding": relative to each signal's scale.
RTOL = 1e-12

PLANTS = [PlantConfig(), PlantConfig(payload_mass=0.8),
          PlantConfig(link_mass_scale=[1.0, 1.1, 0.9, 1.2, 1.0, 0.8, 1.3])]


def close(a, b, rtol=RTOL):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, (a.shape, b.shape)
    scale = max(np.abs(b).max(), 1e-300)
    assert np.abs(a - b).max() <= rtol * scale, (np.abs(a - b).max(), scale)


def member(values, k: int, width: int = N) -> np.ndarray:
    """Member k's entries of a member-major vector of ``width`` per member."""
    return np.asarray(values)[k * width:(k + 1) * width]


def member_state(x: np.ndarray, k: int, K: int) -> np.ndarray:
    """Member k's [q, v] of the state [q of all K members, v of all]."""
    q, v = x.reshape(2, K, N)
    return np.concatenate([q[k], v[k]])


def update(system, context) -> None:
    """One periodic discrete update of ``system`` applied to ``context``."""
    values = system.EvalUniquePeriodicDiscreteUpdate(context)
    context.get_mutable_discrete_state().SetFrom(values)


def nominal_models():
    """A single NominalModel per plant of PLANTS, and their ensemble's."""
    singles = [NominalModel(make_nominal_plant(c), BAXTER) for c in PLANTS]
    batched = EnsembleNominalModel(make_ensemble_nominal_plant(PLANTS), BAXTER, len(PLANTS))
    return singles, batched
