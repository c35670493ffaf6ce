"""The README's Python example runs and prints what its comments say."""

import re
import subprocess
import sys
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_example_prints_what_its_comments_say():
    block = re.search(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S).group(1)
    expected = [line.split("#", 1)[1].strip() for line in block.splitlines() if line.startswith("print(")]
    out = subprocess.run([sys.executable, "-c", block], capture_output=True, text=True, timeout=300, cwd=README.parent)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split("\n")[: len(expected)] == expected


def _readme_blocks():
    import importlib.util

    path = README.parent / "docs" / "_measurements" / "readme_blocks.py"
    spec = importlib.util.spec_from_file_location("readme_blocks", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_readme_generated_blocks_are_what_the_recordings_give():
    """Every number of README's results is generated from a recording: the blocks equal what the script writes
    (a recording made with other code is quoted as stale; after re-recording, rerun the script)."""
    blocks = _readme_blocks()
    text = README.read_text(encoding="utf-8")
    assert {"what-it-finds", "benchmarks"} <= {m.group("name") for m in blocks.BLOCK.finditer(text)}
    assert blocks.render(text) == text, "run: python docs/_measurements/readme_blocks.py"


def test_a_recording_made_with_other_code_is_quoted_as_stale(tmp_path):
    blocks = _readme_blocks()
    rec = {"command": "python benchmarks/bench_growth.py", "date": "then", "machine": {}, "code_sha256": "0" * 64}
    assert "**stale**" in blocks.provenance(rec, "bench_growth")
    rec["code_sha256"] = blocks.record.code_sha256("benchmarks/bench_growth.py")
    assert "stale" not in blocks.provenance(rec, "bench_growth")
