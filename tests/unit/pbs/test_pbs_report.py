"""The PBS certificate on the shared interactive report (issues 10 and 13): every standard's
value and clause in the results table, dimension labels equal to the parameter set's lengths,
self-contained, the override banner in every section, references that exist in the repository."""

from __future__ import annotations

import html
import re
from html.parser import HTMLParser
from pathlib import Path

import pytest

from roadtrain import pbs
from roadtrain.parameter_sets import list_combinations, load_combination
from roadtrain.viz.pbs_report import REPOSITORY_FILES, parameter_set_hash, pbs_report
from roadtrain.viz.vehicle_drawing import dimensions, unit_offsets, vehicle_drawing

ROOT = Path(__file__).parents[3]


class _Table(HTMLParser):
    """Cells of the table with a given id."""

    def __init__(self, ident: str) -> None:
        super().__init__()
        self.ident, self.inside, self.rows = ident, False, []  # type: ignore[var-annotated]
        self.cell: list[str] | None = None

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        if tag == "table" and dict(attrs).get("id") == self.ident:
            self.inside = True
        elif self.inside and tag == "tr":
            self.rows.append([])
        elif self.inside and tag in ("td", "th"):
            self.cell = []

    def handle_endtag(self, tag: str) -> None:
        if tag == "table":
            self.inside = False
        elif self.inside and tag in ("td", "th") and self.cell is not None:
            self.rows[-1].append("".join(self.cell))
            self.cell = None

    def handle_data(self, data: str) -> None:
        if self.cell is not None:
            self.cell.append(data)


def _table(page: str, ident: str) -> list[dict[str, str]]:
    parser = _Table(ident)
    parser.feed(page)
    head, *body = parser.rows
    return [dict(zip(head, row, strict=True)) for row in body]


@pytest.fixture(scope="module")
def assessed() -> tuple[pbs.AssessmentReport, str]:
    report = pbs.assess(load_combination("tractor_semitrailer_6x2"), "ntc")
    return report, pbs_report(report).html()


def test_results_table_holds_every_value_and_clause(assessed) -> None:  # type: ignore[no-untyped-def]
    report, page = assessed
    rows = _table(page, "pbs-table")
    assert len(rows) == len(report)
    for r, row in zip(report, rows, strict=True):
        assert row["characteristic"] == r.name
        expected = "-" if r.value is None else f"{r.value:.4g}"
        assert row["value"] == expected, r.standard
        clause = r.limit.source if r.limit is not None else r.citation
        assert clause and clause in row["scheme and clause"], r.standard
        assert row["status"] == r.status.value
        assert row["pass"] == {True: "pass", False: "fail", None: "-"}[r.passed]
    # pass/fail colour: the status is the class of the row's cells (CSS of the shared report)
    assert re.search(r'<td class="passed">', page) and "td.passed" in page


def test_certificate_header_and_test_conditions(assessed) -> None:  # type: ignore[no-untyped-def]
    report, page = assessed
    import roadtrain

    assert f"<code id='parameter-hash'>{parameter_set_hash(report)}</code>" in page
    assert f"<span id='version'>{roadtrain.__version__}</span>" in page
    assert re.search(r"<span id='assessed'>\d{4}-\d\d-\d\d \d\d:\d\d UTC</span>", page)
    conditions = {r["characteristic"]: r for r in _table(page, "conditions-table")}
    assert conditions["Rearward amplification"]["test speed [km/h]"] == "88"
    assert conditions["Yaw damping coefficient"]["test speed [km/h]"] == "100"
    assert "banner" not in page  # conditions not overridden


def test_self_contained(assessed) -> None:  # type: ignore[no-untyped-def]
    _, page = assessed
    assert not re.search(r"<(script|link|img|iframe)[^>]+(src|href)=[\"']?https?://", page)
    assert "Plotly" in page and len(page) > 3_000_000  # the library itself is inline


def test_values_annotated_on_the_figures(assessed) -> None:  # type: ignore[no-untyped-def]
    report, page = assessed
    for standard in ("rearward-amplification", "low-speed-swept-path", "yaw-damping"):
        r = report.result(standard)
        assert f"{r.name} = {r.value:.4g}" in page, standard


@pytest.mark.parametrize("name", list_combinations())
def test_dimension_labels_equal_the_parameter_set(name: str) -> None:
    c = load_combination(name)
    dims = {d.name: d for d in dimensions(c)}
    for i, u in enumerate(c.units):
        body = dims[f"unit {i} body length"]
        assert body.value == pytest.approx(u.body_front - u.body_rear, abs=1e-12)
        assert body.label == f"{u.body_front - u.body_rear:.2f} m"
        xs = sorted((a.position for a in u.axles), reverse=True)
        for k in range(len(xs) - 1):
            spacing = dims[f"unit {i} axle spacing {k + 1}-{k + 2}"]
            assert spacing.value == pytest.approx(xs[k] - xs[k + 1], abs=1e-12)
    for j, k in enumerate(c.couplings):
        if abs(k.towing_x) > 1e-9:
            d = dims[f"coupling {j} on unit {j} (towing) from its first axle"]
            assert d.value == pytest.approx(abs(k.towing_x))
    # the geometry of the drawing reproduces the combination's own overall length
    assert dims["overall length"].value == pytest.approx(c.total_length, abs=1e-9)
    assert unit_offsets(c)[0] == 0.0
    fig, drawn = vehicle_drawing(c)
    labels = [a.text for a in fig.layout.annotations]
    for d in drawn:
        assert d.label in labels, d.name


def test_drawing_labels_are_in_the_page(assessed) -> None:  # type: ignore[no-untyped-def]
    report, page = assessed
    for d in dimensions(report.combination):
        assert f'"text":"{d.label}"' in page, d.name


def test_override_banner_on_every_section() -> None:
    c = load_combination("tractor_semitrailer_6x2")
    report = pbs.assess(
        c, "ntc", speed=70 / 3.6, override_conditions=True, standards=["yaw-damping"]
    )
    assert report.conditions_note
    built = pbs_report(report)
    page = built.html()
    note = html.escape(report.conditions_note)
    assert page.count(f">{note}</div>") == len(built.sections) + 1  # header and every section


def test_references_resolve_in_the_repository(assessed) -> None:  # type: ignore[no-untyped-def]
    _, page = assessed
    for path in REPOSITORY_FILES:
        assert (ROOT / path).is_file(), path
        assert path in page
    cited = set(re.findall(r"\b((?:tests|docs)/[\w./-]+\.(?:md|json))", page))
    assert cited and all((ROOT / p).is_file() for p in cited), cited
