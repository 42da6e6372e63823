"""The generated reference of the scenario file format stays in step with
the config dataclasses."""

import dataclasses
from pathlib import Path

from drake_admittance.config import doc as scenario_doc
from drake_admittance.systems.saturation import SaturationConfig

DOCS = Path(__file__).resolve().parents[1] / "docs"


def test_committed_scenarios_md_is_what_the_script_writes():
    committed = (DOCS / "scenarios.md").read_text(encoding="utf-8")
    assert committed == scenario_doc.render(), (
        "docs/scenarios.md is stale: run python -m drake_admittance.config.doc")


def test_every_field_has_a_documentation_comment():
    assert scenario_doc.undocumented_fields() == []


def test_every_simulator_config_field_is_described():
    from pydrake.systems.analysis import SimulatorConfig

    names = [f.name for f in SimulatorConfig.__fields__]
    assert sorted(scenario_doc.SIMULATOR_FIELD_DOCS) == sorted(names)


@dataclasses.dataclass
class _Limits:
    """Limits of a made-up subsystem."""

    # Rate limit of the command [N·m/s].
    rate_limit: float = 100.0
    undocumented: int = 3
    unit_only: list[float] = dataclasses.field(default_factory=lambda: [1.0])  # [s]


@dataclasses.dataclass
class _Root:
    """A made-up config."""

    # The limits; null: none.
    limits: _Limits | SaturationConfig | None = None
    # The saturation.
    saturation: SaturationConfig = dataclasses.field(
        default_factory=lambda: SaturationConfig(tau_max=[7.0]))


def test_a_new_field_shows_up_with_type_default_and_comment():
    text = scenario_doc.render([(_Root, "")], intro="")
    assert "| `rate_limit` | float | `100.0` | Rate limit of the command [N·m/s]. |" in text
    assert "At `limits` (tag `!_Limits`)." in text
    assert ("| `limits` | [`!_Limits` (untagged)](#_limits) / "
            "[`!SaturationConfig`](#saturationconfig) or null | `null` |") in text
    # A struct's table shows the defaults of the first place it appears (here
    # `limits`, a default SaturationConfig); other places give the differences.
    assert "| `tau_max` | list of float | `[5.0]` | Upper torque limit per joint [N·m]. |" in text
    assert ("| `saturation` | [SaturationConfig](#saturationconfig) | its table's defaults "
            "except tau_max: [7.0] | The saturation. |") in text
    assert sorted(scenario_doc.undocumented_fields([(_Root, "")])) == [
        "_Limits.undocumented", "_Limits.unit_only"]


def test_every_shipped_section_is_rendered():
    text = scenario_doc.render()
    names = [s.cls.__name__ for s in scenario_doc.sections()]
    for name in ("Scenario", "SimulatorConfig", "PlantConfig", "ObstacleConfig",
                 "ContactConfig", "TrajectoryConfig", "AdaptiveNNConfig",
                 "AdaptiveImpedanceConfig", "PdGravityConfig", "ComputedTorqueConfig",
                 "MomentumObserverConfig", "AdmittanceConfig", "TaskSpaceAdmittanceConfig",
                 "SaturationConfig", "SaturationCompensatorConfig", "LinearStateTorque",
                 "ConstantTorque", "SinusoidalTorque", "Comparison"):
        assert name in names
        assert f"\n## {name}\n" in text
    # The package's simulator defaults, not Drake's.
    assert "| `max_step_size` | float | `0.01` |" in text


def test_check_mode_reports_a_stale_file(tmp_path):
    stale = tmp_path / "scenarios.md"
    stale.write_text("old\n", encoding="utf-8")
    assert scenario_doc.main(["--check", str(stale)]) == 1
    assert stale.read_text(encoding="utf-8") == "old\n"
    assert scenario_doc.main([str(stale)]) == 0
    assert scenario_doc.main(["--check", str(stale)]) == 0


def test_committed_results_md_holds_the_signal_registry_table():
    from drake_admittance.diagram.signals import SIGNALS

    committed = (DOCS / "results.md").read_text(encoding="utf-8")
    assert committed == scenario_doc.with_signals_table(committed), (
        "docs/results.md's signal table is stale: run "
        "python -m drake_admittance.config.doc")
    for signal in SIGNALS:
        assert f"| `{signal.name}` |" in committed
