"""Writes one benchmark's section of docs/BENCHMARKS.md, leaving the other sections as they are.

Each benchmark script owns a section between markers, so the scripts can be run one at a time
and the document always shows the latest numbers of each, with the machine and the command.
"""
from __future__ import annotations

import os
import platform
import re
import sys
from datetime import date
from pathlib import Path

DOC = Path(__file__).resolve().parent.parent / "docs" / "BENCHMARKS.md"
HEADER = """# Benchmarks

Measured by the scripts in `benchmarks/`; each section names the machine and the command that
reproduces it. Rerun a script to refresh its section. Shared machines are noisy: where variants
are compared, they are measured in one run and given as a ratio.
"""


def machine_description() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import importlib.util
    torch_version = ""
    if importlib.util.find_spec("torch") is not None:
        import torch
        torch_version = f", torch {torch.__version__} ({torch.get_num_threads()} threads)"
    return (f"{cpu}, {os.cpu_count()} logical cores, Python {platform.python_version()}"
            f"{torch_version}, {date.today().isoformat()}")


def _script_name() -> str:
    """The running script as the README would write it: relative to the repository."""
    script = Path(sys.argv[0]).resolve()
    try:
        return script.relative_to(DOC.parent.parent).as_posix()
    except ValueError:
        return script.name


def write_section(name: str, title: str, body_markdown: str, command: str | None = None) -> None:
    """Replace (or append) the section `name` of docs/BENCHMARKS.md."""
    command = command or "python " + " ".join([_script_name()] + sys.argv[1:])
    section = (f"<!-- BEGIN {name} -->\n## {title}\n\n"
               f"Machine: {machine_description()}  \nCommand: `{command}`\n\n"
               f"{body_markdown.strip()}\n<!-- END {name} -->")
    text = DOC.read_text() if DOC.exists() else HEADER
    pattern = re.compile(rf"<!-- BEGIN {re.escape(name)} -->.*?<!-- END {re.escape(name)} -->", re.S)
    text = pattern.sub(lambda _: section, text) if pattern.search(text) else text.rstrip() + "\n\n" + section + "\n"
    DOC.parent.mkdir(parents=True, exist_ok=True)
    DOC.write_text(text)


def markdown_table(headers: list[str], rows: list[list]) -> str:
    def fmt(v):
        return f"{v:.3g}" if isinstance(v, float) else str(v)
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(fmt(v) for v in row) + " |" for row in rows]
    return "\n".join(lines)
