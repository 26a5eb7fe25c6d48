"""Report pages of figures: load bands, response distributions, Sobol indices, the robust
comparison, convergence.  Each takes a :class:`~robustqual.report.run_folder.RunFolder`
and returns one figure."""
from __future__ import annotations

import textwrap

import numpy as np

from ..flighttest.spec import INDEPENDENT_ROLES
from ..studies.responses import RESPONSE_LABELS, RESPONSES
from ..uq.exceedance import wilson
from ..uq.rqmc import replicate_estimates, student_t_interval
from .layout import page, table

__all__ = ["load_bands_page", "responses_page", "sobol_page", "robust_page",
           "convergence_page"]


def load_bands_page(run):
    """Page 3: Earth load percentiles against the Mars reference after full inflation."""
    bands, s = run.bands, run.summary

    def draw(fig):
        ax = fig.add_axes([0.08, 0.17, 0.86, 0.7])
        t = bands.tau_s
        ax.fill_between(t, bands.earth_p05 / 1e3, bands.earth_p95 / 1e3, alpha=0.2,
                        color="C1", label="Earth 5-95 %")
        ax.fill_between(t, bands.earth_p25 / 1e3, bands.earth_p75 / 1e3, alpha=0.35,
                        color="C1", label="Earth 25-75 %")
        ax.plot(t, bands.earth_p50 / 1e3, color="C1", label="Earth median")
        if s["reference"] == "paired":
            ax.fill_between(t, bands.mars_p05 / 1e3, bands.mars_p95 / 1e3, alpha=0.15,
                            color="C0", label="Mars 5-95 %")
        ax.plot(t, bands.mars_p50 / 1e3, color="C0", lw=2, label="Mars (median)")
        ax.set_xlabel("time since full inflation [s]")
        ax.set_ylabel("riser load [kN]")
        ax.grid(alpha=0.3)
        ax.legend()
    return page("Load histories after full inflation", "Percentiles of the riser load on "
                "Earth over 200 independent samples, against the Mars reference, from full "
                "inflation to Mach 1.5 and beyond (a band thins out as trajectories reach "
                "Mach 1.5).", draw)


def _independent(run):
    return run.samples.role.isin(INDEPENDENT_ROLES)


#: The responses page's axes span the central share of the samples (and the band): a
#: heavy tail (a time to Mach 1.5 of +43,000 %) would squeeze the rest into one bin. [-]
VIEW_QUANTILES = (0.005, 0.995)


def _view(y, band: float) -> tuple:
    """The x range of a response's axes: its central 99 % and the band, widened by 5 %."""
    if not y.size:
        return -2 * band, 2 * band
    lo, hi = np.quantile(y, VIEW_QUANTILES)
    lo, hi = min(lo, -1.5 * band), max(hi, 1.5 * band)
    pad = 0.05 * (hi - lo)
    return float(lo - pad), float(hi + pad)


def responses_page(run):
    """Page 4: histograms and empirical CDFs of each response with the band."""
    s, band = run.summary, run.summary["band_pct"]

    def draw(fig):
        ok = _independent(run)
        for i, (k, lab) in enumerate(RESPONSE_LABELS.items()):
            y = run.samples.loc[ok, k].dropna().to_numpy()
            lo, hi = _view(y, band)
            inside = (y >= lo) & (y <= hi)
            ax = fig.add_subplot(2, 3, i + 1)
            ax.hist(y[inside], bins=50, range=(lo, hi), color="C0", alpha=0.8)
            ax.set_ylabel("samples")
            if not inside.all():
                ax.set_title(f"{int((~inside).sum()):,} of {y.size:,} beyond the axis "
                             f"({y.min():,.0f} to {y.max():,.0f} %)", fontsize=8)
            ax2 = fig.add_subplot(2, 3, i + 4)
            ys = np.sort(y)
            ax2.plot(ys, np.arange(1, ys.size + 1) / ys.size)
            ax2.set_ylabel("cumulative probability [-]")
            for a in (ax, ax2):
                for b in (-band, band):
                    a.axvline(b, color="C3", ls="--")
                a.set_xlim(lo, hi)
                a.set_xlabel(f"{lab} [%]")
                a.grid(alpha=0.3)
        fig.subplots_adjust(top=0.88, bottom=0.16, hspace=0.35, wspace=0.3)
    return page("Responses", f"Histograms (top) and empirical CDFs (bottom) of the three "
                f"responses over the independent samples; dashed lines: the ±{s['band_pct']:g}"
                " % band. Each axis spans the central 99 % of the samples and the band; a "
                "title counts the samples beyond it.", draw)


def _nan(v):
    return np.nan if v is None else v


