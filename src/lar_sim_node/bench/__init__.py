"""Benchmarks behind ``lar bench``: core, graph, design, record (figures printed,
not timed tests)."""
