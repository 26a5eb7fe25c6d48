"""Printed text of the validation against the paper (robustqual validate)."""
from __future__ import annotations

from ...models.load_models import PAPER_LOAD_MODELS, get_load_model
from ...report.text.columns import fit
from ...studies.reconstruct.targets import verdict

__all__ = ["format_report"]


def _row(label, p, unit="", fmt="{:.4f}"):
    return (f"  {label:<40s} {fmt.format(p['paper']):>12s} {fmt.format(p['model']):>12s} "
            f"{p['difference_pct']:+8.2f} %  {unit}")



def _model_lines(a: dict) -> list:
    """Table 2's rows of every paper model: peak load with the paper's constant, then the
    constants calibrated to the flown peak load."""
    out = []
    for m in PAPER_LOAD_MODELS:
        r = a[m]
        out.append(_row(f"peak load, {get_load_model(m).label} {r['symbol']} "
                        f"{r['constant_calibrated']['paper']:g}", r["peak_load_N"], "N",
                        "{:,.0f}"))
    for m in PAPER_LOAD_MODELS:
        out.append(_row(f"{a[m]['symbol']} calibrated to 72,043 N", a[m]["constant_calibrated"]))
    return out



def format_report(rep: dict) -> str:
    """Side-by-side text tables of :func:`validation_report`."""
    a = rep["av4"]
    lines = [f"robustqual validation against the paper -- model set {rep['model_set']!r}",
             f"({rep['model_set_description']})", "",
             f"AV-4 calibration (Table 2), atmosphere {a['atmosphere']}",
             f"  {'quantity':<40s} {'paper':>12s} {'model':>12s} {'diff':>10s}",
             _row(f"fill time, alpha 7.39, at {a['greene_state'].replace('_', ' ')}",
                  a["fill_time_s"], "s"),
             _row("  same, at flown M 2.126, V 698.1", a["fill_time_flown_conditions_s"], "s"),
             *_model_lines(a),
             _row("alpha calibrated to 0.560 s", a["alpha_calibrated"]), "",
             "AV-4 calibrated constants per atmosphere (paper: "
             + ", ".join(f"{a[m]['symbol']} {a[m]['constant_calibrated']['paper']:g}"
                         for m in PAPER_LOAD_MODELS) + ", alpha 7.39)",
             f"  {'atmosphere':<14s} {'rho scale':>9s} {'dT [K]':>7s} "
             + " ".join(f"{a[m]['symbol']:>7s}" for m in PAPER_LOAD_MODELS) + f" {'alpha':>7s}"]
    for v in rep["av4_atmospheres"]:
        lines.append(f"  {v['atmosphere']:<14s} {v['rho_scale']:9.4f} {v['dT_K']:7.2f} "
                     + " ".join(f"{v['models'][m]['constant_calibrated']['model']:7.4f}"
                                for m in PAPER_LOAD_MODELS)
                     + f" {v['alpha_calibrated']['model']:7.4f}")
    lines += ["", "Mars reference descents (Table 3): M 3 at line stretch, M 0.8 at 5 km",
              f"  {'gamma':>5s} {'model':<16s} {'h0 [m]':>7s} {'Fp,max paper':>13s} "
              f"{'model [kN]':>10s} {'diff':>8s} {'t_M1.5 paper':>13s} {'model [s]':>9s} "
              f"{'diff':>8s}"]
    for m in rep["mars"]:
        p, t = m["peak_load_N"], m["t_mach15_s"]
        lines.append(f"  {m['flight_path_angle_deg']:5.0f} {m['model']:<16s} "
                     f"{m['deploy_altitude_m']:7.0f} {p['paper'] / 1e3:13.1f} "
                     f"{p['model'] / 1e3:10.1f} {p['difference_pct']:+7.2f}% "
                     f"{t['paper']:13.2f} {t['model']:9.3f} {t['difference_pct']:+7.2f}%")
    return "\n".join(fit(lines + _table4_lines(rep) + _target_lines(rep), hang=4))



def _table4_lines(rep: dict) -> list[str]:
    if "table4" not in rep:
        return []
    lines = ["", "Table 4 (gamma_Mars = -30 deg): the paper's optima flown here, and re-optimised",
             f"  {'model':<16s} {'quantity':<22s} {'paper':>10s} {'model':>10s}"]
    for e in rep["table4"]:
        for part in ("paper_design_flown", "reoptimised"):
            for k, v in e[part].items():
                lines.append(f"  {e['load_model']:<16s} {k:<22s} {v['paper']:10.2f} "
                             f"{v['model']:10.2f}   ({part.replace('_', ' ')})")
        if e.get("reoptimised_at_bounds"):
            lines.append(f"  {e['load_model']:<16s} re-optimised on the search box's edge: "
                         f"{', '.join(e['reoptimised_at_bounds'])}")
    return lines



def _target_lines(rep: dict) -> list[str]:
    lines = ["", "Targets"]
    for name, t in rep["targets"].items():
        state, worst = verdict(t)
        lines.append(f"  {name:<24s} within {t['tolerance']:g} {t['unit']}: {state} "
                     f"(worst {worst})")
        if "why" in t:
            lines.append(f"    why: {t['why']}")
    return lines
