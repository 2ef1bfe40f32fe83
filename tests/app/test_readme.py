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


def test_readme_roll_and_zigzag_example_runs(freecad, doc):
    """The "Rolls and zigzags" block, on the console example's mesh (a 640 mm disc at
    10 mm)."""
    from freecad.airbagfold import api
    text = open(os.path.join(REPO, "README.md"), encoding="utf-8").read()
    section = text.split("## Rolls and zigzags", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(640, doc=doc), gap=0.4), size=10)
    namespace = {"App": freecad, "api": api, "doc": doc, "mesh": mesh}
    exec(compile(code, "README.md", "exec"), namespace)
    folds = namespace["folds"]
    assert len(folds) == 3 and namespace["zigzag"].Base is folds[-1]
    assert namespace["zigzag"].LayerCount >= 8


def test_readme_tuck_example_runs(freecad, doc):
    """The "Tucks" block, on the console example's mesh (a 640 mm disc at 10 mm)."""
    from freecad.airbagfold import api
    text = open(os.path.join(REPO, "README.md"), encoding="utf-8").read()
    section = text.split("## Tucks", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(640, doc=doc), gap=0.4), size=10)
    namespace = {"App": freecad, "api": api, "doc": doc, "mesh": mesh}
    exec(compile(code, "README.md", "exec"), namespace)
    tuck = namespace["tuck"]
    assert api.error_of(tuck) is None, api.error_of(tuck)
    assert api.layered_mesh(tuck).positions[:, 0].max() <= 250.2 + 1e-6
