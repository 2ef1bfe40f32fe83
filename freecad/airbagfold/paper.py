"""The paper's case study figures (Chawla, Mukherjee, Sharma, "Mesh Generation for Folded
Airbags", section 6) and our figures beside them."""

# 640 mm disc, 0.4 mm gap, four folds; areas in m^2
PAPER_INITIAL_M2 = 0.63874
PAPER_FOLDED_M2 = 0.637995
SAFE_EDITOR_FOLDED_M2 = 0.441124


def _change(before, after):
    return 100.0 * (after - before) / before


def comparison_table(report):
    """Text table: the paper's folder, SAFE EDITOR (as the paper reports) and this run."""
    steps = report["steps"]
    before = steps[0]["area_mm2"] / 1e6
    after = steps[-1]["area_mm2"] / 1e6
    rows = [("Chawla et al. (paper)", PAPER_INITIAL_M2, PAPER_FOLDED_M2),
            ("SAFE EDITOR (paper)", PAPER_INITIAL_M2, SAFE_EDITOR_FOLDED_M2),
            ("Airbag Fold (this run)", before, after)]
    lines = [f"{'folder':<24}{'area before':>14}{'area after':>14}{'change':>12}",
             f"{'':<24}{'m^2':>14}{'m^2':>14}{'%':>12}"]
    for name, a, b in rows:
        lines.append(f"{name:<24}{a:>14.6f}{b:>14.6f}{_change(a, b):>12.4f}")
    lines.append("")
    lines.append(f"{'step':<24}{'area m^2':>14}{'change %':>14}{'layers':>8}"
                 f"{'extent x y z mm':>26}")
    for k, step in enumerate(steps):
        extent = " ".join(f"{v:.1f}" for v in step["extent_mm"])
        lines.append(f"{('flat bag' if k == 0 else step['label']):<24}"
                     f"{step['area_mm2'] / 1e6:>14.6f}{step['area_change_percent']:>14.4f}"
                     f"{step['layers']:>8}{extent:>26}")
    return "\n".join(lines)
