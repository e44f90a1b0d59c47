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
#: Systems of singular ODEs (the second-Sonine theory): a branch above a node at x_c that no regularity
#: condition fixes is started at most at this factor times x_c (docs/normal-solutions.md).
SYSTEM_WEAK_START = 3.0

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

def numerics_key() -> tuple:
    """Every tunable the normal solutions read, as a hashable key: the theory's caches include it, so that
    changing one of them after a first call gives new solutions, never a stale one."""
    return (DELTA_STAR_MIN, GRID_STEP, NODE_HALF_WIDTH, START_PERTURBATION, SYSTEM_WEAK_START, tuple(PAPER_STARTS),
            tuple(sorted((k, tuple(v)) for k, v in PAPER_INITIAL_VALUES.items())))


# --- verification of the collision integrals (verify/) ---------------------------------------------
#: Gauss-Legendre order used for the relative-speed and angular quadratures.
QUADRATURE_ORDER = 48
#: Monte Carlo samples per integral (verify-seed --method montecarlo --samples N).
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
#: Particles per replica of the homogeneous DSMC when none is given, and the fewest accepted.
DSMC_N = 100_000
DSMC_MIN_N = 100
#: Independent replicas (own random streams, run in parallel, one per thread) when none is given.
DSMC_REPLICAS = 2
#: One step of the homogeneous DSMC (the sampling interval), in mean free times at the current
#: temperature, and the largest accepted.
DSMC_DTAU = 0.2
DSMC_MAX_DTAU = 2.0
#: Candidates drawn and prefetched ahead of processing in the collision kernel (speed only, never results).
DSMC_BATCH = 64
#: Groups (replicas, cells) whose velocities take at most this many bytes are treated as cache-resident by the
#: collision kernel (vectorised random numbers, no prefetch); results do not depend on it.  2 MiB: the L2
#: cache of one core of the development machine.
DSMC_IN_CACHE_BYTES = 2**21
#: Kernel work per chunk, in collisions per replica (the unit of progress, interruption and checkpoints).
DSMC_CHUNK_COLLISIONS = 5_000_000
#: Seconds between periodic checkpoints of a run given a checkpoint path.
DSMC_CHECKPOINT_SECONDS = 120.0
#: Largest state (bytes, both buffers) a run may allocate (the machines have 24 GiB, shared).
DSMC_MAX_MEMORY = 12 * 2**30
#: Steady state: equilibration and production, each the larger of a number of mean free times and a
#: number of theoretical relaxation times of T; blocks per replica for the error bars.
DSMC_EQUIL_MFT = 30.0
DSMC_EQUIL_RELAX = 6.0
DSMC_RUN_MFT = 300.0
DSMC_RUN_RELAX = 32.0
DSMC_BLOCKS = 16
#: Homogeneous hydrodynamics ("relax"): run length and excluded transient, in mean free times.
DSMC_RELAX_MFT = 150.0
DSMC_TRANSIENT_MFT = 15.0
#: Homogeneous cooling state (Delta = 0): run length and transient, in mean free times.
DSMC_HCS_MFT = 80.0
DSMC_HCS_TRANSIENT = 30.0
#: Shear-wave viscosity: time step (mean free times), cell size (mean free paths), particles per cell,
#: wave amplitude (units of v0), replicas, and the fit window: start after DSMC_SHEAR_SKIP mean free
#: times, length DSMC_SHEAR_DECAYS theoretical decay times; waves imposed one after the other per replica.
DSMC_SHEAR_DT = 0.1
DSMC_SHEAR_CELL = 0.25
DSMC_SHEAR_PER_CELL = 40
DSMC_SHEAR_U0 = 0.2
DSMC_SHEAR_REPLICAS = 32
DSMC_SHEAR_SKIP = 5.0
DSMC_SHEAR_KICKS = 4
DSMC_SHEAR_DECAYS = 1.5
#: Limits of the inhomogeneous solver: largest time step (mean free times) and cell (mean free paths),
#: fewest particles per cell.
#: Heat-mode runs (deltagas.dsmc.heat): replicas (even: amplitudes of alternating sign), waves per
#: replica and kind, the amplitude A of delta T/T and delta n/n, the window (from DSMC_HEAT_SKIP mean free
#: times after a wave, DSMC_HEAT_DECAYS theoretical decay times of the heat mode; from 10 tau the kinetic transient
#: of the wave's start, exp(-(nu_kappa - z_T) t), is below 1 %: it biased method (a) from 5 tau by 2-4 %).  Method (b) (the heat flux
#: against the gradients, with the kinetic transient of the wave's start fitted) starts at DSMC_HEAT_FLUX_SKIP;
#: the plain regression without the transient (a cross-check) at DSMC_HEAT_PLAIN_SKIP, when the transient,
#: exp(-(nu_kappa - z_T) t), is below 1 %.
DSMC_HEAT_REPLICAS = 32
DSMC_HEAT_KICKS = 8
DSMC_HEAT_AMPLITUDE = 0.2
DSMC_HEAT_SKIP = 10.0
DSMC_HEAT_DECAYS = 2.5
DSMC_HEAT_FLUX_SKIP = 2.0
DSMC_HEAT_PLAIN_SKIP = 10.0
#: The k arms of the heat stars (k l).  A star takes the first arm whose smallest k is at least
#: DSMC_HEAT_CROSSOVER times the gap crossover k* = z_T / c_s (deltagas.dsmc.heat.heat_k_arm): below about
#: 1.2 k* the density waves' heat flux departs from the linear constitutive relation in the particles at the
#: amplitude DSMC_HEAT_AMPLITUDE (a non-linear effect, ~A^2), and the k extrapolation of kappa_bar follows it
#: (docs/dsmc.md, "The gap crossover").  Over k l = 0.15-0.3 the linear
#: (k l)^2 extrapolation leaves about three times the curvature bias of 0.1-0.2 (docs/dsmc.md, "The k arm").
DSMC_HEAT_K_ARMS = ((0.1, 0.15, 0.2), (0.15, 0.2, 0.3), (0.2, 0.3, 0.4))
DSMC_HEAT_CROSSOVER = 1.4
#: The default cell and time-step arms of deltagas.dsmc.heat (dx/l, dt/tau; base: middle k, smallest dx, dt).
DSMC_HEAT_CELLS = (0.25, 0.5, 1.0)
DSMC_HEAT_DTS = (0.1, 0.2, 0.4)
#: The gap of the heat mode (k = 0 runs): particles per replica, replicas (even), waves, amplitude of the
#: uniform temperature change, window (from DSMC_GAP_SKIP mean free times, over DSMC_GAP_DECAYS decay times 1/z_T).
DSMC_GAP_N = 5000
DSMC_GAP_REPLICAS = 16
DSMC_GAP_KICKS = 8
DSMC_GAP_AMPLITUDE = 0.1
DSMC_GAP_DECAYS = 2.5
DSMC_GAP_SKIP = 5.0
DSMC_MAX_DT = 1.0
DSMC_MAX_CELL = 2.0
DSMC_MIN_PER_CELL = 5
# (tunables of the DSMC solver go here)

