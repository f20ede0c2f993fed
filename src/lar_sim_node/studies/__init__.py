"""Thesis studies and reproductions (chapter 6, replay of flight records)."""
