"""A self-contained HTML report: figures embedded as data URIs, nothing loaded from the network.

It holds the configuration and provenance, the summary table with intervals, the paired
comparisons, the figures, a gallery of failures and a per-episode table that sorts on a click.
"""

from __future__ import annotations

import base64
import hashlib
import html
import io
import json
from collections.abc import Mapping, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from navbench.io import read_json_object, run_files
from navbench.model_cards import card_of, model_file, training_privileges
from navbench.plots.wins import wins_figure
from navbench.provenance import machine
from navbench.report.pairs import HEADER as PAIRS_HEADER
from navbench.report.pairs import Margins, pair_rows, pairwise
from navbench.report.summary import COLUMNS, summary_rows
from navbench.report.wins import HEADER as WINS_HEADER
from navbench.report.wins import (
    LEADING_HEADER,
    decision_statement,
    leading_rows,
    sentences,
    where_each_wins,
    wins_rows,
)
from navbench.scenarios.seeds import flagged_families
from navbench.tuning_cards import card_summary, tuning_card

EPISODE_TABLE_COLUMNS = (
    "algorithm",
    "difficulty",
    "scenario_id",
    "outcome",
    "path_length",
    "optimal_length",
    "optimality_ratio",
    "steps",
    "optimal_steps",
    "steps_ratio",
    "reward",
    "planning_time_s",
    "min_clearance",
)

WINS_METHOD = (
    "Every pair of methods of a condition is compared on the same scenarios (scenario and "
    "seed; a learned recipe's scenario is the mean over its training seeds): success by "
    "McNemar's exact test with Newcombe's interval of the difference (a recipe's fractional "
    "successes: the sign-flip test of the mean difference), mean SPL by the sign-flip "
    "permutation test of the mean difference with its t interval, each direction from the "
    "mean. A method beats another when its success is significantly higher, or, when the two "
    "are equivalent in success by TOST, when its mean SPL is significantly higher; without "
    "equivalence in success an SPL difference decides nothing. The best set is every method "
    "no other beats, read off the whole family (no best is chosen first and then tested "
    "against). Equivalence is claimed only by TOST against the margins stated below; any other "
    "pair is not significantly different, with its n and the smallest success difference it "
    "could detect. Efficiency, path and steps are compared on the episodes both solved, "
    "apart from the verdicts."
)
PAIRS_METHOD = (
    "Every pair of methods in a condition, A minus B, on the scenarios both ran. Behind the "
    "verdicts: success with Newcombe's interval, McNemar's exact test and TOST against the "
    "success margin; the smallest success difference the scenarios could detect (the fewest "
    "discordant scenarios, all one way, that pass Holm's strictest step, over n); mean SPL "
    "with its t interval, the sign-flip permutation test and TOST against the SPL margin. "
    "These tests are one Holm family, their intervals simultaneous at its level. Descriptive, "
    "on the episodes both solved and in a Holm family of their own: efficiency as the "
    "geometric mean ratio A / B of path lengths (times on the unicycle) with the sign-flip "
    "test of the log ratios, and path length, steps, clearance and turning by Hodges-Lehmann "
    "and Wilcoxon's test with Pratt's treatment of zero differences."
)

STYLE = """
body { font: 14px/1.45 system-ui, sans-serif; margin: 2rem auto; max-width: 1200px;
       color: #1d2230; padding: 0 1rem; }
h1 { font-size: 1.6rem; } h2 { margin-top: 2.2rem; border-bottom: 1px solid #ccd; }
table { border-collapse: collapse; margin: .6rem 0; font-size: 13px; }
th, td { border: 1px solid #d4d7e0; padding: 3px 7px; text-align: right; }
th { background: #eef0f5; } td:first-child, th:first-child { text-align: left; }
table.sortable th { cursor: pointer; user-select: none; }
table.sortable th.asc::after { content: " \\25B2"; } table.sortable th.desc::after {
  content: " \\25BC"; }
img { max-width: 100%; border: 1px solid #dde; margin: .4rem 0; }
.gallery { display: grid; grid-template-columns: repeat(auto-fill, minmax(340px, 1fr));
           gap: .8rem; }
.gallery figure { margin: 0; } figcaption { font-size: 12px; color: #555; }
code, pre { background: #f4f5f8; padding: 1px 4px; } pre { padding: .6rem; overflow: auto; }
.scroll { max-height: 520px; overflow: auto; }
.wide { max-width: 100%; overflow-x: auto; }
.lead td, .lead th { text-align: left; }
.first li { margin: .25rem 0; }
"""

