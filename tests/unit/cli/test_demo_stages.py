"""Where ``roadtrain demo`` runs its stages (issue 11, the main job's cold start): the PBS stage
in a worker process, after it has compiled the drive's last kernel (``prepare_drive``), the
cornering in whichever process is free first, the drive here; on one core, everything here in
order (nothing prepared). The stages are replaced by stand-ins that record where (which
thread) they ran; a thread pool stands in for the worker process."""

from __future__ import annotations

import concurrent.futures
import threading
import time

import pytest

from roadtrain.campaign import demo as stages_module
from roadtrain.campaign.demo import StageResult
from roadtrain.cli import demo


def _fake_stages(monkeypatch: pytest.MonkeyPatch, seconds: dict[str, float]) -> dict[str, str]:
    ran: dict[str, str] = {}

    def run_stage(name: str, settings: object) -> StageResult:
        ran[name] = threading.current_thread().name
        time.sleep(seconds[name])
        return StageResult(name=name, value=name, seconds=seconds[name])

    def prepare_drive(settings: object) -> float:
        assert "pbs" not in ran  # before the worker's own stage
        ran["prepare"] = threading.current_thread().name
        return 0.0

    monkeypatch.setattr(stages_module, "run_stage", run_stage)
    monkeypatch.setattr(stages_module, "prepare_drive", prepare_drive)
    return ran


def _run_all(pool: concurrent.futures.Executor | None) -> dict[str, object]:
    placement = demo._Stages(settings=None, pool=pool)
    order = placement.local()
    order += [name for name in stages_module.STAGES if name not in order]
    return {name: placement.result(name).value for name in order}


@pytest.mark.parametrize(
    ("pbs_seconds", "cornering_in_worker"),
    [(0.05, True), (0.6, False)],  # the PBS ends before / after the drive
)
def test_cornering_runs_in_the_first_free_process(
    monkeypatch: pytest.MonkeyPatch, pbs_seconds: float, cornering_in_worker: bool
) -> None:
    ran = _fake_stages(monkeypatch, {"drive": 0.3, "pbs": pbs_seconds, "cornering": 0.01})
    with concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="worker") as pool:
        results = _run_all(pool)
    assert results == {name: name for name in stages_module.STAGES}
    main = threading.current_thread().name
    assert ran["drive"] == main
    assert ran["pbs"].startswith("worker")
    assert ran["prepare"].startswith("worker")
    assert ran["cornering"].startswith("worker") is cornering_in_worker
    assert (ran["cornering"] == main) is not cornering_in_worker


def test_one_core_runs_every_stage_here(monkeypatch: pytest.MonkeyPatch) -> None:
    ran = _fake_stages(monkeypatch, {"drive": 0.0, "pbs": 0.0, "cornering": 0.0})
    results = _run_all(None)
    assert list(results) == ["drive", "pbs", "cornering"]
    assert set(ran.values()) == {threading.current_thread().name}
    assert "prepare" not in ran
