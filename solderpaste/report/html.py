"""The HTML page of the numerical-quality report (plain HTML, no template engine)."""

from __future__ import annotations

import html
from pathlib import Path

__all__ = ["write_html"]

_STYLE = """
body { font-family: sans-serif; margin: 2em; max-width: 80em; }
table { border-collapse: collapse; font-size: 0.85em; }
td, th { border: 1px solid #bbb; padding: 0.25em 0.5em; text-align: left; vertical-align: top; }
tr.fail { background: #fdd; } tr.pass td.verdict { color: #060; } tr.fail td.verdict { color: #a00; }
figure { display: inline-block; margin: 0.5em; } figure img { max-width: 36em; }
"""


def write_html(path: Path, cases, figures, archive_name: str, *, fast: bool) -> Path:
    """Write the report's HTML page to ``path`` and return ``path``.

    Parameters
    ----------
    path : pathlib.Path
        The page to write (UTF-8).
    cases : sequence of QualityCase
        The extreme and stiff cases, one table row each.
    figures : sequence of (str, str, str)
        ``(family, title, file name)`` of each work-precision figure, relative to the page.
    archive_name : str
        The archive's file name, linked from the page.
    fast : bool
        Whether the report ran with fast settings (said on the page).
    """
    from solderpaste import __version__

    passed = sum(c.passed for c in cases)
    e = html.escape
    rows = []
    for c in cases:
        verdict = "pass" if c.passed else "FAIL"
        rows.append(
            f'<tr class="{verdict.lower()}"><td>{e(c.family)}</td><td>{e(c.name)}</td>'
            f"<td>{e(c.input)}</td><td>{e(c.expected_text())}<br><small>{e(c.source)}</small>"
            f"</td><td>{e(c.obtained_text())}</td><td>{c.error:.3g}</td>"
            f'<td>{c.tolerance:.1g}</td><td class="verdict">{verdict}</td></tr>')
    figs = "\n".join(f'<figure><img src="{e(name)}" alt="{e(title)}"><figcaption>{e(family)}: '
                     f"{e(title)}</figcaption></figure>" for family, title, name in figures)
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>solderpaste numerical-quality report</title>
<style>{_STYLE}</style></head><body>
<h1>solderpaste {e(__version__)}: numerical-quality report</h1>
<p>{passed} of {len(cases)} extreme and stiff cases within tolerance{' (fast settings)' if fast else ''}.
All results are in <a href="{e(archive_name)}">{e(archive_name)}</a> (one group per study,
plus <code>extreme-cases</code>).</p>
<h2>Error against run time</h2>
{figs or '<p>(no work-precision studies)</p>'}
<h2>Extreme and stiff cases</h2>
<table><tr><th>family</th><th>case</th><th>input</th><th>expected (source)</th>
<th>obtained</th><th>relative error</th><th>tolerance</th><th></th></tr>
{''.join(rows)}
</table></body></html>
"""
    path.write_text(page, encoding="utf-8")
    return path
