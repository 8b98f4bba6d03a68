"""The assessment's markdown tables: the limits, the landings closest to them, the subset estimates."""

from __future__ import annotations

from typing import Any

import numpy as np

from mops.commands.assess.normal import Assessment
from mops.commands.assess.subset import SubsetAssessment, shown_verdict

__all__ = ["limits_table", "closest_table", "subset_table"]


def num(v: Any, fmt: str = ".4g") -> str:
    return "-" if v is None else format(v, fmt)



def limits_table(a: Assessment) -> str:
    """The table of limits (markdown): per quantity its limit, the normal-model limit that decides and
    the GPD tail limit with its interval beside; then the estimated probabilities."""
    lines = [f"# Assessment of {a.run}: {a.landings} landings, seed {a.seed}, step {a.step}, case {a.case}", "",
             f"Failed landings: {len(a.failed)}. Verdict: {'PASS' if a.passed else 'FAIL'}.", "",
             "| quantity | limit | side | probability | normal-model limit (decides) | GPD tail limit | GPD 90 % "
             "interval | P(beyond limit), normal | landings beyond | met |", "|---" * 10 + "|"]
    for r in a.rows:
        iv = r["gpd_interval"]
        lines.append(f"| {r['quantity']} ({r['description']}) | {r['limit']:g} {r['unit']} | {r['side']} | "
                     f"{r['probability']:g} | {num(r['normal'])} | {num(r['gpd'])} | "
                     f"{f'{iv[0]:.4g} .. {iv[1]:.4g}' if iv else '-'} | {num(r['p_limit'], '.3g')} | {r['beyond']} | "
                     f"{'yes' if r['met'] else 'NO'} |")
    if a.probabilities:
        lines += ["", "| probability | estimate (normal model) | log10 |", "|---|---|---|"]
        for name, p in a.probabilities.items():
            e = p["estimate"]
            lg = f"{np.log10(e):.2f}" if e is not None and e > 0 else "-"
            sign = ">" if p["side"] == "upper" else "<"
            lines.append(f"| {name}: P({p['sample']} {sign} {p['value']:g} {p['unit']}) "
                         f"| {num(e, '.3g')} | {lg} |")
    return "\n".join(lines) + "\n"



def closest_table(a: Assessment) -> str:
    """Per quantity the landings closest to its limit, by (seed, index), margin in sample sd."""
    lines = [f"# Landings closest to each limit ({a.run}, seed {a.seed})", ""]
    for r in a.rows:
        lines += [f"## {r['quantity']} (limit {r['limit']:g} {r['unit']}, {r['side']})", "",
                  "| seed | index | value | margin [sd] | re-simulated alike |", "|---|---|---|---|---|"]
        for p in a.closest[r["quantity"]]:
            same = p.get("reproduced")
            lines.append(f"| {p['seed']} | {p['index']} | {p['value']:.5g} | {num(p['margin_sd'], '.3f')} | "
                         f"{'-' if same is None else 'yes' if same else 'NO'} |")
        lines.append("")
    return "\n".join(lines)



def subset_table(a: SubsetAssessment) -> str:
    """The subset assessment's table (markdown): per quantity P(beyond the limit), CoV, the one-sided 95 %
    bounds (the upper one decides a pass), the landings, the normal-model and GPD limits beside and the
    verdict (met, not met, undecided: :func:`mops.commands.assess.subset.verdict`); below it the landings an
    estimate at the target CoV would take for each quantity above it."""
    lines = [f"# Subset simulation of {a.run}: step {a.step}, case {a.case}, chains' seed {a.seed}, target CoV "
             f"{a.target_cov:g}, {a.landings_total} landings"
             + (f" (a level 0 of {a.first_landings} shared)" if a.first_landings else "")
             + f", failed landings counted {a.failed_landings} the limits",
             "",
             f"Verdict: {'PASS' if a.passed else 'FAIL'} (each quantity's one-sided 95 % bound below its probability; "
             "'not met' when its 95 % lower bound is above it, 'undecided' between the bounds).",
             "", "| quantity | limit | probability | P(beyond) | CoV | sd of log10 P (decades) | 95 % lower bound "
             "| 95 % bound (decides) | landings | N per level "
             "| failed landings flown (diverged, in the air at the end) | normal-model limit | GPD limit | verdict |",
             "|---" * 14 + "|"]
    for r in a.rows:
        p = f"below {r['p95']:.3g} at 95 %" if r["bounded"] else f"{r['p']:.3g}"
        sign = ">" if r["side"] == "upper" else "<"
        kinds = r["failed_kinds"]
        lines.append(f"| {r['quantity']} | {sign} {r['limit']:g} {r['unit']} | {r['probability']:g} | {p} | "
                     f"{num(r['cov'], '.2f')} | {num(r['sd_log10'], '.2f')} | {num(r['p05'], '.3g')} | "
                     f"{r['p95']:.3g} | "
                     f"{r['landings']} | {r['n_per_level']} | "
                     f"{kinds['diverged']}, {kinds['unfinished']} | {num(r['normal'])} | {num(r['gpd'])} | "
                     f"{shown_verdict(r['verdict'])} |")
    wanted = [(r["quantity"], r["landings_for_target"], r["for_target_capped"]) for r in a.rows
              if r.get("landings_for_target") is not None]
    if wanted:
        lines += ["", f"An estimate at the target CoV {a.target_cov:g} would take (planned from each estimate's own "
                  "CoV^2 N / levels, as its second estimate is): "
                  + "; ".join(f"{name} {'at least ' if capped else ''}{n} landings" for name, n, capped in wanted)
                  + f"; together {'at least ' if any(c for _, _, c in wanted) else ''}{sum(n for _, n, _ in wanted)}."]
    lines += ["", "## Lowest-margin landings (vectors in assess/subset/, replayed)", ""]
    for r in a.rows:
        lines += [f"### {r['quantity']}", "", f"| level, step, chain | {r['sample']} | failed | replayed alike |",
                  "|---|---|---|---|"]
        for low in r["lowest"]:
            lines.append(f"| {', '.join(map(str, low['address']))} | {low['values'][r['sample']]:.5g} | "
                         f"{'yes' if low['failed'] else 'no'} | {'yes' if low.get('reproduced') else 'NO'} |")
        lines.append("")
    return "\n".join(lines)
