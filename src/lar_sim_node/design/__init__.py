"""Gain design composed from the plant: linearise here, design in ``lar_controller.design``,
cache gain sets by geometry hash."""
