"""The autopilot's Nomoto model is the one identified from the plant (issue 7)."""

import pytest

from heading_autopilot.smc import AutopilotParams
from ship_sim.esso_osaka import ShipParams
from ship_sim.identification import identify_nomoto


def test_autopilot_default_k_and_t_are_the_identified_ones():
    fit = identify_nomoto(ShipParams())
    # Measured: K = 0.194 1/s, T = 8.92 s (10/10 zig-zag at 0.41 m/s, literal variant).
    assert fit.K == pytest.approx(0.194, rel=0.05)
    assert fit.T == pytest.approx(8.92, rel=0.05)
    ap = AutopilotParams()
    assert ap.nomoto_k == pytest.approx(fit.K, rel=0.05)
    assert ap.nomoto_t == pytest.approx(fit.T, rel=0.05)
