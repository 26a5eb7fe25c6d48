"""Reconstruction of the paper's unpublished aerodynamic model from its Tables 2-4.

Modules: :mod:`.targets` (the paper's table cells and their tolerances),
:mod:`.parameters` (the unknowns, their bands, sourced or labelled assumptions, the
discrete switches),
:mod:`.residuals` (model values of the cells for one model set), :mod:`.fit` (bounded
least squares), :mod:`.ensemble` (the fits within the paper's rounding of the best),
:mod:`.report`, :mod:`.files` (the shipped data files), :mod:`.landscape` (the Table 4
objective along gamma0) and :mod:`.study` (all of it together).
"""
from .fit import Fit, fit_all, fit_one
from .parameters import ALL_SWITCHES, Parametrisation, Switches
from .residuals import cell_values, residual_vector
from .study import Reconstruction, reconstruction_report, run_reconstruction, shipped_members
from .targets import Cell, paper_cells

__all__ = ["Fit", "fit_all", "fit_one", "ALL_SWITCHES", "Parametrisation", "Switches",
           "cell_values", "residual_vector", "Reconstruction", "reconstruction_report",
           "run_reconstruction", "shipped_members", "Cell", "paper_cells"]
