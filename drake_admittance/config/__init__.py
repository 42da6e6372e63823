"""Scenarios: the ``Scenario`` configuration and its presets
(``scenario``), reading and writing scenario files with their guards
(``scenario_file``), the strict YAML schema (``yaml_schema``) and the
generator of ``docs/scenarios.md`` (``doc``)."""
