"""Copy the GUI workflow test's screenshots shown in the README to docs/images/.

Run: tools/freecad-python tools/gui_pictures.py [--run]
--run first runs the GUI workflow test (tests/gui/test_fold_workflow.py, real FreeCAD under
Xvfb), which writes the screenshots to tests/artifacts/gui/fold_workflow/.
"""
import os
import shutil
import subprocess
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHOTS = os.path.join(REPO, "tests", "artifacts", "gui", "fold_workflow")
BASICS = os.path.join(REPO, "tests", "artifacts", "gui", "basics")
IMAGES = os.path.join(REPO, "docs", "images")
# screenshot -> README picture
CHOSEN = {
    os.path.join(SHOTS, "gui_02_fold1_panel.png"): "gui_fold_panel.png",
    os.path.join(SHOTS, "gui_03_fold2_picked.png"): "gui_fold_picked_points.png",
    os.path.join(SHOTS, "gui_05_three_folds.png"): "gui_three_folds.png",
    os.path.join(SHOTS, "gui_06_edit_first_fold.png"): "gui_edit_first_fold.png",
    os.path.join(SHOTS, "gui_10_failing_fold.png"): "gui_failing_fold.png",
    os.path.join(SHOTS, "gui_11_failing_fold_panel.png"): "gui_failing_fold_panel.png",
    os.path.join(BASICS, "meshed_bag.png"): "meshed_bag.png",
}


def main(argv):
    if "--run" in argv:
        subprocess.run([sys.executable, "-m", "pytest", "-q", "tests/gui/test_fold_workflow.py",
                        "tests/gui/test_gui.py"], cwd=REPO, check=True)
    missing = [s for s in CHOSEN if not os.path.isfile(s)]
    if missing:
        sys.exit("gui_pictures: no screenshot " + ", ".join(missing) +
                 "; run the GUI tests first (--run)")
    os.makedirs(IMAGES, exist_ok=True)
    for shot, name in CHOSEN.items():
        shutil.copyfile(shot, os.path.join(IMAGES, name))
        print(f"docs/images/{name} <- {os.path.relpath(shot, REPO)}")


if __name__ == "__main__":
    main(sys.argv[1:])
