"""The appendix's gain conditions, tested on both sides of each boundary."""

import pytest

from drake_admittance.controllers.adaptive_nn import AdaptiveNNConfig
from drake_admittance.diagram.build import DiagramConfig
from drake_admittance.runs.stability import stability_warnings
from drake_admittance.systems.saturation_compensator import SaturationCompensatorConfig

NAMES = ("joint1", "joint2")


def config(K_v, K_xi=None):
    return DiagramConfig(
        controller=AdaptiveNNConfig(K_v=K_v),
        compensator=None if K_xi is None else SaturationCompensatorConfig(K_xi=K_xi),
    )


@pytest.mark.parametrize("eps, violated", [(1e-6, False), (-1e-6, True)])
def test_K_v_minus_identity(eps, violated):
    warnings = stability_warnings(config([1.0 + eps, 5.0]), NAMES)
    assert any("K_v − I" in w and "joint1" in w for w in warnings) == violated


@pytest.mark.parametrize("eps, violated", [(1e-6, False), (-1e-6, True)])
def test_compensator_condition(eps, violated):
    # 2 K_ξ − 1 − K_v² = 0 at K_ξ = (1 + K_v²) / 2 = 13 for K_v = 5.
    warnings = stability_warnings(config([5.0, 5.0], [13.0 + eps, 13.0]), NAMES)
    assert any("2K_ξ" in w and "joint1" in w for w in warnings) == violated


def test_paper_test_b_gains_violate_the_compensator_condition():
    K_v = [5, 6, 5, 4, 1, 1, 1]
    K_xi = [25, 0, 0, 0, 0, 0, 0]
    names = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")
    warnings = stability_warnings(config(K_v, K_xi), names)
    assert len(warnings) == 1
    assert "s1, e0, e1, w0, w1, w2" in warnings[0]
    assert "s0" not in warnings[0].split("on ")[1].split(" (")[0]
