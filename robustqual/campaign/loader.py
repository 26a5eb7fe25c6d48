"""Reading a campaign file: TOML -> validated tables -> one frozen :class:`Campaign`.

Every table is validated against :data:`~robustqual.campaign.schema.SCHEMA`: unknown
tables or keys, wrong types, inverted bounds, unknown model names and bad dispersions
raise :class:`~robustqual.config.ConfigError` naming the file, the table and the key.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..config import ConfigError, Option, check_table, did_you_mean, load_toml
from ..flighttest.day_atmosphere import NOMINALS
from ..flighttest.inputs import input_names
from ..uq.distributions import DISTRIBUTIONS, TABLE_KINDS, Dispersion
from .schema import (NAME_PATTERN, RANGE_TABLES, SCHEMA, TABLES, check_run_settings,
                     dispersion_problem)
from .sections import Campaign, Correlations, DispersionEntry, build_sections

__all__ = ["load_campaign"]


def _check_layout(raw: dict, path: Path):
    """Known tables only, each a table; ``[earth.bounds]`` a table too."""
    unknown = [k for k in raw if k not in TABLES]
    if unknown:
        raise ConfigError(f"{path}: unknown table [{unknown[0]}]"
                          f"{did_you_mean(unknown[0], TABLES)}; the tables a campaign may "
                          f"hold are {sorted(TABLES)}")
    for k, v in raw.items():
        if not isinstance(v, dict):
            raise ConfigError(f"{path}: {k} = {v!r}: expected a table [{k}]")
    if "earth" in raw and "bounds" in raw["earth"] and not isinstance(raw["earth"]["bounds"],
                                                                       dict):
        raise ConfigError(f"{path} [earth]: bounds = {raw['earth']['bounds']!r}: expected a "
                          "table [earth.bounds]")


def _schema_tables(raw: dict, path: Path) -> dict:
    """Every schema table validated, defaults filled in; ranges increasing."""
    out = {}
    for table, schema in SCHEMA.items():
        if "." in table:
            parent, child = table.split(".")
            data = raw.get(parent, {}).get(child, {})
        else:
            data = dict(raw.get(table, {}))
            if table == "earth":
                data.pop("bounds", None)
        if not isinstance(data, dict):
            raise ConfigError(f"{path}: [{table}] must be a table")
        out[table] = check_table(data, schema, f"{path} [{table}]")
    for table in RANGE_TABLES:
        for key, val in out[table].items():
            if isinstance(val, list) and len(val) == 2 and not val[0] < val[1]:
                raise ConfigError(f"{path} [{table}] {key} = {val}: expected lower < upper")
    return out


def _dispersions(tables, path) -> tuple:
    """Validate ``[dispersions.<name>]`` tables (distribution and its parameters)."""
    out = []
    if not isinstance(tables, dict):
        raise ConfigError(f"{path}: [dispersions] must hold tables [dispersions.<name>]")
    for name, t in tables.items():
        where = f"{path} [dispersions.{name}]"
        if name not in input_names():
            raise ConfigError(f"{where}: unknown uncertain input {name!r}; expected one of "
                              f"{list(input_names())}")
        if not isinstance(t, dict) or "distribution" not in t:
            raise ConfigError(f"{where}: missing key 'distribution' (one of "
                              f"{sorted(DISTRIBUTIONS)})")
        kind = t["distribution"]
        if kind not in DISTRIBUTIONS:
            raise ConfigError(f"{where}: distribution = {kind!r}: expected one of "
                              f"{sorted(DISTRIBUTIONS)}")
        ptype = list if kind in TABLE_KINDS else float
        schema = [Option("distribution", str), Option("source", str, "campaign file")] + [
            Option(p, ptype) for p in DISTRIBUTIONS[kind]]
        vals = check_table(t, schema, where)
        params = {p: vals[p] for p in DISTRIBUTIONS[kind]}
        bad = dispersion_problem(name, params)
        if bad:
            raise ConfigError(f"{where}: {bad}")
        try:
            Dispersion(name, kind, params)
        except ValueError as exc:
            raise ConfigError(f"{where}: {exc}") from None
        out.append(DispersionEntry(name, kind, params, vals["source"]))
    return tuple(out)


def _correlations(corr: dict, path) -> Correlations:
    if set(corr) - {"pairs"}:
        raise ConfigError(f"{path} [correlations]: unknown key "
                          f"{sorted(set(corr) - {'pairs'})[0]!r}; expected 'pairs'")
    pairs = corr.get("pairs", [])
    for pr in pairs:
        if not (isinstance(pr, list) and len(pr) == 3 and isinstance(pr[0], str)
                and isinstance(pr[1], str) and isinstance(pr[2], (int, float))
                and -1 < pr[2] < 1):
            raise ConfigError(f"{path} [correlations] pairs: {pr!r}: expected "
                              "[name, name, r] with -1 < r < 1")
    _check_correlation_matrix(pairs, path)
    return Correlations(tuple(tuple(pr) for pr in pairs))


def _check_riskmap_replicates(rm: dict, path):
    """QMC common samples of the risk map come as equal replicates (Sobol': 2^k each)."""
    if rm["sampling"] == "montecarlo":
        return
    n, r = rm["n_samples"], rm["replicates"]
    m = n // r
    if n % r or (rm["sampling"] == "sobol" and (m < 2 or m & (m - 1))):
        need = "a power of two >= 2 times replicates" if rm["sampling"] == "sobol" else \
            "a multiple of replicates"
        raise ConfigError(f"{path} [riskmap] n_samples = {n}: expected {need} ({r}) for "
                          f"sampling = {rm['sampling']!r}")


def _atmosphere(values: dict, raw: dict, path: Path):
    """``[atmosphere]``: explicit sigmas come with their source; a profile path is read
    relative to the campaign file and must exist."""
    a, given = values["atmosphere"], raw.get("atmosphere", {})
    where = f"{path} [atmosphere]"
    if a["variability"] == "explicit":
        for key in ("density_sigma_pct", "temperature_sigma_K", "source"):
            if key not in given or given[key] == "":
                raise ConfigError(f"{where}: variability = 'explicit' needs {key!r}")
        if isinstance(a["density_temperature_correlation"], str):
            raise ConfigError(f"{where}: density_temperature_correlation = "
                              f"{a['density_temperature_correlation']!r}: with explicit "
                              "sigmas, expected a number in (-1, 1)")
    if a["nominal"] not in NOMINALS:
        p = Path(a["nominal"])
        p = p if p.is_absolute() else path.parent / p
        if not p.is_file():
            raise ConfigError(f"{where}: nominal = {a['nominal']!r}: no such profile file "
                              f"({p})")
        a["nominal"] = str(p)


def _check_epistemic(values: dict, raw: dict, path: Path):
    """``[epistemic]``: a prior needs a curve (which always holds both readings, so that
    it has two points at least)."""
    e, given = values["epistemic"], raw.get("epistemic", {})
    where = f"{path} [epistemic]"
    if not e["scale_factors"] and "scale_prior" in given:
        raise ConfigError(f"{where} scale_prior = {e['scale_prior']!r}: there is no "
                          "scale curve (scale_factors is empty or missing); expected "
                          "scale_factors with it, or no scale_prior")


def _check_correlation_matrix(pairs, path):
    """No self or repeated pair, and a positive definite matrix (the inputs not named in a
    pair are independent, so the matrix of the named ones decides)."""
    names, seen = [], set()
    for a, b, _ in pairs:
        key = frozenset((a, b))
        if a == b or key in seen:
            what = "correlates an input with itself" if a == b else "repeats a pair"
            raise ConfigError(f"{path} [correlations] pairs: [{a!r}, {b!r}, ...] {what}; "
                              "expected each pair of different inputs once")
        seen.add(key)
        names += [x for x in (a, b) if x not in names]
    R = np.eye(len(names))
    for a, b, r in pairs:
        R[names.index(a), names.index(b)] = R[names.index(b), names.index(a)] = r
    low = np.linalg.eigvalsh(R)[0] if names else 1.0
    if low <= 1e-10:
        raise ConfigError(f"{path} [correlations] pairs: the correlation matrix of {names} is "
                          f"not positive definite (smallest eigenvalue {low:.3g}); expected "
                          "correlations that can hold together")


def _check_ensemble(values: dict, path):
    """``[epistemic]``: the primary pair is a member; weights one per member, summing
    to 1; ``[robust] model_objective = "mixture"`` needs them."""
    e, where = values["epistemic"], f"{path} [epistemic]"
    primary = (values["campaign"]["model_set"], values["uncertainty"]["load_model"])
    pairs = [(ms, lm) for ms in (e["model_sets"] or [primary[0]])
             for lm in (e["load_models"] or [primary[1]])]
    names = ", ".join(f"{ms}/{lm}" for ms, lm in pairs)
    if primary not in pairs:
        raise ConfigError(f"{where}: the primary pair {primary[0]}/{primary[1]} ([campaign] "
                          "model_set, [uncertainty] load_model) is not among the members "
                          f"({names}); expected model_sets and load_models that include it")
    w = e["weights"]
    if w and len(w) != len(pairs):
        raise ConfigError(f"{where} weights = {w!r}: expected {len(pairs)} weights, one per "
                          f"(model_set, load_model) pair in this order: {names}")
    if w and abs(sum(w) - 1.0) > 1e-9:
        raise ConfigError(f"{where} weights = {w!r}: expected weights summing to 1 "
                          f"(they sum to {sum(w)!r}); pairs in order: {names}")
    objective = values["robust"]["model_objective"]
    if objective not in ("first_model", "headline") and len(pairs) < 2:
        raise ConfigError(f"{path} [robust] model_objective = {objective!r}: the ensemble has "
                          f"one member ({names}); expected [epistemic] load_models or "
                          "model_sets naming at least two (model_set, load_model) pairs, "
                          "or model_objective = 'first_model'")
    if objective == "mixture" and not w and e["weighting"] == "none":
        raise ConfigError(f"{path} [robust] model_objective = 'mixture': expected "
                          "[epistemic] weights (one per pair: " + names + ") or weighting = "
                          "'flights' (weighting = 'none' gives none)")


def _default_name(path: Path) -> str:
    """A campaign without ``[campaign] name`` is named after its file (``x.toml``: ``x``),
    so that two such files do not share one output folder; a stem that is no valid name
    gives the schema's default."""
    stem = path.stem
    ok = NAME_PATTERN.fullmatch(stem) is not None and stem not in (".", "..")
    return stem if ok else next(o.default for o in SCHEMA["campaign"] if o.name == "name")


def load_campaign(path=None) -> Campaign:
    """Read and validate a campaign file (``None``: every table at its defaults).

    Returns
    -------
    Campaign
        Every table, validated, defaults filled in.

    Raises
    ------
    ConfigError
        Naming the file, table and key of the first problem.
    """
    if path is None:
        path, raw, text = Path("<defaults>"), {}, ""
    else:
        path = Path(path)
        raw = load_toml(path)
        if not raw:
            raise ConfigError(f"{path}: the campaign file is empty (no table); a campaign "
                              "needs at least one table, e.g. [campaign] and [uncertainty] "
                              "(see the README)")
        text = path.read_text()
    _check_layout(raw, path)
    values = _schema_tables(raw, path)
    if "name" not in raw.get("campaign", {}) and text:
        values["campaign"]["name"] = _default_name(path)
    _atmosphere(values, raw, path)
    dispersions = _dispersions(raw.get("dispersions", {}), path)
    correlations = _correlations(raw.get("correlations", {}), path)
    u = values["uncertainty"]
    _check_riskmap_replicates(values["riskmap"], path)
    _check_epistemic(values, raw, path)
    _check_ensemble(values, path)
    check_run_settings(u, correlations.pairs, str(path))
    c = Campaign(str(path), text, tuple(sorted(raw)), **build_sections(values),
                 dispersions=dispersions, correlations=correlations)
    if "method" not in raw.get("uncertainty", {}):
        from .resolve import with_default_method     # resolve reads the built campaign
        c = with_default_method(c)
        check_run_settings({**u, "method": c.uncertainty.method}, correlations.pairs,
                           str(path))
    return c
