"""The README's console example runs as written."""
import os
import re

from conftest import REPO


def test_readme_console_example_runs(freecad, tmp_path, monkeypatch):
    text = open(os.path.join(REPO, "README.md"), encoding="utf-8").read()
    section = text.split("## Console API", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    monkeypatch.chdir(tmp_path)
    namespace = {"App": freecad}
    exec(compile(code, "README.md", "exec"), namespace)
    try:
        assert namespace["figures"]["closed"]
        assert (tmp_path / "driver_bag.k").stat().st_size > 100000
        assert namespace["arrays"].n_nodes == namespace["figures"]["nodes"]
    finally:
        freecad.closeDocument(namespace["doc"].Name)
