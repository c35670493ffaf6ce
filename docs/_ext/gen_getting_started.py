"""Getting started: the README's set-up commands and the real output of each command shown.

The commands are the ones a reader types; their output is produced by running them during the
build.  The tools listed are those registered in ``verify.cli.SUBCOMMANDS`` at build time.
"""

from __future__ import annotations

import re

from engine_pages import ROOT, Run
from gen_claims import claims_run
from render import code_block, escape, heading

#: An example invocation of each tool (arguments after ``python -m verify``), when it is registered.
EXAMPLES = {
    "growth": [("growth", "--vars", "x,y,theta", "--field", "cos(theta),sin(theta),0", "--field", "0,0,1")],
    "chained": [
        ("chained", "--vars", "xc,yc,theta,phi", "--field", "cos(theta),sin(theta),tan(phi),0", "--field", "0,0,0,1")
    ],
    "horizon": [
        ("horizon", "--n", "4"),
        ("horizon", "--vars", "x,y,theta", "--field", "cos(theta),sin(theta),0", "--field", "0,0,1"),
    ],
    "nmpc": [
        ("nmpc", "--sim", "1", "--steps", "15"),
        (
            "nmpc",
            "--vars",
            "xc,yc,theta,phi",
            "--field",
            "cos(theta),sin(theta),tan(phi),0",
            "--field",
            "0,0,0,1",
            "--x0",
            "0,0.5,0,0",
            "--xmax",
            "phi=1.2",
            "--steps",
            "15",
        ),
    ],
    "sweep": [
        (
            "sweep",
            "--sim",
            "1",
            "--nc",
            "3,5",
            "--x0-random",
            "4",
            "--seed",
            "0",
            "--steps",
            "12",
            "--engine",
            "serial",
            "-q",
        )
    ],
}


def subcommands() -> dict[str, str]:
    from verify.cli import SUBCOMMANDS

    return dict(SUBCOMMANDS)


def runs(config):
    out = [Run(("--help",)), claims_run(5)]
    for name in subcommands():
        out.append(Run((name, "--help")))
        for example in EXAMPLES.get(name, []):
            out.append(Run(example, ok=(0, 1), timeout=600))
    return out


def quick_start() -> str:
    """The code block under README.md's ``## Quick start`` heading (the set-up commands)."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    match = re.search(r"^## Quick start.*?^```[a-z]*\n(.*?)^```", readme, re.S | re.M)
    if not match:
        raise RuntimeError("README.md has no code block under '## Quick start'")
    return match.group(1)


def render(config, context):
    results = context["results"]
    out = {}
    out["quickstart.rst"] = code_block(quick_start(), "bash")
    help_run = results[Run(("--help",))]
    main = results[claims_run(5)]
    # terminal output keeps its columns: it scrolls inside its block instead of wrapping (language "none")
    out["verify-help.rst"] = code_block("$ python -m verify --help\n" + help_run.stdout, "none")
    out["verify-n5.rst"] = (
        code_block("$ python -m verify --n 5\n" + main.stdout, "none")
        + f"\n(Run during this build; exit status {main.returncode}.)\n"
    )
    tools = []
    for name in subcommands():
        tools.append(heading(f"python -m verify {name}", "~"))
        from importlib import import_module

        from verify.cli import SUBCOMMANDS

        doc = (import_module(SUBCOMMANDS[name]).__doc__ or "").strip()
        if doc:
            tools.append(escape(doc.split("\n\n")[0]) + "\n")
        tools.append(code_block(f"$ python -m verify {name} --help\n" + results[Run((name, "--help"))].stdout, "none"))
        for example in EXAMPLES.get(name, []):
            run = next(r for r in results if r.argv == example)
            res = results[run]
            tools.append("Example (run during this build):\n")
            tools.append(code_block(f"$ {run.shown()}\n" + res.stdout, "none"))
    out["tools.rst"] = "\n".join(tools)
    return out
