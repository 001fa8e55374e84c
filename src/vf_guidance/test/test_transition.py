"""vf_guidance.transition: a run-time change moves the heading command without a step."""

import math

import pytest

from vf_guidance.guidance import guidance, GuidanceParams, initial_guidance_state
from vf_guidance.transition import (advance, Before, begin, bumpless_guidance, NO_TRANSITION,
                                    shape)

# The ship 2 m to starboard of a path heading north, at 0.41 m/s, no crab angle.
SHIP = (0.0, 2.0, 0.41, 0.0, 0.0, 0.0, 0.0)
VF = GuidanceParams(crab_source='none')
LOS = GuidanceParams(guidance_law='los', crab_source='none')
# Hand values: vector field theta = 1 + 0.4 * 2 = 1.8, psi = -atan((2/6.5)^1.8);
# LOS psi = -atan(2/6.5).
PSI_VF = -math.atan((2.0 / 6.5) ** 1.8)
PSI_LOS = -math.atan(2.0 / 6.5)


def test_the_hand_values_are_the_laws():
    s0 = initial_guidance_state()
    assert guidance(*SHIP, s0, VF, 0.1)[0].psi_d == pytest.approx(PSI_VF, abs=1e-12)
    assert guidance(*SHIP, s0, LOS, 0.1)[0].psi_d == pytest.approx(PSI_LOS, abs=1e-12)


def test_without_a_change_the_output_is_the_laws_bit_for_bit():
    s = initial_guidance_state()
    for params in (VF, LOS, GuidanceParams(guidance_law='ilos')):
        plain = guidance(*SHIP, s, params, 0.1)
        out, state, tr = bumpless_guidance(*SHIP, s, params, 0.1, NO_TRANSITION, 10.0)
        assert (out, state) == plain and tr == NO_TRANSITION


def test_a_law_switch_starts_at_the_old_heading_and_ramps_out_linearly():
    # vector_field -> los at step 0, ramp 10 s, steps of 0.1 s, constant input:
    # psi_k = PSI_LOS + (1 - k/100) (PSI_VF - PSI_LOS); each step moves |PSI_VF - PSI_LOS|/100.
    s = initial_guidance_state()
    out, s, tr = bumpless_guidance(*SHIP, s, LOS, 0.1, NO_TRANSITION, 10.0,
                                   Before(VF, initial_guidance_state()))
    assert out.psi_d == pytest.approx(PSI_VF, abs=1e-12)
    assert tr.offset == pytest.approx(PSI_VF - PSI_LOS, abs=1e-12)
    psis = [out.psi_d]
    for k in range(1, 101):
        out, s, tr = bumpless_guidance(*SHIP, s, LOS, 0.1, tr, 10.0)
        psis.append(out.psi_d)
        assert out.psi_d == pytest.approx(PSI_LOS + (1 - k / 100) * (PSI_VF - PSI_LOS),
                                          abs=1e-9), k
    assert tr == NO_TRANSITION and psis[-1] == guidance(*SHIP, s, LOS, 0.1)[0].psi_d
    steps = [abs(b - a) for a, b in zip(psis, psis[1:])]
    assert max(steps) == pytest.approx(abs(PSI_VF - PSI_LOS) / 100, rel=1e-6)


def test_a_delta_change_is_ramped_too():
    # delta 6.5 -> 10 on LOS: from -atan(2/6.5) toward -atan(2/10).
    wide = GuidanceParams(guidance_law='los', crab_source='none', delta=10.0)
    s = initial_guidance_state()
    out, s, tr = bumpless_guidance(*SHIP, s, wide, 0.1, NO_TRANSITION, 5.0, Before(LOS, s))
    assert out.psi_d == pytest.approx(PSI_LOS, abs=1e-12)
    out, s, tr = bumpless_guidance(*SHIP, s, wide, 0.1, tr, 5.0)
    new = -math.atan(2.0 / 10.0)
    assert out.psi_d == pytest.approx(new + 0.98 * (PSI_LOS - new), abs=1e-12)


def test_a_ramp_holds_across_a_gap_and_zero_duration_is_a_step():
    tr = begin(0.3, 0.1, 10.0)
    out, _, held = bumpless_guidance(*SHIP, initial_guidance_state(), LOS, 5.0, tr, 10.0)
    assert held == tr           # 5 s > max_integration_step (1 s): the gap rule
    out, _, tr0 = bumpless_guidance(*SHIP, initial_guidance_state(), LOS, 0.1, NO_TRANSITION,
                                    0.0, Before(VF, initial_guidance_state()))
    assert tr0 == NO_TRANSITION and out.psi_d == pytest.approx(PSI_LOS, abs=1e-12)


def test_the_offset_is_wrapped_and_a_ramp_ends_exactly():
    tr = begin(math.radians(179.0), math.radians(-179.0), 1.0)
    assert tr.offset == pytest.approx(math.radians(-2.0))
    assert shape(math.radians(-179.0), tr) == pytest.approx(math.radians(179.0))
    assert advance(advance(tr, 0.5), 0.5) == NO_TRANSITION
