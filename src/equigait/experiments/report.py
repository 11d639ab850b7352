"""The experiment's outputs: all_generations.csv, figures, summary.json and a self-contained report.html.

Everything here is recomputed from the run directories, so `write_outputs` can be called at any
time (also on a partial experiment: the report says how many runs are finished).
"""

from __future__ import annotations

import base64
import html
from collections.abc import Mapping, Sequence
from dataclasses import asdict, fields
from pathlib import Path
from typing import Any

from equigait.experiments import claims as claims_mod
from equigait.experiments.collect import (
    CSV_NAME,
    WALL_COLUMNS,
    RunRecord,
    load_records,
    write_csv,
)
from equigait.experiments.figures import write_figures
from equigait.experiments.layout import load_manifest
from equigait.experiments.models import model_info
from equigait.experiments.sd_average import averaged_sd_scores
from equigait.experiments.tables import COST, QUALITY, labels, table
from equigait.fitness.walk_checks import LIMITS
from equigait.io import atomic_write_text, jsonable, write_json
from equigait.optimise.config import (
    LEGACY_SELECTION_CANDIDATES,
    SELECTION_CANDIDATES,
    SELECTION_KICK_CYCLE,
    SELECTION_START_RAMPS,
    OptimiseConfig,
    other_starts,
)
from equigait.optimise.selection import FINE_CHECKED
from equigait.physics.sim_config import SimConfig

SUMMARY = "summary.json"
REPORT = "report.html"


def write_outputs(out: Path) -> dict[str, Any]:
    config, specs = load_manifest(out)
    records = load_records(out, specs)
    write_csv(out / CSV_NAME, records)
    rows = [r for rec in records for r in rec.rows]
    averaged = averaged_sd_scores(out, records)
    figures = write_figures(rows, averaged, out) if records else []
    summary = {
        "config": config,
        "runs_total": len(specs),
        "runs_finished": len(records),
        "models": {m: asdict(model_info(m)) for m in config["models"]},
        "claims": claims_mod.evaluate_claims(records),
        "quality": table(records, QUALITY),
        "cost": table(records, COST),
        "cost_by_approach": table(records, COST, by_model=False),
        "averaged_sd": averaged,
        "csv": CSV_NAME,
        "csv_wall_time_columns": list(WALL_COLUMNS),
        "figures": [p.name for p in figures],
        "runs": [
            {
                "run_id": r.spec.run_id,
                "seed": r.spec.seed,
                "model": r.spec.model,
                "approach": r.spec.approach,
                "best_fitness": r.result["best_fitness"],
                "gait_fitness": r.result["gait_fitness"],
            }
            for r in records
        ],
    }
    summary = jsonable(summary)
    write_json(out / SUMMARY, summary)
    atomic_write_text(out / REPORT, render_html(summary, records, figures))
    return summary


# ---------------------------------------------------------------------- HTML
CSS = """
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;max-width:1150px;margin:2em auto;padding:0 1em;color:#222}
h1{font-size:1.6em}h2{margin-top:1.8em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;margin:.6em 0;font-size:.9em}th,td{border:1px solid #ccc;padding:.3em .6em;vertical-align:top}
th{background:#f3f3f3}td.num{text-align:right;font-variant-numeric:tabular-nums}
.held{background:#d9f2d9}.not{background:#f8d7d7}.untestable{background:#eee}
img{max-width:100%;border:1px solid #ddd}figure{margin:1em 0}figcaption{font-size:.9em;color:#555}
code{background:#f5f5f5;padding:0 .2em}.note{color:#555;font-size:.9em}
"""


def _e(text: object) -> str:
    return html.escape(str(text))


def _num(v: Any, digits: int = 4) -> str:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, int):
        return str(v)
    return f"{float(v):.{digits}g}"


def _ms(stat: Mapping[str, Any]) -> str:
    if stat.get("mean") is None:
        return "–"
    return _num(stat["mean"]) + ("" if stat.get("sd") is None else f" ± {_num(stat['sd'], 3)}")