SCRIPT = """
document.querySelectorAll('table.sortable').forEach(function (table) {
  table.querySelectorAll('th').forEach(function (th, column) {
    th.addEventListener('click', function () {
      var ascending = !th.classList.contains('asc');
      table.querySelectorAll('th').forEach(function (h) { h.classList.remove('asc', 'desc'); });
      th.classList.add(ascending ? 'asc' : 'desc');
      var body = table.tBodies[0];
      var rows = Array.prototype.slice.call(body.rows);
      rows.sort(function (a, b) {
        var x = a.cells[column].dataset.value, y = b.cells[column].dataset.value;
        var nx = parseFloat(x), ny = parseFloat(y);
        var order = (isNaN(nx) || isNaN(ny)) ? x.localeCompare(y) : nx - ny;
        if (x === '' && y !== '') { order = 1; } else if (y === '' && x !== '') { order = -1; }
        return ascending ? order : -order;
      });
      rows.forEach(function (row) { body.appendChild(row); });
    });
  });
});
"""


#: The resolution of the figures the report embeds: the wins figure's width is chosen for it
#: (:data:`navbench.plots.wins.WIDTH_IN`).
REPORT_DPI = 110


def figure_png(fig: Any, dpi: int = REPORT_DPI) -> bytes:
    """A matplotlib figure drawn as PNG."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()


def png_data_uri(png: bytes) -> str:
    """A PNG as a picture embedded in the page."""
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


def figure_data_uri(fig: Any) -> str:
    """A matplotlib figure as an embedded PNG."""
    return png_data_uri(figure_png(fig))


def _table(
    header: Sequence[str],
    body: Sequence[Sequence[str]],
    sortable: bool = False,
    raw: Sequence[Sequence[Any]] | None = None,
    css: str = "",
) -> str:
    classes = " ".join(c for c in ("sortable" if sortable else "", css) if c)
    cls = f' class="{classes}"' if classes else ""
    out = [f'<div class="wide"><table{cls}><thead><tr>']
    out += [f"<th>{html.escape(h)}</th>" for h in header]
    out.append("</tr></thead><tbody>")
    for i, row in enumerate(body):
        values = raw[i] if raw is not None else row
        cells = "".join(
            f'<td data-value="{html.escape("" if v is None else str(v))}">{html.escape(c)}</td>'
            for c, v in zip(row, values)
        )
        out.append(f"<tr>{cells}</tr>")
    out.append("</tbody></table></div>")
    return "".join(out)


def _number(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def build_report(
    rows: Sequence[Mapping[str, Any]],
    figures: Mapping[str, str],
    gallery: Sequence[tuple[str, str]],
    provenance: Mapping[str, Any],
    title: str = "navbench report",
    robustness: Mapping[str, str] | None = None,
    margins: Margins | None = None,
) -> str:
    """The report page. ``figures`` maps captions to data URIs; ``gallery`` holds
    ``(caption, data URI)`` of failed episodes."""
    margins = margins or Margins()
    provenance = {**provenance, "tuning_cards": tuning_cards(rows)}
    pairs = pairwise(rows, margins)
    standings = where_each_wins(rows, margins, pairs)
    parts = [
        '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">',
        f"<title>{html.escape(title)}</title><style>{STYLE}</style></head><body>",
        f"<h1>{html.escape(title)}</h1>",
        *_family_warning(rows),
        "<h2>Who wins where</h2>",
        f"<p>{html.escape(decision_statement(pairs))}</p>",
        _table(LEADING_HEADER, leading_rows(standings), css="lead"),
        '<div class="first"><ul>',
        "".join(f"<li>{html.escape(t)}</li>" for t in sentences(standings).values()),
        "</ul></div>",
        f'<img src="{figure_data_uri(wins_figure(standings))}" alt="success per condition and '
        'method, the best set filled">',
        f"<p>Equivalence margins (TOST): success {margins.success:g}, SPL {margins.spl:g}. "
        "Timeouts: success at twice the step cap is in the summary. Means and medians are over "
        "<em>successful</em> episodes, with percentile bootstrap 95 % intervals; success rates "
        "carry Wilson 95 % intervals (each method's own, uncorrected). n/a marks what does not "
        "apply.</p>",
        f"<p>{html.escape(WINS_METHOD)}</p>",
        _table(WINS_HEADER, wins_rows(standings)),
        "<h2>Summary</h2>",
        _table(COLUMNS, summary_rows(rows)),
        "<h2>Paired comparisons</h2>",
        f"<p>{html.escape(PAIRS_METHOD)}</p>",
        *_crowd_note(rows),
        _table(PAIRS_HEADER, pair_rows(pairs)),
        "<h2>Figures</h2>",
    ]
    for caption, uri in figures.items():
        parts.append(
            f'<figure><img src="{uri}" alt="{html.escape(caption)}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>"
        )
    if robustness:
        parts.append(
            "<h2>Robustness</h2><p>Success (Wilson 95 % CI) and SPL (bootstrap 95 % CI) "
            "against the level of each swept condition, one line per method.</p>"
        )
        for caption, uri in robustness.items():
            parts.append(
                f'<figure><img src="{uri}" alt="{html.escape(caption)}">'
                f"<figcaption>{html.escape(caption)}</figcaption></figure>"
            )
    parts.append("<h2>Failures</h2>")
    if gallery:
        parts.append('<div class="gallery">')
        for caption, uri in gallery:
            parts.append(
                f'<figure><img src="{uri}" alt="{html.escape(caption)}">'
                f"<figcaption>{html.escape(caption)}</figcaption></figure>"
            )
        parts.append("</div>")
    else:
        parts.append("<p>No method failed on any scenario.</p>")
    parts.append('<h2>Episodes</h2><p>Click a column header to sort.</p><div class="scroll">')
    raw = [[r.get(c) for c in EPISODE_TABLE_COLUMNS] for r in rows]
    body = [[_number(v) for v in row] for row in raw]
    parts.append(_table(EPISODE_TABLE_COLUMNS, body, sortable=True, raw=raw))
    parts.append("</div><h2>Configuration and provenance</h2>")
    parts.append(f"<pre>{html.escape(json.dumps(provenance, indent=2, default=str))}</pre>")
    parts.append(f"<script>{SCRIPT}</script></body></html>")
    return "\n".join(parts)


def tuning_cards(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The tuning card of every classical method the rows ran, as the provenance shows it
    (learned methods' model cards are under ``policy_training``)."""
    out: dict[str, Any] = {}
    for method in dict.fromkeys(str(r.get("method") or r["algorithm"]) for r in rows):
        card = tuning_card(method)
        if card is not None:
            out[method] = card_summary(card)
    return out


