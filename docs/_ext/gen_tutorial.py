"""The tutorial: ``docs/examples/tutorial_unicycle.py`` run by the build, section by section.

The script is split at its banner comments (``# --- 1. Title ---``) and its output at the lines
``## key`` it prints at the start of each section; the page shows each section's code, then what it
printed, then the figure it drew.  Nothing on the page is typed: the code is the file, the output
is this build's run.
"""

from __future__ import annotations

import re
import shutil

from engine_pages import ROOT, Run
from render import code_block, heading

SCRIPT = "docs/examples/tutorial_unicycle.py"
BANNER = re.compile(r"^# --- (\d+)\. (.+?) -+$", re.M)


def tutorial_run() -> Run:
    return Run(("{plot}",), ok=(0,), timeout=600, module=SCRIPT)


def runs(config):
    return [tutorial_run()]


def sections(source: str) -> list[tuple[str, str]]:
    """``[(title, code)]`` of the script, from its banner comments; the marker prints dropped."""
    marks = list(BANNER.finditer(source))
    if not marks:
        raise RuntimeError(f"{SCRIPT} has no '# --- 1. Title ---' banners")
    out = []
    for k, mark in enumerate(marks):
        end = marks[k + 1].start() if k + 1 < len(marks) else len(source)
        body = source[mark.end() : end].strip("\n")
        body = "\n".join(line for line in body.splitlines() if not re.match(r'\s*print\("## \w+"\)$', line))
        out.append((mark.group(2), body))
    return out


def outputs(stdout: str) -> list[str]:
    """The output of each section, split at the ``## key`` lines."""
    parts = re.split(r"^## \w+\n", stdout, flags=re.M)
    return [p.rstrip("\n") for p in parts[1:]]


def render(config, context):
    res = context["results"][tutorial_run()]
    source = (ROOT / SCRIPT).read_text(encoding="utf-8")
    head = source[: BANNER.search(source).start()].rstrip()
    parts, printed = sections(source), outputs(res.stdout)
    if len(parts) != len(printed):
        raise RuntimeError(f"{SCRIPT}: {len(parts)} sections but {len(printed)} outputs")
    out = [
        "The whole script, ready to copy: :download:`tutorial_unicycle.py </examples/tutorial_unicycle.py>` "
        "(``python tutorial_unicycle.py figure.svg``). Its imports:\n",
        code_block(head.split('"""', 2)[-1].strip(), "python"),
    ]
    for (title, code), text in zip(parts, printed):
        out.append(heading(title, "-"))
        out.append(code_block(code, "python"))
        shown = "\n".join(line for line in text.splitlines() if not line.startswith("figure written to"))
        out.append("Output (this build):\n")
        out.append(code_block(shown, "text"))
    if res.plot is not None:
        figures = context["figures"]
        figures.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(res.plot, figures / f"tutorial-unicycle{res.plot.suffix}")
        out.append(
            f".. figure:: /_generated/fig/tutorial-unicycle{res.plot.suffix}\n   :alt: the unicycle's "
            f"closed loop\n\n   The closed loop of section 5: the path in the plane and the held moves "
            f"(drawn by the script during this build).\n"
        )
    return {"tutorial.rst": "\n".join(out)}