# --- event-driven MD (deltagas.md) -----------------------------------------------------------------
#: The event-driven engine when none is asked for: "lists" (neighbour lists with a shell, Paul's bucketed
#: calendar, Morton-ordered storage), "cells" (cell lists and a tournament tree; the earlier engine, kept as
#: the benchmark baseline), or "auto": "cells" below the packing fraction MD_LISTS_MIN_PHI[d], "lists" at
#: and above it (deltagas.md.engine.default_engine).
MD_ENGINE = "auto"
#: Crossover packing fraction of "auto", by dimension: the lowest density where both engines were timed in
#: one run (benchmarks/md_throughput.py) and the lists engine, with its dilute shells, was the faster one
#: (1.15-1.23x at phi = 0.005 in d = 2, 1.72x at 0.02 in d = 3); below it, not measured, the cells engine
#: stays the default: docs/md.md, "Choice of engine".
MD_LISTS_MIN_PHI = {2: 0.005, 3: 0.02}
#: Neighbour-list radius r_list / sigma of the "lists" engine, by dimension, as (packing fraction, r_list)
#: points interpolated linearly in phi (constant outside): a particle leaves its shell (and rebuilds its
#: list) after moving (r_list - sigma) / 2 from where the list was built.  A larger shell trades shell exits
#: (the largest cost per collision) for longer lists; the values are the best of shell scans at
#: phi = 0.01-0.4 (d = 2; at phi = 0.2 quiet scans at N = 1e4, 1e5 and 1e6) and 0.05-0.45 (d = 3): the
#: best shell lists about 6-8 neighbours (d = 2) and 10-11 (d = 3) at every density.  The scans and the
#: profile: docs/md.md, "Performance", "Choice of engine" and "Dense shells".
MD_SHELL = {2: ((0.01, 12.0), (0.02, 10.0), (0.05, 6.0), (0.1, 4.0), (0.2, 3.0), (0.4, 2.0)),
            3: ((0.05, 3.0), (0.1, 2.3), (0.2, 2.0), (0.25, 1.75), (0.45, 1.45))}
