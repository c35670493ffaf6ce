"""The README's Python example runs and prints what its comments say."""
import re
import subprocess
import sys
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_example_prints_what_its_comments_say():
    block = re.search(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S).group(1)
    expected = [line.split("#", 1)[1].strip() for line in block.splitlines() if line.startswith("print(")]
    out = subprocess.run([sys.executable, "-c", block], capture_output=True, text=True, timeout=300,
                         cwd=README.parent)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split("\n")[:len(expected)] == expected