def _test_line(name: str, t: Mapping[str, Any]) -> str:
    if t.get("p") is None:
        return f"{name}: no data"
    return (
        f"{name}: median {_num(t['x']['median'])} vs {_num(t['y']['median'])} (n = {t['n_x']} / {t['n_y']}), "
        f"U = {_num(t['U'])}, p = {_num(t['p'], 3)} ({t['alternative']}), A = {_num(t['A'], 3)}, "
        f"r = {_num(t['rank_biserial'], 3)}"
        + ("" if t["testable"] else " — not testable at this n")
        + (
            f"; non-finite runs counted as worst: {t['nonfinite_x']} / {t['nonfinite_y']}"
            if t.get("nonfinite_x") or t.get("nonfinite_y")
            else ""
        )
    )


def claim_numbers(claim: Mapping[str, Any]) -> list[str]:
    st = claim["statistics"]
    if claim["id"].startswith("3_"):
        return [
            f"{k}: evaluations {_num(v['evaluation_ratio'], 3)}x, wall time {_num(v['wall_time_ratio'], 3)}x "
            f"(n = {v['n_sequential']} / {v['n_parallel']})"
            for k, v in st.items()
        ]
    if claim["id"].startswith("4_"):
        lines = [
            _test_line(f"sequential vs parallel_equal_time, {k}", t)
            for k, t in st["against_sequential"].items()
        ]
        lines += [
            _test_line(f"parallel_equal_time vs parallel, {k}", t)
            for k, t in st["improvement_over_parallel"].items()
        ]
        lines += [
            f"evaluations parallel_equal_time / sequential, {k}: {_num(v, 3)}"
            for k, v in st["evaluation_ratio_to_sequential"].items()
        ]
        return lines
    return [_test_line(k, t) for k, t in st.items()]


def _verdict(held: bool | None) -> tuple[str, str]:
    return {True: ("held", "held"), False: ("not held", "not"), None: ("not testable", "untestable")}[held]


def _table_html(rows: Sequence[Mapping[str, Any]], cols: Mapping[str, str]) -> str:
    head = (
        "<tr><th>model</th><th>approach</th><th>runs</th>"
        + "".join(f"<th>{_e(v)}</th>" for v in cols.values())
        + "</tr>"
    )
    body = "".join(
        f"<tr><td>{_e(r['model'])}</td><td>{_e(r['approach'])}</td><td class=num>{r['runs']}</td>"
        + "".join(f"<td class=num>{_ms(r[k])}</td>" for k in cols)
        + "</tr>"
        for r in rows
    )
    return f"<table>{head}{body}</table>"


CAPTIONS = {
    "fig3_sd_runs.png": "Fig. 3: best (solid) and average (dashed) s-d fitness of every sequential run's s-d search, per model.",
    "fig4_sd_mean.png": "Fig. 4: mean ± sd over runs of the s-d search's best and average fitness; dotted: the "
    "score of the s-d constants averaged over the runs.",
    "fig5_gait.png": "Fig. 5: sequential (gait phase, gait fitness) vs parallel (combined search: gait + s-d fitness) "
    "best and average fitness per generation, averaged over runs.",
    "fig6_series.png": "Every series' best gait-scored fitness (gait or combined phases) against the evaluations the run "
    "has made, averaged over runs: hybrid, CMA-ES and parallel given sequential's budget.",
}