#: Lead of a rebuilt list's shell centre along the particle's velocity, as a fraction of the shell's
#: half-width delta = (r_list - sigma) / 2, by dimension: the particle starts its shell that far behind the
#: centre and crosses up to (1 + lead) delta before it leaves, so there are fewer shell exits per
#: collision for the same lists (docs/md.md, "The shell centre ahead").
MD_SHELL_AHEAD = {2: 0.8, 3: 0.8}
#: Calendar of the "lists" engine: "buckets" (Paul's O(1) queue) or "tree" (the tournament tree, for
#: comparison); mean events per bucket and the time span of the bucket ring, in mean event times.  32
#: events per bucket (was 8): more events go straight into the current bucket's heap (cached) instead of
#: a bucket's linked list (a cache miss to link, another to move it into the heap); the same event
#: order, so the same trajectories; 1.06x (d = 3, N = 32 000) to 1.13x (d = 2, N = 1e6) faster, level at
#: d = 2, N = 1e4, about level from 24 to 128 (docs/md.md, "Performance").
MD_CALENDAR = "buckets"
MD_CALENDAR_EVENTS_PER_BUCKET = 32.0
MD_CALENDAR_HORIZON = 8.0
#: Software prefetch of the next events' records in the lists engine (a hint: changes no number): True,
#: False, or "auto": on when the engine's arrays exceed MD_PREFETCH_CACHE_FRACTION[d] of the last-level
#: cache (``deltagas._prefetch.last_level_cache_bytes``, from sysfs).  When they fit, the hints only cost
#: instructions; measured on a 16 MiB cache (docs/md.md, "Hints only where the arrays leave the cache"):
#: d = 2 without them 3-9 % faster up to 6 MiB (N = 3000 +8.6 %, 1e4 +3.5 %, 15 000 +3-4 %), level at
#: 8 MiB, with them 1.4x at 16 MiB; d = 3 without them 2-11 % faster up to 3 MiB (N = 2000 +10 %, 6912
#: +3-6 %), level at 4-5 MiB, with them 1.04-1.09x from 5 MiB and 1.2-1.3x at 14 MiB (N = 32 000).
MD_PREFETCH = "auto"
MD_PREFETCH_CACHE_FRACTION = {2: 0.4, 3: 0.25}
#: Smallest cell side of the MD cell lists, in units of sigma (>= 1: the 3^d neighbouring cells then hold
#: every possible collision partner).
MD_CELL_MIN = 1.0
#: Mean number of particles per cell, by dimension: dilute systems get cells larger than MD_CELL_MIN sigma
#: holding about this many particles (fewer crossings, more pair tests); 0 keeps cells of MD_CELL_MIN sigma.
MD_CELL_OCCUPANCY = {2: 1.0, 3: 0.0}
#: Overlap tolerance of the switchable overlap check, relative to sigma^2 (r^2 - sigma^2 >= -tol sigma^2).
MD_OVERLAP_TOL = 1e-9
#: Inelastic-collapse guard: MD_COLLAPSE_COUNT collisions of one particle in a row, each within
#: MD_COLLAPSE_TIME * sigma / v_rms of its previous one, stop the run with InelasticCollapseError.
MD_COLLAPSE_TIME = 1e-9
MD_COLLAPSE_COUNT = 100
#: Every this many events per particle all particles are streamed to the current time and the clock is
#: reset (bounds round-off growth), and the particles are renumbered in cell order (memory locality).
MD_RENORM_EVENTS_PER_PARTICLE = 50
MD_SORT_PARTICLES = True
#: Elastic collisions per particle that melt the initial lattice.
MD_MELT_COLLISIONS = 20
#: Measurement runs: equilibration (collisions per particle), samples, collisions per particle between
#: samples, blocks of the error analysis.
MD_EQUIL_COLLISIONS = 100
MD_SAMPLES = 1000
MD_SAMPLE_COLLISIONS = 1.0
MD_BLOCKS = 16
#: Viscosity from the transverse current: wave numbers k = 2 pi m / L (m in MD_VISC_MODES), run length in
#: decay times of the slowest mode, samples per decay time of the fastest, and the level of C(k,t)/C(k,0)
#: that ends the fit window.
MD_VISC_MODES = (1, 2, 3, 4)
MD_VISC_DECAYS = 100
#: Blocks of the viscosity error analysis (each block must span >= 8 decay times: MD_VISC_DECAYS / 8 at most).
MD_VISC_BLOCKS = 10
MD_VISC_SAMPLES_PER_DECAY = 20
MD_VISC_FIT_LEVEL = 0.2
#: Dense runs (deltagas.md.dense.run_dense), in mean collision times: equilibration, sampled duration,
#: sampling interval, blocks of the error analysis, the lag window of the Einstein-Helfand slopes and the
#: transverse-current modes sampled in the same run.
MD_DENSE_EQUIL = 100.0
MD_DENSE_DURATION = 4000.0
MD_DENSE_SAMPLE = 0.5
MD_DENSE_BLOCKS = 10
MD_DENSE_EH_WINDOW = (5.0, 20.0)
MD_DENSE_MODES = (1, 2, 3)
#: Shear response (deltagas.md.response.run_shear_response): amplitude of each imposed wave in thermal
#: speeds, its wave numbers k = 2 pi m / L, antithetic replica pairs, replica length in decay times of the
#: slowest mode, collision times between replica starts on the base trajectory, groups of replicas of
#: the error analysis.
MD_RESPONSE_AMPLITUDE = 0.2
MD_RESPONSE_MODES = (1, 2)
MD_RESPONSE_REPLICAS = 200
MD_RESPONSE_DECAYS = 2.0
MD_RESPONSE_SPACING = 10.0
MD_RESPONSE_BLOCKS = 10
# (tunables of the MD engine go here)

