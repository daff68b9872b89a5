"""The README's example runs as written (extracted from README.md, run in a fresh interpreter)."""
import re
import subprocess
import sys
from pathlib import Path

import osom

ROOT = Path(__file__).resolve().parents[1]


def test_readme_example_runs(tmp_path):
    text = (ROOT / "README.md").read_text()
    code = re.search(r"## Example\n\n```python\n(.*?)```", text, re.S).group(1)
    script = tmp_path / "example.py"
    script.write_text(code + "\nassert len(table) == 3 and table.error.isna().all()\n"
                      "assert 1.9 < res['cylinder.x'].max() <= 2.0\n")
    # run beside the installed package, so a source checkout in the cwd cannot shadow it
    subprocess.run([sys.executable, str(script)], check=True, cwd=Path(osom.__file__).resolve().parents[1],
                   timeout=300)
