"""The batch integrator (ROS2, 10 ms) against RK4 at 1 ms on a turbulent closed-loop flight.

The full 600 s table is in docs/integrator.md; this is the same comparison at 60 s (σ
after the first 10 s), which must hold every σ within 1 %.
"""

from __future__ import annotations

from lar_sim_node.bench.integrator import compare


def test_ros2_sigma_within_one_percent_of_rk4_on_a_turbulent_flight() -> None:
    c = compare("flight_2005_05_27", 60.0)
    labels = [r[0] for r in c.rows]
    # every quantity the issue names was compared (a missing one would pass vacuously)
    for must in ("platform x [m]", "platform z [m]", "tension top 1 [N]", "leash tension [N]",
                 "aerostat x [m]", "aerostat z [m]"):
        assert must in labels
    assert c.worst_percent() < 1.0, c.markdown()
