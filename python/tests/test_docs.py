"""docs/python.md's worked example runs as written: its sh blocks, then its python block,
in a scratch folder where data/ is the source's data/ and the built tools are on PATH."""
import os
import re
import subprocess
import sys

from conftest import BINARY, SOURCE


def test_worked_example_of_docs_python_md(tmp_path):
    text = (SOURCE / "docs" / "python.md").read_text()
    example = text[text.index("## Worked example"):]
    blocks = re.findall(r"```(sh|python)\n(.*?)```", example, re.S)
    assert [k for k, _ in blocks] == ["sh", "python"], blocks
    (tmp_path / "data").symlink_to(SOURCE / "data")
    env = dict(os.environ, PATH=f"{BINARY / 'apps'}{os.pathsep}{os.environ['PATH']}")
    subprocess.run(["bash", "-euo", "pipefail", "-c", blocks[0][1]], cwd=tmp_path, env=env, check=True, timeout=600)
    r = subprocess.run([sys.executable, "-c", blocks[1][1]], cwd=tmp_path, env=env, capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    printed = re.search(r"It prints `(.*?)` and `(.*?)`", example)
    assert printed, "the page says what the example prints"
    assert r.stdout.splitlines() == [printed.group(1), printed.group(2)], r.stdout
