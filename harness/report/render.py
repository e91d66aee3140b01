"""A report as blocks (headings, text, tables, figures, code) and their rendering.

:func:`write` renders a :class:`Report` as ``index.md`` and ``index.html``, draws its figures as PNG
and SVG and writes its LaTeX tables. Nothing rendered depends on the time or the machine, so the
same blocks give the same Markdown, byte for byte.
"""

from __future__ import annotations

import dataclasses
import html
import re
from collections.abc import Callable
from pathlib import Path

import pandas as pd

from harness.report import figures

@dataclasses.dataclass(frozen=True)
class Heading:
    text: str
    level: int = 2


@dataclasses.dataclass(frozen=True)
class Text:
    text: str


@dataclasses.dataclass(frozen=True)
class Table:
    frame: pd.DataFrame  # formatted cells; the index levels become the first columns


@dataclasses.dataclass(frozen=True)
class Figure:
    stem: str  # files stem.png and stem.svg
    caption: str
    draw: Callable[[], object] = dataclasses.field(compare=False)


@dataclasses.dataclass(frozen=True)
class Code:
    text: str
    language: str = ""


@dataclasses.dataclass(frozen=True)
class Report:
    title: str
    blocks: list
    latex: dict[str, str]  # file name -> LaTeX text
    timings: list = dataclasses.field(default_factory=list)  # blocks of timings.md: what changes run to run


def markdown(report: Report) -> str:
    """The report as Markdown (figures as images linking to their SVG)."""
    out = [f"# {report.title}\n"]
    for block in report.blocks:
        if isinstance(block, Heading):
            out.append(f"{'#' * block.level} {block.text}\n")
        elif isinstance(block, Text):
            out.append(block.text + "\n")
        elif isinstance(block, Table):
            out.append(_markdown_table(block.frame))
        elif isinstance(block, Figure):
            out.append(f"![{block.stem}]({block.stem}.png)\n\n*{block.caption}* ([SVG]({block.stem}.svg))\n")
        elif isinstance(block, Code):
            out.append(f"```{block.language}\n{block.text}\n```\n")
    return "\n".join(out)


def _cells(frame: pd.DataFrame) -> tuple[list[str], list[list[str]], int]:
    """Header, rows and number of index columns of a formatted table; repeated outer index values blanked."""
    levels = frame.index.nlevels
    flat = frame.reset_index()
    header = [str(c) for c in flat.columns]
    rows, previous = [], None
    for values in flat.itertuples(index=False):
        cells = [str(v) for v in values]
        if levels > 1:
            cells[0], previous = ("" if cells[0] == previous else cells[0]), cells[0]
        rows.append(cells)
    return header, rows, levels


NUMERIC = re.compile(r"^([−+\-]?[\d∞.]|—$|$)")  # cells of columns aligned right: numbers, ∞, —, or empty


def _numeric(rows: list[list[str]], column: int) -> bool:
    return all(NUMERIC.match(row[column]) for row in rows)


def _markdown_row(cells: list[str]) -> str:
    return "| " + " | ".join(c.replace("|", r"\|") for c in cells) + " |"


def _markdown_table(frame: pd.DataFrame) -> str:
    header, rows, levels = _cells(frame)
    align = ["---:" if i >= levels and _numeric(rows, i) else "---" for i in range(len(header))]
    lines = [_markdown_row(header), "|" + "|".join(align) + "|"] + [_markdown_row(r) for r in rows]
    return "\n".join(lines) + "\n"


STYLE = """body{font-family:system-ui,sans-serif;max-width:1400px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;font-size:13px;margin:1em 0}th,td{border:1px solid #ccc;padding:2px 6px}
td{text-align:right}td.i{text-align:left}th{background:#f2f2f2}img{max-width:100%}
figure{margin:1em 0}figcaption{font-size:13px;color:#555}pre{background:#f6f6f6;padding:1em;overflow-x:auto}"""


LINK = re.compile(r"(?<!!)\[([^\]]+)\]\(([^)\s]+)\)")  # a Markdown link [text](href), not an image


def _inline(text: str) -> str:
    """Escaped text with its Markdown links as HTML links (a link to a page's ``.md`` goes to its ``.html``)."""
    def link(m):
        href = re.sub(r"index\.md$", "index.html", m.group(2))
        return f'<a href="{href}">{m.group(1)}</a>'
    return LINK.sub(link, html.escape(text))


def to_html(report: Report) -> str:
    """The report as one HTML page (figures as PNG linking to their SVG)."""
    out = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
           f"<title>{html.escape(report.title)}</title><style>{STYLE}</style></head><body>",
           f"<h1>{html.escape(report.title)}</h1>"]
    for block in report.blocks:
        if isinstance(block, Heading):
            out.append(f"<h{block.level}>{html.escape(block.text)}</h{block.level}>")
        elif isinstance(block, Text):
            out.append(f"<p>{_inline(block.text)}</p>")
        elif isinstance(block, Table):
            header, rows, levels = _cells(block.frame)
            out.append("<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in header) + "</tr>")
            left = [i < levels or not _numeric(rows, i) for i in range(len(header))]
            for row in rows:
                out.append("<tr>" + "".join(f'<td class="i">{_inline(c)}</td>' if left[i] else f"<td>{_inline(c)}</td>"
                                            for i, c in enumerate(row)) + "</tr>")
            out.append("</table>")
        elif isinstance(block, Figure):
            out.append(f'<figure><a href="{block.stem}.svg"><img src="{block.stem}.png" alt="{html.escape(block.caption)}">'
                       f"</a><figcaption>{html.escape(block.caption)}</figcaption></figure>")
        elif isinstance(block, Code):
            out.append(f"<pre><code>{html.escape(block.text)}</code></pre>")
    out.append("</body></html>\n")
    return "\n".join(out)


def timings_page(report: Report) -> Report:
    """``timings.md``: the blocks of ``report`` that change from run to run, as a page of their own."""
    return Report(f"{report.title}: timings", report.timings, {})


def write(report: Report, folder: Path) -> list[Path]:
    """index.md, index.html, timings.md, the figures (PNG and SVG) and the LaTeX tables into ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    written = [folder / "index.md", folder / "index.html"]
    written[0].write_text(markdown(report))
    written[1].write_text(to_html(report))
    if report.timings:
        written.append(folder / "timings.md")
        written[-1].write_text(markdown(timings_page(report)))
    for name, text in report.latex.items():
        (folder / name).write_text(text)
        written.append(folder / name)
    for block in report.blocks:
        if isinstance(block, Figure):
            fig = block.draw()
            written += figures.save(fig, folder, block.stem)
    return written
