"""What ``mops regress`` prints and writes of an :class:`~mops.commands.regress.Outcome`: the table of the checks
that did not pass, the summary line and JUnit XML (one test case per design, criterion and case)."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from mops.commands.regress import Outcome

__all__ = ["changes_table", "summary_line", "write_junit"]


def _num(v: float | None) -> str:
    return "failed" if v is None else f"{v:.6g}"


def changes_table(outcome: Outcome) -> str:
    """A plain-text table of the checks of ``outcome`` that did not pass, one line each (empty when all passed)."""
    bad = [c for c in outcome.checks if not c.passed]
    if not bad:
        return ""
    head = ("entry/design", "criterion", "case", "baseline", "now", "tolerance", "violates now")
    rows = [head] + [(f"{c.entry}/{c.design}", c.key, c.case, f"{_num(c.base)} ({_num(c.base_scaled)})",
                      f"{_num(c.now)} ({_num(c.now_scaled)})",
                      f"{c.tolerance.abs:.3g} {c.unit} + {c.tolerance.rel:.3g} rel; c^ {c.tolerance.scaled:.3g}",
                      ("yes (new)" if c.new_violation else "yes" if c.violates else "no")
                      + (f"; {c.note}" if c.note else ""))
                     for c in bad]
    widths = [max(len(r[i]) for r in rows) for i in range(len(head))]
    return "\n".join("  ".join(v.ljust(w) for v, w in zip(r, widths)).rstrip() for r in rows) + \
        "\n(values raw, scaled c^ in parentheses)\n"


def summary_line(outcome: Outcome) -> str:
    """One line of ``outcome``: how many checks, changes and new violations, ending in PASS or FAIL."""
    s = outcome.summary()
    return (f"regress {s['suite']}: {s['checked']} checked, {s['changed']} changed, "
            f"{s['new_violations']} new violations: {'PASS' if s['pass'] else 'FAIL'}")


def write_junit(outcome: Outcome, path: str | Path) -> None:
    """Write ``outcome`` to the XML file ``path`` as JUnit: a test suite per entry, a test case per (design,
    criterion, case)."""
    root = ET.Element("testsuites", name=outcome.suite.name, tests=str(len(outcome.checks)),
                      failures=str(sum(not c.passed for c in outcome.checks)))
    suites: dict[str, ET.Element] = {}
    for c in outcome.checks:
        ts = suites.get(c.entry)
        if ts is None:
            ts = suites[c.entry] = ET.SubElement(root, "testsuite", name=c.entry)
        tc = ET.SubElement(ts, "testcase", classname=f"{c.entry}.{c.design}", name=f"{c.key}[{c.case}]")
        if not c.passed:
            why = "newly violates its demand" if c.new_violation else "changed beyond tolerance"
            ET.SubElement(tc, "failure", message=why).text = (
                f"baseline {_num(c.base)} (c^ {_num(c.base_scaled)}), now {_num(c.now)} (c^ {_num(c.now_scaled)}) "
                f"{c.unit}; tolerance abs {c.tolerance.abs:g}, rel {c.tolerance.rel:g}, scaled {c.tolerance.scaled:g}"
                + (f"; {c.note}" if c.note else ""))
    for ts in suites.values():
        ts.set("tests", str(len(ts)))
        ts.set("failures", str(sum(tc.find("failure") is not None for tc in ts)))
    ET.indent(root)
    ET.ElementTree(root).write(path, encoding="utf-8", xml_declaration=True)
