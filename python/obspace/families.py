"""The obstacle families of docs/scenarios.md: motion, behavior and sensor obstacles.

Every draw takes seeds: the same seeds give the same samples as the command line's
``obspace sample --family F --instance-seed I --seed S --n N``.
"""

from . import _core

__all__ = ["names", "sample", "describe"]


def names():
    """The known family names: ['behavior', 'motion', 'sensor']."""
    return list(_core._family_names())


def sample(family, instance_seed, n, seed=1, t=None):
    """Position samples of one uncertain obstacle.

    family: 'motion', 'behavior' or 'sensor'.
    instance_seed: which obstacle of the family (its geometry and parameters).
    n: how many samples.
    seed: the draw's seed (stream "sample", as ``obspace sample`` draws).
    t: for moving families, the time [s] the samples describe (None: the family's own
       sampling time).

    Returns an (n, 2) float64 array of x, y rows [m]. Raises ValueError for an unknown family
    or a time the obstacle cannot serve.
    """
    return _core._family_sample(str(family), int(instance_seed), int(n), int(seed),
                                None if t is None else float(t))


def describe(family, instance_seed):
    """The instance's parameters as a dict (what ``obspace sample`` prints)."""
    return _core._family_describe(str(family), int(instance_seed))