# ==== hydrodynamics (deltagas.hydro) ===============================================================
#: Largest identification uncertainty of a transport coefficient (scaled by the term it competes with,
#: docs/hydro.md) that the closure accepts; it fixes the Delta* (temperature) range of a hydro run.
HYDRO_CLOSURE_TOLERANCE = 1e-3
#: What the solver does where the local Delta* leaves that range: "error" (stop, naming the temperature)
#: or "warn" (warn once, use the continuation of the normal solutions).
HYDRO_OUT_OF_RANGE = "error"
#: Fraction of the SSP-RK3 stability limit used when time.dt = "auto" (<= 1; 0.5 keeps MUSCL TVD).
HYDRO_CFL = 0.5
#: Slope limiter of the MUSCL reconstruction: "mc", "vanleer", "minmod" or "none".
HYDRO_LIMITER = "mc"
#: Interface flux of the Euler part: "hllc" (resolves shear and contact waves) or "rusanov".
HYDRO_RIEMANN = "hllc"
#: Halvings of the time step tried when a stage would make n or T non-positive (automatic steps only).
HYDRO_POSITIVITY_RETRIES = 3
#: Steps between checkpoints of `deltagas hydro run`.
HYDRO_CHECKPOINT_EVERY = 1000
#: k grid of `deltagas modes` (in 1/l, l = 1/(n sigma^(d-1))): from 1e-4 to HYDRO_MODES_K_MAX.
HYDRO_MODES_K_MAX = 1.0
HYDRO_MODES_NK = 200
#: alpha grid of the linear-stability verdict (`deltagas modes --scan`).
HYDRO_STABILITY_ALPHAS = (0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.99, 1.0)
# ==== end of hydrodynamics =========================================================================