def _sobol_axis(ax, k, e):
    rows = e.get("pce") or e.get("saltelli")
    names = [r["input"] for r in rows]
    x = np.arange(len(names))
    if e.get("saltelli"):
        st = [_nan(r["ST"]) for r in e["saltelli"]]
        ce = [_nan(r["ST_conf"]) for r in e["saltelli"]]
        ax.bar(x - 0.2, st, 0.4, yerr=ce, capsize=3, label="Saltelli ST ± interval")
    if e.get("pce"):
        ax.bar(x + 0.2, [_nan(r["ST"]) for r in e["pce"]], 0.4, label="PCE ST")
    ax.set_xticks(x, names, rotation=45, ha="right", rotation_mode="anchor")
    ax.set_ylabel("total Sobol index [-]")


#: A half-width of a total index above which its axis says that the intervals rank nothing
#: (an index lies in [0, 1]; a half-width of 0.5 spans most of it). [-]
WIDE_INTERVAL = 0.5


def _widest(e) -> float:
    """The largest finite Saltelli half-width of an axis's total indices (0 without)."""
    w = [r.get("ST_conf") for r in e.get("saltelli") or [] if isinstance(r, dict)]
    return max([x for x in w if x is not None and np.isfinite(x)], default=0.0)


def _ends(e) -> list:
    """Every index of an axis less and plus its interval half-width (finite ones)."""
    out = []
    for key, v, c in (("saltelli", "ST", "ST_conf"), ("pce", "ST", ""),
                      ("shapley", "Sh", "Sh_conf")):
        for r in e.get(key) or []:
            if isinstance(r, dict):
                x, h = r.get(v) or 0.0, r.get(c) or 0.0
                out += [t for t in (x - h, x + h) if np.isfinite(t)]
    return out


def _bottom(e) -> float:
    """The lowest index minus its half-width, or 0 when none is below (an estimator's
    noise can take an index below 0)."""
    return min(_ends(e) + [0.0])


def _top(e) -> float:
    """The highest index plus its interval half-width of an axis (0 without any)."""
    return max(_ends(e) + [0.0])


def _shapley_axis(ax, k, e):
    names = [r["input"] for r in e["shapley"]]
    x = np.arange(len(names))
    ax.bar(x, [_nan(r["Sh"]) for r in e["shapley"]], 0.6,
           yerr=[_nan(r["Sh_conf"]) for r in e["shapley"]], capsize=3,
           label="Shapley effect ± interval")
    ax.set_xticks(x, names, rotation=45, ha="right", rotation_mode="anchor")
    ax.set_ylabel("Shapley effect (share of the variance) [-]")


def _indices_axis(ax, k, e):
    if e.get("degenerate"):
        ax.text(0.5, 0.5, "\n".join(textwrap.wrap(e["degenerate"], 30)), ha="center",
                va="center", fontsize=8, transform=ax.transAxes)
        ax.set_axis_off()
        return
    if not (e.get("pce") or e.get("saltelli") or e.get("shapley")):
        ax.text(0.5, 0.5, "no indices", ha="center", transform=ax.transAxes)
        ax.set_axis_off()
        return
    (_shapley_axis if e.get("shapley") else _sobol_axis)(ax, k, e)
    wide = _widest(e)
    ax.set_title(RESPONSE_LABELS[k] + (f"\nSaltelli's intervals up to ±{wide:.1f}: they "
                                       "rank nothing" if wide > WIDE_INTERVAL else ""),
                 fontsize=10 if wide <= WIDE_INTERVAL else 8.5)
    ax.set_ylim(1.05 * _bottom(e), max(1.05, 1.05 * _top(e)))   # no interval cut off
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=8)


def sobol_page(run):
    """Page 6: total Sobol indices from both estimators, or Shapley effects."""
    s = run.summary
    shapley = s.get("sensitivity_method") == "shapley"

    def draw(fig):
        for i, k in enumerate(RESPONSES):
            _indices_axis(fig.add_subplot(1, 3, i + 1), k, s["sensitivity"].get(k, {}))
        fig.subplots_adjust(top=0.85, bottom=0.31, wspace=0.3)   # room for the rotated labels
    how = ("Shapley effects of each response (Owen 2014; shares of its variance, with "
           f"{run.conf_label} central-limit intervals), because the inputs are correlated "
           "and Sobol' indices would credit an input with its partner's effect."
           if shapley else
           "Total Sobol indices of each response: Saltelli's estimator (SALib, bootstrap "
           f"{run.conf_label} intervals) next to the polynomial-chaos estimate (Legendre "
           "basis, least squares).")
    return page("Which uncertainties drive the risk", f"{how} Mars reference: "
                f"{s['reference']}; with a paired reference what the planets share cancels. "
                "A response without variation gets no indices.", draw)


