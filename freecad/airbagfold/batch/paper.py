"""The paper's case study figures (Chawla, Mukherjee, Sharma, "Mesh Generation for Folded
Airbags", section 6) and our figures beside them."""

# 640 mm disc, 0.4 mm gap, four folds; areas in m^2
PAPER_INITIAL_M2 = 0.63874
PAPER_FOLDED_M2 = 0.637995
SAFE_EDITOR_FOLDED_M2 = 0.441124
# the bag inflated, unfolded and after the four folds; litres
PAPER_UNFOLDED_L = 48.8
PAPER_INFLATED_L = 48.1
SAFE_EDITOR_INFLATED_L = 39.0


def _change(before, after):
    return 100.0 * (after - before) / before


def _inflated_volume_lines(measured):
    """The paper's second measure beside ours (a plan's "inflated_volume": true)."""
    if not measured:
        return []
    rows = [("Chawla et al. (paper)", PAPER_UNFOLDED_L, PAPER_INFLATED_L),
            ("SAFE EDITOR (paper)", PAPER_UNFOLDED_L, SAFE_EDITOR_INFLATED_L),
            ("Airbag Fold (this run)", measured["reference_litres"], measured["folded_litres"])]
    lines = ["", f"{'inflated volume':<24}{'unfolded':>14}{'folded':>14}{'ratio':>12}",
             f"{'':<24}{'L':>14}{'L':>14}{'':>12}"]
    lines += [f"{name:<24}{a:>14.2f}{b:>14.2f}{b / a:>12.4f}" for name, a, b in rows]
    state = "converged" if measured["converged"] else "NOT converged"
    lines.append(f"  (this run: {measured['pressure_MPa'] * 1000:g} kPa, relative residual "
                 f"{max(measured['residuals']):.1g}, {state})")
    return lines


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
    fidelity = report.get("fidelity")
    if fidelity:
        shares = fidelity["fabric_area_share_percent"]
        lines += ["", "fabric kept (this run; the paper gives area and inflated volume only)",
                  f"  largest edge stretch        {fidelity['stretch_max_percent']:10.2f} %",
                  f"  99th percentile |strain|    {fidelity['abs_p99_percent']:10.2f} %",
                  f"  fabric with an edge > 1 %   {shares['over_1_percent']:10.2f} % of the area",
                  f"  fabric with an edge > 5 %   {shares['over_5_percent']:10.2f} % of the area",
                  f"  fabric stretched > 1 %      {shares['stretched_over_1_percent']:10.2f} % "
                  "of the area",
                  f"  element area change p99     "
                  f"{fidelity['element_area_change_p99_percent']:10.2f} %"]
    lines += _inflated_volume_lines(report.get("inflated_volume"))
    ready = report.get("solver_readiness")
    if ready:
        lines += ["", "solver readiness (this run)",
                  f"  least shell time step       {ready['min_time_step_s']:10.3g} s "
                  f"(flat bag {ready['flat_time_step_s']:.3g} s)",
                  f"  elements below the flat's   {ready['elements_below_flat']:10d}",
                  f"  mass scaling to it adds     {ready['added_mass_percent']:10.4f} % "
                  "of the mass"]
    lines.append("")
    lines.append(f"{'step':<24}{'area m^2':>14}{'change %':>14}{'layers':>8}"
                 f"{'extent x y z mm':>26}")
    for k, step in enumerate(steps):
        extent = " ".join(f"{v:.1f}" for v in step["extent_mm"])
        lines.append(f"{('flat bag' if k == 0 else step['label']):<24}"
                     f"{step['area_mm2'] / 1e6:>14.6f}{step['area_change_percent']:>14.4f}"
                     f"{step['layers']:>8}{extent:>26}")
    return "\n".join(lines)
