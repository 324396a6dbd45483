"""Acceptance 5: the worst case the sensitivity test reports equals a brute-force loop over
:func:`roadtrain.pbs.assess` for the same variants (and the variants vary what they say)."""

from __future__ import annotations

import pytest

from roadtrain.pbs.sensitivity import sensitivity, variants

from .brute_force import brute_force_results
from .vehicles import single_axle_semi

STANDARDS = ("yaw-damping", "low-speed-swept-path")


@pytest.fixture(scope="module")
def setup():  # type: ignore[no-untyped-def]
    c = single_axle_semi()
    chosen = variants(c, steps=(-0.1, 0.1), coupling_shift=(-0.2,), speed_steps=(1.0,))
    return c, chosen, sensitivity(c, "ntc", standards=STANDARDS, variant_list=chosen)


def test_variants_vary_what_they_say(setup) -> None:  # type: ignore[no-untyped-def]
    c, chosen, _ = setup
    by_label = {v.label: v for v in chosen}
    heavy = by_label["payload +10 %"].combination
    assert heavy.units[1].mass == pytest.approx(1.1 * c.units[1].mass)
    assert heavy.units[0].mass == c.units[0].mass  # the prime mover carries no payload
    soft = by_label["cornering stiffness -10 %"].combination
    assert soft.units[0].axles[0].tyre.cornering_coefficient == pytest.approx(
        0.9 * c.units[0].axles[0].tyre.cornering_coefficient
    )
    moved = by_label["coupling 0 hitch -0.2 m"].combination
    assert moved.couplings[0].towing_x == pytest.approx(c.couplings[0].towing_x - 0.2)
    assert by_label["test speeds +1 km/h"].speed_offset == pytest.approx(1.0 / 3.6)


def test_worst_case_equals_a_brute_force_loop(setup) -> None:  # type: ignore[no-untyped-def]
    _, chosen, report = setup
    assert len(report.variants) == len(chosen)
    for row in report.standards:
        brute = brute_force_results(chosen, row.standard)
        _, label, worst = max(brute, key=lambda b: b[0])
        assert row.worst_variant == label
        assert row.worst.value == pytest.approx(worst.value, rel=1e-12)
    by_standard = {row.standard: row for row in report.standards}
    # less cornering stiffness or more payload lowers the yaw damping (independent direction)
    assert by_standard["yaw-damping"].worst_parameter in {"cornering-stiffness", "payload", "speed"}
