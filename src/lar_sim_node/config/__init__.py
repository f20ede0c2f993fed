"""Scenario configuration: YAML parts and scenarios, the key schema (units, ranges, closest-key
suggestions) and ``--set`` overrides, resolved into the ``model.scenario`` records."""
