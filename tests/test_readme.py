"""The README's set-up commands and Python snippet stay true."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def test_readme_begins_with_the_two_setup_commands() -> None:
    first_block = re.search(r"```bash\n(.*?)```", README, re.S)
    assert first_block is not None
    assert README.index("```bash") < README.index("\n## ")
    commands = first_block.group(1).strip().splitlines()
    assert commands == [
        "pip install . && cpfleet solve",
        'pip install ".[test]" && python -m pytest',
    ]


def test_ci_runs_the_readme_test_command_verbatim() -> None:
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert '\npip install ".[test]" && python -m pytest\n' in ci


def test_python_snippet_is_the_quickstart_example() -> None:
    snippet = re.search(r"```python\n(.*?)```", README, re.S)
    assert snippet is not None
    example = (ROOT / "examples" / "quickstart.py").read_text(encoding="utf-8")
    assert snippet.group(1) == example