def _img(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return (
        f'<figure><img alt="{_e(path.name)}" src="data:image/png;base64,{data}">'
        f"<figcaption>{_e(CAPTIONS.get(path.name, path.name))}</figcaption></figure>"
    )


def accounting(
    candidates: int = SELECTION_CANDIDATES,
    walk_checks: bool = True,
    start_ramps: tuple[float, ...] = SELECTION_START_RAMPS,
    start_same_walk: bool = True,
    score_frictions: tuple[float, ...] = (),
    score_start_ramps: tuple[float, ...] = (),
) -> str:
    """The method paragraph, from the selection's own settings: every experiment run uses
    `OptimiseConfig`'s defaults for them (`design.RunSpec.optimise_config`) but the number of
    candidates, whether the walk checks count and the other starts, the experiment's own, so the
    text says what the runs did and changes when the selection does. `score_frictions`,
    `score_start_ramps`: what every search scored besides (ExperimentConfig's); a scored start is
    one of the selection's other starts too."""
    f: dict[str, Any] = {x.name: x.default for x in fields(OptimiseConfig)}
    steps = " and ".join(f"{dt * 1000:g} ms" for dt in f["selection_timesteps"])
    finer = " and ".join(f"{dt * 1000:g} ms" for dt in f["selection_timesteps"] if dt < f["timestep"])
    nominal = SimConfig()
    scored = []
    if score_frictions:
        mus = ", ".join(f"{mu:g}" for mu in score_frictions)
        scored.append(f"on floors of friction {mus} (the nominal floor: {nominal.friction:g})")
    if score_start_ramps:
        ramps = ", ".join(f"{r:g}" for r in score_start_ramps)
        scored.append(
            f"from standing with its targets ramped in over {ramps} cycles (the nominal start: {nominal.ramp_cycles:g})"
        )
    start_ramps = tuple(other_starts(start_ramps, score_start_ramps))
    return (
        "Method: GE and CMA-ES search on equal terms. Both evaluate the grammar's centre (the transferred "
        "base gait, the swept s-d values) in their first generation, both report the best they ever "
        "evaluated, and the final answer of both is chosen by the same selection: the "
        f"{candidates} best distinct phenotypes of the last search's archive (from every "
        "generation) are re-simulated over the validation cycles, nominally and under harder conditions "
        f"(floor friction {f['selection_friction']:g}, lateral kicks of ±{f['selection_kick_mps']:g} m/s "
        f"and pushes of ±{f['selection_push_n']:g} N at cycle {SELECTION_KICK_CYCLE:g}"
        + (
            f"; started from standing over {' and over '.join(f'{r:g}' for r in start_ramps)} cycles instead "
            f"of {SimConfig().ramp_cycles:g}"
            if start_ramps
            else ""
        )
        + "); a candidate passes "
        "a condition when it walks it without falling or diverging"
        + (
            f", and a start when it walks the same walk from it (same footfall order, speed within "
            f"{LIMITS['start_speed_rel']:.0%}; the starts rank after every other condition)"
            if start_ramps and start_same_walk
            else ""
        )
        + f". The {FINE_CHECKED} leaders are then re-run at "
        f"those of the timesteps {steps} that are finer than the run's own ({finer} at the "
        f"{f['timestep'] * 1000:g} ms default) and pass each one where they walk the same walk (same footfall order, "
        f"speed within {LIMITS['dt_speed_rel']:.0%}, duty factors within {LIMITS['dt_duty']:g}). "
        + (
            "Each walk check the nominal validation run passes (duty band, Froude speed, touchdowns, "
            "planted stance, slip, drift, crab, fore load, cost of transport) counts as one condition more. "
            if walk_checks
            else ""
        )
        + "Of the candidates that walk the nominal run, the "
        "one passing the most conditions is kept, ties going to the best validation fitness; the "
        "search's best if none walks. Evaluation counts in the figures and claims are the searches' "
        "fitness calls (start point included); each run's result.json counts every simulation, by kind "
        "in evaluations_by_kind: the s-d range sweep, the searches, the selection's validation runs "
        "(every candidate's nominal and harder runs and the leaders' finer-timestep runs) and the "
        "report's runs."
        + (
            f" Every search scored each candidate {' and '.join(scored)}, every floor from every start, its "
            "worst run counting; the final selection checks each of those conditions too."
            if scored
            else ""
        )
    )


def _method(cfg: Mapping[str, Any]) -> str:
    """`accounting` for a manifest's config (settings it leaves out read as before they existed)."""

    def floats(key: str) -> tuple[float, ...]:
        return tuple(float(x) for x in cfg.get(key, ()))

    return accounting(
        int(cfg.get("selection_candidates", LEGACY_SELECTION_CANDIDATES)),
        bool(cfg.get("selection_walk_checks", False)),
        floats("selection_start_ramps"),
        bool(cfg.get("selection_start_same_walk", False)),
        floats("score_frictions"),
        floats("score_start_ramps"),
    )


def _simulations(records: Sequence[RunRecord]) -> int:
    return int(sum(int(r.result.get("evaluations", 0)) for r in records))


def render_html(summary: Mapping[str, Any], records: Sequence[RunRecord], figures: Sequence[Path]) -> str:
    cfg = summary["config"]
    parts = [
        "<!DOCTYPE html><html lang=en><head><meta charset=utf-8>",
        "<title>equigait: paper experiments</title>",
        f"<style>{CSS}</style></head><body>",
        "<h1>Gait optimisation for distinct horse models: the paper's experiments</h1>",
        f"<p>{summary['runs_finished']} of {summary['runs_total']} runs finished. Design: {cfg['runs']} runs per "
        f"(model, approach), {cfg['generations']} generations × population {cfg['population']} (Table 1 otherwise), "
        f"{_num(cfg['cycles'])} gait cycles per evaluation, base seed {cfg['base_seed']}. Every run's seed is in "
        "<code>manifest.json</code>; per-generation data in <code>all_generations.csv</code>; these numbers in "
        "<code>summary.json</code>.</p>",
        f"<p>{_e(_method(cfg))} Simulations of the finished runs, every kind: {_num(_simulations(records))}.</p>",
        "<h2>Models</h2><table><tr><th>model</th><th>age (d)</th><th>mass (kg)</th><th>mass / adult</th>"
        "<th>hip height (m)</th><th>hip height / adult</th></tr>",
    ]
    for m in summary["models"].values():
        parts.append(
            f"<tr><td>{_e(m['name'])}</td><td class=num>{_num(m['age_days'])}</td><td class=num>{_num(m['mass_kg'])}</td>"
            f"<td class=num>{_num(m['mass_fraction'], 3)}</td><td class=num>{_num(m['hip_height_m'], 3)}</td>"
            f"<td class=num>{_num(m['hip_height_fraction'], 3)}</td></tr>"
        )
    parts.append(
        "</table><p class=note>Ages chosen for the paper's Fig. 1 (model I older, model II younger); "
        "fractions of the adult base model from the shipped growth curves.</p>"
    )
    parts.append(
        "<h2>The paper's claims</h2><table><tr><th>claim</th><th>verdict</th><th>numbers</th><th>rule</th></tr>"
    )
    for c in summary["claims"]:
        word, cls = _verdict(c["held"])
        nums = "<br>".join(_e(x) for x in claim_numbers(c))
        note = f"<br><span class=note>{_e(c['note'])}</span>" if c["note"] else ""
        kind = f" <span class=note>({_e(c['kind'])})</span>" if c.get("kind", "finding") != "finding" else ""
        parts.append(
            f"<tr><td>{_e(c['claim'])}{kind}</td><td class={cls}><b>{word}</b></td><td>{nums}{note}</td>"
            f"<td class=note>{_e(c['rule'])}</td></tr>"
        )
    parts.append(
        "</table><p class=note>Mann-Whitney U (scipy.stats.mannwhitneyu), alpha 0.05; A = P(first group "
        "higher), r = 2A − 1 (rank-biserial); lower fitness is better. A comparison is not testable when even "
        "complete separation of the runs could not reach p ≤ 0.05.</p>"
    )
    parts.append("<h2>Figures</h2>" + "".join(_img(p) for p in figures))
    parts.append("<h2>Results per model and approach</h2>" + _table_html(summary["quality"], labels(QUALITY)))
    parts.append(
        "<p class=note>Fitness values are the final best re-scored over the run's cycles; speed and duty "
        "factor of that best; fallen at validation: share of runs whose best fell in the longer check.</p>"
    )
    parts.append(
        "<h2>Computation</h2>"
        + _table_html(summary["cost_by_approach"], labels(COST))
        + _table_html(summary["cost"], labels(COST))
    )
    parts.append(
        "<p class=note>Search wall time sums the generations' wall time (the s-d sweep and the validation "
        "are excluded); runs ran side by side on the same cores. The series <code>cmaes</code> is the "
        "sequential approach searched by CMA-ES; <code>parallel_equal_time</code> is parallel with twice the "
        "generations.</p>"
    )
    if summary["averaged_sd"]:
        parts.append(
            "<h2>Averaged s-d constants</h2><table><tr><th>model</th><th>runs</th><th>s-d fitness</th></tr>"
        )
        for m, a in summary["averaged_sd"].items():
            parts.append(
                f"<tr><td>{_e(m)}</td><td class=num>{a['runs']}</td><td class=num>{_num(a['sd_fitness'])}</td></tr>"
            )
        parts.append("</table>")
    parts.append(
        "<h2>Runs</h2><table><tr><th>run</th><th>seed</th><th>best fitness</th><th>gait fitness</th>"
        "<th>evaluations</th></tr>"
    )
    for r in records:
        parts.append(
            f"<tr><td>{_e(r.spec.run_id)}</td><td class=num>{r.spec.seed}</td>"
            f"<td class=num>{_num(r.result['best_fitness'])}</td><td class=num>{_num(r.result['gait_fitness'])}</td>"
            f"<td class=num>{r.total_evaluations}</td></tr>"
        )
    parts.append("</table></body></html>\n")
    return "\n".join(parts)
