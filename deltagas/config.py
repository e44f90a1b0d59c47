"""Tunables of deltagas, in one place.

Every numerical choice that is not physics lives here, so that a user can see (and change) what the
defaults are.  Functions take these values as keyword defaults; changing a module attribute at run time
affects later calls.
"""

from __future__ import annotations

#: Formula set used when a function is called without ``formulas=``.  ``"verified"`` are the closed forms
#: checked against an independent evaluation of the collision integrals (``deltagas.verify``);
#: ``"seed"`` are the closed forms exactly as printed in the seed paper.
DEFAULT_FORMULAS = "verified"
FORMULA_SETS = ("verified", "seed")

#: Supported dimensions (the formulas are written for general d; d = 2 and 3 are tested).
SUPPORTED_DIMS = (2, 3)

# --- normal solutions of the singular ODEs (normal.py) ---------------------------------------------
#: Upper end of the Delta* range on which normal solutions are built (the seed starts trajectories at 10).
DELTA_STAR_MAX = 10.0
#: Smallest Delta* at which the regular (homogeneous-cooling) branch is started.
DELTA_STAR_MIN = 1e-7
#: Grid spacing in s = ln(Delta*) of the ODE integrator (halved twice for Richardson extrapolation).
GRID_STEP = 2e-3
#: Half width, in s = ln(Delta*), of the window around a singular point bridged by a local polynomial.
NODE_HALF_WIDTH = 2e-4
#: Relative size of the start-value perturbations used to measure the identification uncertainty of a
#: branch that no regularity condition fixes (the perturbation is this times max(1, |y|)).
START_PERTURBATION = 1.0

# --- the seed's identification procedure (method="paper") ------------------------------------------
#: Starting points Delta*_0 used by the seed (Sec. 3): 0.005 (left of the steady state) and 10 (right).
PAPER_STARTS = (0.005, 10.0)
#: Initial values tried at each start, per coefficient (the seed quotes eta(10) = 0, 100 and eta(0.005) = 10).
PAPER_INITIAL_VALUES = {
    "a2": (-0.5, 0.0, 0.5, 16.0),
    "eta": (0.0, 1.0, 10.0, 100.0),
    "kappa": (0.0, 1.0, 10.0, 100.0),
    "mu": (-10.0, 0.0, 1.0, 10.0),
    "b2": (-10.0, 0.0, 1.0, 10.0),
}

# --- verification of the collision integrals (verify/) ---------------------------------------------
#: Gauss-Legendre order used for the relative-speed and angular quadratures.
QUADRATURE_ORDER = 48
#: Monte Carlo samples per integral (verify-seed --mc).
MC_SAMPLES = 400_000
#: A printed formula is flagged when it differs from the independent value by more than
#: VERIFY_SIGMAS error bars (and by more than VERIFY_ABS_FLOOR in absolute terms).
VERIFY_SIGMAS = 5.0
VERIFY_ABS_FLOOR = 1e-9

# --- figures (figures.py) --------------------------------------------------------------------------
#: Delta* range of the coefficient-versus-Delta* figures (Figs. 1-5).
FIGURE_DELTA_STAR_MAX = 0.2
#: Delta* range of Fig. 2 (trajectories), wider to show where they stop converging (the seed: ~0.2).
FIGURE2_DELTA_STAR_MAX = 0.3
#: Restitution coefficients of Figs. 1-5, with their styles (seed captions).
FIGURE_ALPHAS = (0.8, 0.9)
#: Grid of alpha for the steady-state figures (Figs. 6-9).
STEADY_ALPHA_GRID = 61

# --- DSMC (deltagas.dsmc) ---------------------------------------------------------------------------
# (tunables of the DSMC solver go here)

# --- event-driven MD (deltagas.md) -----------------------------------------------------------------
# (tunables of the MD engine go here)
