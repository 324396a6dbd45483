"""PBS sensitivity testing through the campaign layer (issue 10 acceptance 5, issue 13): the
batched ``pbs-sensitivity`` runs give the worst cases of a brute-force loop over
:func:`roadtrain.pbs.assess`, resume without re-running, and record a failing variant."""

from __future__ import annotations

import pytest

from roadtrain.campaign.runner import Executor
from roadtrain.campaign.runs import execute, execute_batch
from roadtrain.campaign.sensitivity import run_sensitivity, variant_code
from roadtrain.pbs.sensitivity import variants

from .brute_force import brute_force_results
from .vehicles import single_axle_semi

STANDARDS = ("yaw-damping", "low-speed-swept-path")
STEPS = {"steps": (0.1,), "coupling_shift": (-0.2, 50.0), "speed_steps": (1.0,)}


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):  # type: ignore[no-untyped-def]
    folder = tmp_path_factory.mktemp("sensitivity")
    c = single_axle_semi()
    report, errors = run_sensitivity(
        c, "ntc", standards=STANDARDS, out=folder, executor=Executor.SERIAL, batch_size=3, **STEPS
    )
    return c, folder, report, errors


def test_worst_case_equals_a_brute_force_loop(campaign) -> None:  # type: ignore[no-untyped-def]
    c, _, report, _ = campaign
    chosen = variants(c, **STEPS)  # the 50 m hitch shift is no valid combination: left out
    assert [v.label for v in report.variants] == [v.label for v in chosen]
    for row in report.standards:
        brute = brute_force_results(chosen, row.standard)
        _, label, worst = max(brute, key=lambda b: b[0])
        assert row.worst_variant == label
        assert row.worst.value == pytest.approx(worst.value, rel=1e-9)
        assert row.worst.level == worst.level
        assert row.worst.status is worst.status
        assert row.nominal.value == pytest.approx(brute[0][2].value, rel=1e-9)


def test_a_failing_variant_is_recorded_not_fatal(campaign) -> None:  # type: ignore[no-untyped-def]
    _, _, report, errors = campaign
    assert list(errors) == [variant_code("coupling-position", 50.0, 0)]
    assert "RoadtrainValidationError" in next(iter(errors.values()))
    assert len(report.variants) == 6


def test_a_second_run_resumes_everything(campaign) -> None:  # type: ignore[no-untyped-def]
    c, folder, report, _ = campaign
    seen = []
    again, _ = run_sensitivity(
        c,
        "ntc",
        standards=STANDARDS,
        out=folder,
        executor=Executor.SERIAL,
        progress=seen.append,
        **STEPS,
    )
    assert seen == []  # nothing ran again
    assert again.to_dict() == report.to_dict()


def test_execute_batch_equals_single_runs() -> None:
    params = {
        "combination": "tractor_semitrailer_6x2",
        "standards": "tail-swing",
        "variant": "payload:0.1",
    }
    bad = {**params, "variant": "payload:lots"}
    batch = execute_batch("pbs-sensitivity", [(0, "a", params), (1, "b", bad)])
    single = execute("pbs-sensitivity", 0, "a", params)
    assert batch[0]["status"] == single["status"] == "ok"
    assert batch[0]["tail-swing:value"] == pytest.approx(single["tail-swing:value"], rel=1e-12)
    assert batch[0]["variant"] == "payload +10 %"
    assert batch[1]["status"] == "error" and "step must be a number" in batch[1]["error"]


@pytest.mark.slow
def test_local_pool_gives_the_serial_result(campaign, tmp_path) -> None:  # type: ignore[no-untyped-def]
    """Chunks of the batched kind in a process pool: the same summary as the serial run."""
    c, _, report, errors = campaign
    pooled, pooled_errors = run_sensitivity(
        c,
        "ntc",
        standards=STANDARDS,
        out=tmp_path,
        executor=Executor.LOCAL,
        workers=2,
        batch_size=2,
        **STEPS,
    )
    assert pooled.to_dict() == report.to_dict()
    assert list(pooled_errors) == list(errors)
