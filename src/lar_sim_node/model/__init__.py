"""Physics reference: one module per physical element (NumPy), the scenario records and the
environment. Imports only ``lar_sim_node.errors``/``seeds`` and ``lar_wind``."""
