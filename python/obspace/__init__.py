"""obspace: probabilistic obstacle spaces from a few samples, for motion planning.

A probabilistic obstacle space is a union of convex parts that holds a chosen share alpha of an
uncertain obstacle's position distribution, built from samples of the obstacle's position.
NumPy arrays go in and out; every bad input raises ValueError with the command line's one-line
message, and a missing file raises FileNotFoundError.

    import numpy as np, obspace
    samples = obspace.families.sample("sensor", instance_seed=3, n=100, seed=1)
    space = obspace.generate(samples, 0.9, method="ilp")
    space.area, space.parts, space.contains(np.array([[0.0, 0.0]]))

``import obspace`` loads no LibTorch: the learned generator (method "nn", or multi with base nn)
loads it on its first use, and so does the first ``Scene``. docs/python.md has a full example.
"""

import json as _json

from . import _core
from . import families
from ._core import Certificate, Field, Space

__version__ = _core.__version__
__all__ = ["Space", "Certificate", "Field", "Scene", "generate", "generate_batch", "certify",
           "methods", "method_options", "models", "configure_torch", "configure_ompl_output", "families", "__version__"]


def _text(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _options(options):
    return {str(k): _text(v) for k, v in options.items()}


def _uses_nn(method, options):
    return (method == "nn" or str(method).endswith("-nn")
            or str(options.get("base", "")) == "nn")


def _load_nn():
    """Imports the learned generator (LibTorch) once; nn is registered from then on."""
    from . import _nn  # noqa: F401  (registers nn in the generator registry)
    return _nn


def generate(samples, alpha, method="ilp", **options):
    """generate(samples, alpha, method="ilp", **options) -> Space

    The obstacle space of one set of samples at confidence alpha.

    samples: (n, 2) array of x, y positions [m]; at least 10 rows, finite, not identical or
             collinear.
    alpha:   the share of the distribution the space is meant to hold, in (0, 1).
    method:  a generator of ``methods()``: "ilp" (the paper's heuristic), "expert", "bb",
             "optimal", "gauss", "tolerance", "hotelling", "multi", "nn" (learned; give
             family="motion"|"behavior"|"sensor" or model=PATH) ...
    options: the method's own options (``method_options(method)``), e.g. grid=128 for ilp;
             an option the method does not read is a ValueError naming the method.

    Returns a Space: .parts (list of (k, 2) vertex arrays), .area, .contains(points),
    .distance(points), .identity (what made it). Deterministic: the same samples, alpha and
    options give the same space. Releases the GIL while it works.
    """
    if _uses_nn(method, options):
        _load_nn()
    return _core._generate(samples, float(alpha), str(method), _options(options))


def generate_batch(samples, alphas, method="ilp", **options):
    """generate_batch(samples, alphas, method="ilp", **options) -> list of Space

    The spaces of many obstacles at once: samples is a list of (n_i, 2) arrays, alphas one
    number for all or one per set. nn runs them as one batched forward pass per set size and
    alpha (much faster than one call each); other methods run one after the other. The GIL is
    released for the whole batch.
    """
    samples = list(samples)
    try:
        alphas = [float(a) for a in alphas]
    except TypeError:
        alphas = [float(alphas)] * len(samples)
    if _uses_nn(method, options):
        _load_nn()
    return _core._generate_batch(samples, alphas, str(method), _options(options))


def certify(method, family, alphas=(0.8, 0.9, 0.95), delta=0.05, *, samples=100,
            rule="conditional", confidence_delta=0.05, calibration=0, truth=20000,
            lead_times=(), seed=1, threads=0, **options):
    """certify(method, family, alphas=(0.8, 0.9, 0.95), delta=0.05, ...) -> Certificate

    A split-conformal certificate (docs/certificates.md): per alpha, the scale about the
    centroid such that the scaled space of a fresh obstacle of the family, made by this method
    from `samples` samples, holds at least alpha of its distribution with probability at least
    1 - delta. The same arguments give the same certificate as ``obspace certify``.

    rule: "conditional" (also holds with probability 1 - confidence_delta over the calibration
          draw) or "marginal".
    calibration: calibration instances K (0: the rule's default, at least 100).
    truth: truth samples per calibration instance.
    lead_times: times [s] to certify for moving families (empty: the sampling time).
    seed, threads: the calibration's seed and worker threads (0: all cores; any count gives the
          same certificate).
    options: the method's options, as for generate().
    """
    if _uses_nn(method, options):
        _load_nn()
    return _core._certify(str(method), str(family), [float(a) for a in alphas], float(delta),
                          int(samples), str(rule), float(confidence_delta), int(calibration),
                          int(truth), [float(t) for t in lead_times], int(seed), int(threads),
                          _options(options))


def methods():
    """The registered generators: {name: one-line description} (nn is listed once it is
    loaded; ``models()`` or an nn request loads it)."""
    return dict(_core._methods())


def method_options(method):
    """The options a method reads: {key: (default, description)}."""
    if _uses_nn(method, {}):
        _load_nn()
    return {k: (d, text) for k, d, text in _core._method_options(str(method))}


def configure_torch(threads=1):
    """configure_torch(threads=1): LibTorch's intra-op thread count for nn, on the calling thread
    and on every worker thread obspace starts (Scene.plan, certify), and glibc's malloc tuned for
    LibTorch's large buffers (6x faster batched inference).

    These are process-wide settings, so obspace never makes them on its own: call this once, as
    the obspace command line does (threads=1, which makes nn's spaces equal the CLI's bit for
    bit; with LibTorch's default settings they may differ in the last bits), and again from any
    other Python thread that runs nn (LibTorch's count belongs to each thread). Loads LibTorch.
    """
    _load_nn().configure_torch(int(threads))


def configure_ompl_output(level="warn"):
    """configure_ompl_output(level="warn"): OMPL's messages (Scene.plan's planners) on stderr at
    this level and above ("debug", "info", "warn", "error", "none"), as the command line sends
    them. OMPL's own default prints its INFO lines on stdout; its handler and level are
    process-wide, so obspace changes them only when asked. Loads the scene module (LibTorch).
    """
    from . import _scene
    _scene.configure_ompl_output(str(level))


def models():
    """Where nn models are looked for and which file each shipped model is in:
    {"search_path": [...], "shipped": {name: path or None}, "identities": {name: {...}}}
    (what ``obspace models --json`` writes, less the provenance). Loads LibTorch."""
    return _load_nn().models()


class Scene:
    """A planning scene (a YAML file, docs/planning.md): obstacles, ego, planner, flights.

    scene = obspace.Scene.load("scenarios/scenes/motion_crossing.yaml")
    report = scene.plan(["nn", "bb"], repetitions=2, episodes=20)
    report["rows"][0]["path_length_mean"]

    Loads LibTorch on first use (scenes plan with nn). OMPL prints its INFO lines on stdout
    unless configure_ompl_output() sends them to stderr.
    """

    def __init__(self, data):
        self._data = data

    @classmethod
    def load(cls, path):
        """Scene.load(path) -> Scene; FileNotFoundError when missing, ValueError (file and
        line) when malformed."""
        from . import _scene
        return cls(_scene.SceneData.load(str(path)))

    name = property(lambda self: self._data.name, doc="The scene's name.")
    path = property(lambda self: self._data.path, doc="The file it was read from.")
    alpha = property(lambda self: self._data.alpha, doc="The scene's confidence level.")
    planner = property(lambda self: self._data.planner, doc="The planner it names.")
    obstacle_count = property(lambda self: self._data.obstacles, doc="Number of obstacles.")
    fixed_wing = property(lambda self: self._data.fixed_wing, doc="True for a fixed-wing ego.")

    def plan(self, methods=("nn", "bb", "ilp", "optimal", "gauss"), *, repetitions=0,
             episodes=-1, seed=1, threads=2, iterations=0, certificates=(), options=None):
        """plan(methods, repetitions=0, episodes=-1, seed=1, threads=2, iterations=0,
        certificates=(), options=None) -> dict

        Plans the scene with every method's spaces and flies each plan in Box2D: the same JSON
        as ``obspace plan --scene FILE --methods ... --json`` with the same arguments, as a
        dict (rows per method: solved, path_length_mean, losses, ...; provenance).

        repetitions, episodes: planning runs per method and flights per solved plan (0 and
            -1: the scene's). seed: visible samples, planner and flights. threads: flight
            threads (any count gives the same result). iterations: the planner budget per run
            instead of the scene's (0: the scene's). certificates: certificate files, each
            scaling its method's spaces. options: {method: {key: value}} for the methods.
        The GIL is released while it runs.
        """
        from . import _scene
        methods = [str(m) for m in methods]
        args = _scene.PlanArgs()
        args.methods = methods
        args.options = {str(m): _options(o) for m, o in (options or {}).items()}
        args.repetitions = int(repetitions)
        args.episodes = int(episodes)
        args.seed = int(seed)
        args.threads = int(threads)
        args.iterations = int(iterations)
        args.certificates = [str(c) for c in certificates]
        args.command = "python: obspace.Scene.load(%r).plan(%r, repetitions=%d, episodes=%d, " \
                       "seed=%d, iterations=%d, certificates=%r)" % (
                           self.path, methods, args.repetitions, args.episodes, args.seed,
                           args.iterations, list(args.certificates))
        return _json.loads(_scene.plan(self._data, args))

    def __repr__(self):
        return "<obspace.Scene %s (%d obstacles)>" % (self.name, self.obstacle_count)
