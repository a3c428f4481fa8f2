"""The battery's report: ``report.md`` (tables, links to the figures) and ``report.html`` (the same
with the figures inline as base64 PNG)."""

from __future__ import annotations

import base64
import html
import platform
import time
from pathlib import Path

from lucy.verify.base import Result, fmt


def _md_table(columns: list[str], rows: list[list]) -> list[str]:
    out = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for r in rows:
        out.append("| " + " | ".join(fmt(x).replace("|", "\\|") for x in r) + " |")
    return out


def summary_rows(results: list[Result]) -> list[list[str]]:
    rows = []
    for r in results:
        if r.error:
            rows.append(
                [r.title, r.resolutions or "-", f"**crashed**: {r.error}", "-", "-", "FAIL"]
            )
            continue
        bounds = "; ".join(c.text() for c in r.checks)
        rows.append(
            [
                r.title,
                r.resolutions,
                r.summary,
                r.order or "-",
                bounds,
                "pass" if r.passed else "**FAIL**",
            ]
        )
    return rows


def write_markdown(results: list[Result], outdir: Path, meta: dict) -> Path:
    lines = [
        "# lucy verification battery",
        "",
        f"Level: **{meta['level']}**; scheme: {meta['scheme']}; run {meta['date']} on "
        f"{meta['host']}; total wall time {meta['wall_s']:.0f} s.",
        "",
        f"**{sum(r.passed for r in results)} of {len(results)} problems pass.**",
        "",
        "## Summary",
        "",
    ]
    lines += _md_table(
        ["Problem", "Resolutions", "Result", "Convergence order", "Bounds", "Pass"],
        summary_rows(results),
    )
    for r in results:
        lines += ["", f"## {r.title}", ""]
        if r.error:
            lines += [f"**The run failed:** `{r.error}`", ""]
            continue
        lines += [r.summary, ""]
        if r.rows:
            lines += _md_table(r.columns, r.rows) + [""]
        lines.append("Checks:")
        lines.append("")
        for c in r.checks:
            mark = "pass" if c.passed else "**FAIL**"
            lines.append(f"- {mark}: {c.text()} -- bound: {c.source}")
        for note in r.notes:
            lines += ["", note]
        for fig in r.figures:
            lines += ["", f"![{r.title}]({Path(fig).name})"]
        lines += ["", f"Wall time: {r.wall_s:.0f} s."]
    if meta.get("comparison"):
        lines += ["", "## Scheme comparison", ""] + meta["comparison"]
    path = outdir / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def _html_table(columns, rows) -> str:
    head = "".join(f"<th>{html.escape(c)}</th>" for c in columns)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(fmt(x))}</td>" for x in r) + "</tr>" for r in rows
    )
    return f"<table><tr>{head}</tr>{body}</table>"


def write_html(results: list[Result], outdir: Path, meta: dict) -> Path:
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'><title>lucy verification</title>",
        "<style>body{font-family:sans-serif;max-width:1400px;margin:auto}"
        "table{border-collapse:collapse;font-size:12px}td,th{border:1px solid #bbb;"
        "padding:3px 6px}.fail{color:#b00;font-weight:bold}.pass{color:#070}"
        "img{max-width:100%}</style></head><body>",
        "<h1>lucy verification battery</h1>",
        f"<p>Level: <b>{html.escape(meta['level'])}</b>; scheme: {html.escape(meta['scheme'])}; "
        f"run {html.escape(meta['date'])} on {html.escape(meta['host'])}; total wall time "
        f"{meta['wall_s']:.0f} s. <b>{sum(r.passed for r in results)} of {len(results)} "
        "problems pass.</b></p>",
        "<h2>Summary</h2>",
        _html_table(
            ["Problem", "Resolutions", "Result", "Convergence order", "Bounds", "Pass"],
            [[c.replace("**", "") for c in row] for row in summary_rows(results)],
        ),
    ]
    for r in results:
        parts.append(f"<h2>{html.escape(r.title)}</h2>")
        if r.error:
            parts.append(f"<p class='fail'>The run failed: {html.escape(r.error)}</p>")
            continue
        parts.append(f"<p>{html.escape(r.summary)}</p>")
        if r.rows:
            parts.append(_html_table(r.columns, r.rows))
        parts.append("<ul>")
        for c in r.checks:
            cls = "pass" if c.passed else "fail"
            parts.append(
                f"<li><span class='{cls}'>{'pass' if c.passed else 'FAIL'}</span>: "
                f"{html.escape(c.text())} &mdash; bound: {html.escape(c.source)}</li>"
            )
        parts.append("</ul>")
        for note in r.notes:
            parts.append(f"<p>{html.escape(note)}</p>")
        for fig in r.figures:
            data = base64.b64encode(Path(fig).read_bytes()).decode("ascii")
            parts.append(f"<img alt='{html.escape(r.title)}' src='data:image/png;base64,{data}'>")
        parts.append(f"<p>Wall time: {r.wall_s:.0f} s.</p>")
    if meta.get("comparison"):
        parts.append("<h2>Scheme comparison</h2><pre>")
        parts.append(html.escape("\n".join(meta["comparison"])))
        parts.append("</pre>")
    parts.append("</body></html>")
    path = outdir / "report.html"
    path.write_text("\n".join(parts))
    return path


def write_report(
    results: list[Result],
    outdir: Path,
    level: str,
    scheme: str,
    wall_s: float,
    comparison: list[str] | None = None,
) -> tuple[Path, Path]:
    meta = {
        "level": level,
        "scheme": scheme,
        "date": time.strftime("%Y-%m-%d %H:%M"),
        "host": f"{platform.node()} ({platform.machine()}, Python {platform.python_version()})",
        "wall_s": wall_s,
        "comparison": comparison,
    }
    return write_markdown(results, outdir, meta), write_html(results, outdir, meta)