def _crowd_note(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """Where pedestrians saw the robot (the rows carry their delay), what a pair pairs."""
    # Pedestrians who do not see the robot are never delayed by it (exactly 0).
    if not any(_given(r.get("pedestrian_delay_s")) and r["pedestrian_delay_s"] != 0 for r in rows):
        return []
    return [
        "<p>Among pedestrians who see the robot, a pair pairs scenarios, not motions: the "
        "pedestrians react to each method's own robot, so two methods meet the same starts, "
        "goals and crowd model but not the same motions (with pedestrians_see_robot=false they "
        "meet the same ones).</p>"
    ]


def _given(value: Any) -> bool:
    """Whether a row's cell holds a number (not empty, None or NaN)."""
    return isinstance(value, int | float) and value == value


def _family_warning(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """A warning above everything when rows come from development or training maps."""
    flagged = flagged_families(rows)
    if not flagged:
        return []
    return [
        '<p style="background:#fff3cd;border:1px solid #d39e00;padding:.5rem"><strong>Not '
        f"test results:</strong> of {len(rows)} rows, {html.escape(' and '.join(flagged))} "
        "(seed families: navbench.scenarios.seeds). Tune on development maps; report test "
        "maps, once.</p>"
    ]


def provenance(episodes_path: Path) -> dict[str, Any]:
    """Where the rows came from: the file's hash, the run configurations beside it, versions."""
    runs = {
        path.name: "unreadable" if data is None else data
        for path, data in run_files(episodes_path.parent).items()
    }
    return {
        "episodes_file": str(episodes_path),
        "episodes_sha256": hashlib.sha256(episodes_path.read_bytes()).hexdigest(),
        "generated": datetime.now(UTC).isoformat(timespec="seconds"),
        # Planning and decision times are wall-clock: what ran them is part of the result.
        # This is the machine that writes the report; manifest.json records the one that
        # ran the benchmark.
        "report_machine": machine(),
        "benchmark_machine": _benchmark_machine(episodes_path.parent / "manifest.json"),
        "note": "each run's env is the evaluation environment; a learned policy's training "
        "configuration is under policy_training, from its model card",
        "policy_training": policy_training(runs),
        "runs": runs,
    }


def _benchmark_machine(path: Path) -> dict[str, Any] | None:
    """The machine fields of the benchmark's manifest beside the episodes, if there is one."""
    data = read_json_object(path)
    if data is None:
        return None
    return {k: data.get(k) for k in machine() if k in data}


def policy_training(runs: Mapping[str, Any]) -> dict[str, Any]:
    """The training recipe of every model the runs evaluated, from its card: the command, the
    training configuration and what training had that testing does not."""
    out: dict[str, Any] = {}
    for run in runs.values():
        if not isinstance(run, Mapping):
            continue
        for options in (run.get("algorithms") or {}).values():
            model = options.get("model") if isinstance(options, Mapping) else None
            if not isinstance(model, str) or model in out:
                continue
            card = card_of(model_file(model))
            out[model] = (
                {"card": "none beside the model"}
                if card is None
                else {
                    "trained_with": card.get("trained_with"),
                    "privileges": training_privileges(card),
                    "config": card.get("config"),
                }
            )
    return out