def _robust_bars(ax2, robust):
    ev = [r for r in robust["out_of_sample"] if "|d|" in r["event"] or r["response"] == "all"]
    labels = sorted({(r["response"], r["event"]) for r in ev},
                    key=lambda t: RESPONSES.index(t[0]) if t[0] in RESPONSES else 9)
    x = np.arange(len(labels))
    for j, name in enumerate(("robust", "deterministic")):
        rr = {(r["response"], r["event"]): r for r in ev if r["design"] == name}
        p = np.array([_nan(rr[lb]["p"]) for lb in labels], float)
        # clipped at 0: at p = 0 or 1 an interval end can pass p by a rounding error
        lo = np.maximum(p - np.array([_nan(rr[lb]["wilson_lo"]) for lb in labels], float), 0.0)
        hi = np.maximum(np.array([_nan(rr[lb]["wilson_hi"]) for lb in labels], float) - p, 0.0)
        ax2.bar(x + (j - 0.5) * 0.35, p, 0.35, yerr=[lo, hi], capsize=3, label=name)
    ax2.set_xticks(x, [f"{RESPONSE_LABELS.get(a, 'all three')}\n{b}" for a, b in labels],
                   fontsize=8)
    ax2.set_ylabel("probability [-]")
    ax2.legend()
    ax2.grid(alpha=0.3, axis="y")


def robust_page(run):
    """Page 7: the robust against the deterministic optimum (None without a robust stage)."""
    robust = run.robust
    if not robust:
        return None
    if robust.get("status", "converged") != "converged":
        return page("Robust against deterministic optimum", f"The robust optimization "
                    f"ended {robust['status']}: {robust['message']}. No comparison is drawn.",
                    lambda fig: None)

    def draw(fig):
        ax = fig.add_axes([0.05, 0.55, 0.9, 0.3])
        rows = []
        for name in ("robust", "deterministic"):
            dd = robust[f"{name}_design"]
            rows.append([name, f"{dd['vehicle_mass_kg']:,.1f}", f"{dd['altitude_m']:,.0f}",
                         f"{dd['flight_path_angle_deg']:.2f}"])
        table(ax, rows, ["design", "m_v [kg]", "h0 [m]", "gamma0 [deg]"],
              [0.25, 0.25, 0.25, 0.25], fontsize=10)
        _robust_bars(fig.add_axes([0.1, 0.14, 0.8, 0.35]), robust)
    f = robust["formulation"]
    return page("Robust against deterministic optimum", f"Designs and their "
                f"probabilities on {robust['n_check']} fresh samples (95 % Wilson "
                f"intervals). The robust design {FORMULATION_WORDS.get(f, f)} ([robust] "
                f"formulation = {f}) on {robust['n_common_samples']} common samples.", draw)


#: What each robust formulation asks of the design, in words.
FORMULATION_WORDS = {
    "max_p_all": "maximizes the probability that all three responses land within the band",
    "min_p_peak": "minimizes the probability that the peak load misses the band, with a cap "
                  "on that of the time to Mach 1.5",
    "mean_std": "minimizes the load error's mean plus k standard deviations, its mean "
                "peak load at the Mars value"}


def _running_replicates(run, hit, rep):
    """Running estimate over the replicates (in order) and its Student-t interval."""
    R = int(rep.max()) + 1
    x, p, lo, hi = [], [], [], []
    for r in range(2, R + 1):
        keep = rep < r
        means, _ = replicate_estimates(hit[keep], rep[keep])
        m, a, b, _ = student_t_interval(means, run.summary.get("conf", 0.95))
        x.append(int(keep.sum()))
        p.append(m)
        lo.append(max(a, 0.0))
        hi.append(min(b, 1.0))
    return np.array(x), np.array(p), np.array(lo), np.array(hi)


def _running(run, band):
    ok = _independent(run).to_numpy()
    Y = run.samples.loc[ok, list(RESPONSES)].to_numpy()
    good = np.all(np.isfinite(Y), axis=1)
    rep = run.samples.loc[ok, "replicate"].to_numpy() if "replicate" in run.samples else None
    if rep is not None and rep.size and rep.min() >= 0 and rep.max() >= 1:
        with np.errstate(invalid="ignore"):
            hit = np.where(good, np.all(np.abs(Y) <= band, axis=1), np.nan)
        return _running_replicates(run, hit, rep) + ("Student-t interval across replicates",)
    hit = np.all(np.abs(Y[good]) <= band, axis=1)
    n = np.arange(1, hit.size + 1)
    lo, hi = wilson(np.cumsum(hit), n, run.summary.get("conf", 0.95))
    return n, np.cumsum(hit) / n, lo, hi, "Wilson interval"


def convergence_page(run):
    """Page 8: running estimate of P(all within) and its interval."""
    band = run.summary["band_pct"]
    n, p, lo, hi, what = _running(run, band)

    def draw(fig):
        ax = fig.add_axes([0.08, 0.17, 0.86, 0.7])
        ax.fill_between(n, lo, hi, alpha=0.3, label=f"{run.conf_label} {what}")
        ax.plot(n, p, label="running estimate")
        ax.set_xscale("log")
        ax.set_xlabel("number of samples [-]")
        ax.set_ylabel("P(all within band) [-]")
        ax.grid(alpha=0.3)
        ax.legend()
    return page("Convergence with sample size", "Running estimate of P(all three "
                f"responses within the band) and its {run.conf_label} {what} as samples "
                "accumulate (in draw order; for a replicated design, replicate by "
                "replicate).", draw)
