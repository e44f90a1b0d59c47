"""The observer seam of the particle runs: the MD measurement runs and the slab DSMC.

An *observer* sees the state of :func:`deltagas.md.run_steady` or :func:`deltagas.md.run_viscosity` after every
step, or of :meth:`deltagas.dsmc.slab.SlabDSMC.run` (and the runs built on it, e.g.
:func:`deltagas.dsmc.shear_wave`) after every ``stride``-th step (``observers=[...]``), and keeps whatever it
accumulates in the run's checkpoint, so that a resumed run continues it exactly.  The run calls, in this order:

* ``bind(run, tau)`` once, before anything runs or resumes: ``run`` exposes ``dt`` (the step), ``n_equil``,
  ``n_samples``, ``params`` (the run's parameters), ``kind``; ``tau`` is the run's collision time (the unit of
  ``--every`` and ``--equil``).  An observer whose ``parameters()`` is not None adds them to the run's
  checkpoint parameters (a resume with other observer settings is then refused, naming them).
* ``begin(engine, step)`` once per call, before the first step that call does: ``step`` steps are done
  (0 for a fresh run, the checkpoint's step for a resumed one).
* ``observe(engine, step, sampling)`` after every step: ``step`` steps are done, ``sampling`` says whether
  that step was a sampling step (after the equilibration).  Only the engine's public API may be used.  The
  slab DSMC advances many steps at a time: it stops at, and calls ``observe`` after, the steps that are
  multiples of the observer's ``stride`` (an attribute set by ``bind``; default 1, every step) only; its
  ``engine`` is a :class:`deltagas.dsmc.slab.SlabState` (positions along x, velocities, the box).
* ``close()`` when the call ends (also on an error or an interrupt).
* ``arrays()`` after every step of a run that writes checkpoints (the runner's snapshot, saved later),
  ``load_arrays(arrays)`` when it resumes one (the keys come back as written).  As for the run's own sample
  arrays: arrays written row by row (rows beyond the snapshot's step are rewritten after a resume) are handed
  over as they are; anything changed in place must be copied.

Observers never change the dynamics: a run with observers gives the same numbers as one without.  The slab
DSMC keeps no observer arrays in its checkpoints (its observers keep their state in files labelled by step,
as the trajectory does).
"""

from __future__ import annotations


class Observer:
    """Base class of the observers of the MD runs (every method may be left as is)."""

    #: key of the observer in checkpoints (``obs_<name>_...``) and in the run's parameters
    name = "observer"
    #: the slab DSMC calls ``observe`` after the multiples of this many steps (the MD: after every step)
    stride = 1

    def bind(self, run, tau: float) -> None:
        self.dt = float(run.dt)
        self.tau = float(tau)
        self.n_equil = int(run.n_equil)
        self.n_samples = int(run.n_samples)
        self.total = self.n_equil + self.n_samples
        self.run_kind = str(run.kind)
        self.run_parameters = dict(run.params)

    def parameters(self) -> dict | None:
        return None

    def begin(self, engine, step: int) -> None:
        pass

    def observe(self, engine, step: int, sampling: bool) -> None:
        pass

    def close(self) -> None:
        pass

    def arrays(self) -> dict:
        return {}

    def load_arrays(self, arrays: dict) -> None:
        pass


def attach(observers, run, tau) -> list:
    """Bind ``observers`` to ``run`` and add their parameters to ``run.params`` (before a resume reads the
    checkpoint).  Returns the list; names must be distinct."""
    obs = list(observers or ())
    names = [o.name for o in obs]
    if len(set(names)) != len(names):
        raise ValueError(f"observers must have distinct names, got {names}")
    for o in obs:
        o.bind(run, tau)
    own = {o.name: o.parameters() for o in obs if o.parameters() is not None}
    if own:
        run.params["observers"] = own
    return obs


def checkpoint_arrays(observers) -> dict:
    """The arrays of every observer, keyed ``obs_<name>_<key>``."""
    out = {}
    for o in observers:
        out.update({f"obs_{o.name}_{k}": v for k, v in o.arrays().items()})
    return out


def restore(observers, state: dict) -> None:
    """Hand every observer its arrays back from a checkpoint's state."""
    for o in observers:
        prefix = f"obs_{o.name}_"
        o.load_arrays({k[len(prefix):]: v for k, v in state.items() if k.startswith(prefix)})
