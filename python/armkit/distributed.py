"""Run armkit's batched calls over a Ray cluster, in chunks (optional extra: ``pip install armkit[ray]``).

``map_batch(robot, "inverse_dynamics", q, qd, qdd)`` gives the same array as
``robot.inverse_dynamics(q, qd, qdd)``: the positional arrays are split along their leading (batch) axis
into chunks of ``chunk_size`` items, each chunk runs as one Ray task on some node (with armkit's own
threads there, the GIL released), and the results come back in input order, concatenated to the shapes
of the local call. The robot travels once per call through Ray's object store, by pickle (a robot pickles
as its source plus its mutations, see ``Robot.__reduce__``).

The result does not depend on the chunking or on the cluster's load: every batched method is
deterministic (``ik_batch``'s default budget counts iterations and restarts, not seconds, and item ``i``
draws its restarts from ``rng_seed + i``, which each chunk offsets).

Checked before any task is sent: the method exists on the robot (or is a callable), ``chunk_size >= 1``,
``max_retries >= 0``, and ``cpus_per_task`` fits on one node of the cluster.

Failures: a task whose worker dies is retried by Ray (``max_retries``); an exception raised by the work
itself is retried as well, except armkit's own errors (``ArmkitError``: bad input fails the same way on
every attempt). A chunk that still fails raises :class:`ChunkError` naming its index and item range, the
original exception as its ``__cause__``.
"""

from __future__ import annotations

import sys
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

__all__ = ["map_batch", "ChunkError"]


#: Batched methods whose item ``i`` uses the seed ``kwarg + i``: each chunk gets its offset seed, so the
#: distributed result equals the local one.
_ITEM_SEEDED = {"ik_batch": "rng_seed"}


class ChunkError(RuntimeError):
    """A chunk of a distributed batch failed after its retries.

    Attributes: ``index`` (the chunk's index), ``start`` and ``stop`` (its items ``[start, stop)`` of the
    batch), ``attempts`` (how many times it ran).
    """

    def __init__(self, index: int, start: int, stop: int, attempts: int, cause: BaseException):
        self.index, self.start, self.stop, self.attempts = index, start, stop, attempts
        super().__init__(
            f"chunk {index} (items {start}:{stop}) failed after {attempts} attempt(s): "
            f"{type(cause).__name__}: {cause}"
        )


def _ray():
    try:
        import ray
    except ImportError as e:  # pragma: no cover - exercised when ray is missing
        raise ImportError(
            "armkit.distributed needs Ray: pip install 'armkit[ray]' (or pip install ray)"
        ) from e
    return ray


def _call(obj, method, arrays, kwargs):
    """``method(obj, *arrays, **kwargs)`` for a callable, else ``getattr(obj, method)(*arrays, **kwargs)``."""
    if callable(method):
        return method(obj, *arrays, **kwargs)
    return getattr(obj, method)(*arrays, **kwargs)


def _run_chunk(obj, method, threads, arrays, kwargs):
    """The body of one Ray task: ``method`` on one chunk, on ``threads`` armkit threads (0: all cores)."""
    import armkit

    armkit.set_num_threads(threads)
    return _call(obj, method, arrays, kwargs)


def _check_int(name: str, value: Any, low: int) -> int:
    """``value`` as an int ``>= low``; ``ValueError`` (or ``TypeError`` for a non-integer) otherwise."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__}")
    if value < low:
        raise ValueError(f"{name} must be >= {low}, got {value}")
    return int(value)


def _concat(parts: List[Any]) -> Any:
    """Joins per-chunk results along the batch axis: arrays, dicts of arrays, tuples/lists of arrays."""
    first = parts[0]
    if isinstance(first, np.ndarray):
        return np.concatenate(parts, axis=0)
    if isinstance(first, dict):
        return {k: _concat([p[k] for p in parts]) for k in first}
    if isinstance(first, (tuple, list)):
        joined = [_concat([p[i] for p in parts]) for i in range(len(first))]
        return type(first)(joined)
    # anything else (e.g. a list of result objects): a flat list
    return [x for p in parts for x in p]


class _Progress:
    """A progress bar over chunks: tqdm when installed, else a line on stderr (refreshed in place)."""

    def __init__(self, total: int, enabled: bool):
        self.total, self.done, self.bar = total, 0, None
        self.enabled = enabled
        if enabled:
            try:
                from tqdm.auto import tqdm

                self.bar = tqdm(total=total, unit="chunk", desc="armkit.map_batch")
            except ImportError:
                self.bar = None

    def update(self, n: int = 1) -> None:
        self.done += n
        if not self.enabled:
            return
        if self.bar is not None:
            self.bar.update(n)
        else:
            sys.stderr.write(f"\rarmkit.map_batch: {self.done}/{self.total} chunks")
            sys.stderr.flush()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        elif self.enabled:
            sys.stderr.write("\n")


def map_batch(
    robot: Any,
    method: Union[str, Callable[..., Any]],
    *arrays: Any,
    chunk_size: int = 10_000,
    address: Optional[str] = None,
    max_retries: int = 3,
    cpus_per_task: int = 1,
    progress: bool = True,
    **kwargs: Any,
) -> Any:
    """map_batch(robot, method, *arrays, chunk_size=10000, address=None, max_retries=3, cpus_per_task=1,
    progress=True, **kwargs)

    Evaluates ``getattr(robot, method)(*arrays, **kwargs)`` over a Ray cluster, chunk by chunk.

    - ``robot``: an ``armkit.Robot`` (or any other picklable object with batched methods; an
      ``armkit.Simulation`` does not pickle: to simulate on a cluster, pass a callable that builds one
      from the robot in the task, ``f(robot, q0) -> array``).
    - ``method``: the name of a batched method (``"ik_batch"``, ``"inverse_dynamics"``,
      ``"forward_dynamics"``, ``"jacobian"``, ``"fk"``, ...) or a callable ``f(robot, *chunk_arrays,
      **kwargs)`` returning batched results.
    - ``arrays``: the batched inputs, each with the same leading length ``n`` (e.g. ``q`` (n, nq),
      ``targets`` (n, 4, 4)); arguments shared by every item (``frame=``, ``reference=``, one shared
      ``seeds`` (nq,)) go in ``kwargs``.
    - ``chunk_size``: items per task (>= 1). ``cpus_per_task``: the CPUs each task reserves from Ray, and
      the armkit threads it runs on (0: reserve 1, use every core of the node); more than the largest
      node has is refused at once (such a task would wait forever).
    - ``address``: a Ray cluster to connect to (``"auto"``, ``"ray://head:10001"``, ``"local"`` for a new
      local one) when Ray is not initialised in this process yet; ``None`` uses the running Ray session or
      starts a local one.
    - ``max_retries``: retries of a failed task (>= 0: worker crash, node loss, or a non-armkit exception).
    - ``progress``: a progress bar over chunks on standard error (tqdm when installed).

    Returns what the local call returns, with the same shapes: an array ``(n, ...)`` (concatenated), a
    dict of arrays (``ik_batch``), or a tuple of arrays; an empty batch returns the local call's empty
    result without starting Ray. Raises, before any task is sent, ``AttributeError`` for a method the robot
    does not have, ``ValueError`` when the arrays disagree on ``n``, ``chunk_size < 1``, ``max_retries < 0``
    or ``cpus_per_task`` is negative or more than a node has (``TypeError`` for non-integers); then
    :class:`ChunkError` when a chunk fails after its retries (or at once for an ``ArmkitError``),
    ``ImportError`` without Ray.
    """
    ray = _ray()
    import armkit

    chunk_size = _check_int("chunk_size", chunk_size, 1)
    max_retries = _check_int("max_retries", max_retries, 0)
    cpus_per_task = _check_int("cpus_per_task", cpus_per_task, 0)
    if not callable(method):
        if not isinstance(method, str):
            raise TypeError(f"method must be a method name or a callable, got {type(method).__name__}")
        if not callable(getattr(robot, method, None)):
            raise AttributeError(f"{type(robot).__name__} has no method '{method}' (map_batch checks before sending)")
    if not arrays:
        raise ValueError("map_batch needs at least one batched array")
    arrays = tuple(np.asarray(a) for a in arrays)
    n = len(arrays[0]) if arrays[0].ndim else 0
    for i, a in enumerate(arrays):
        if a.ndim == 0 or len(a) != n:
            raise ValueError(
                f"map_batch: every positional array must have the same leading length {n}; "
                f"array {i} has shape {a.shape} (pass shared arguments as keywords)"
            )
    if n == 0:
        # the local call knows the empty result's shape (and this process's thread count stays as it is)
        return _call(robot, method, arrays, kwargs)
    if not ray.is_initialized():
        ray.init(address=address, ignore_reinit_error=True, log_to_driver=False)
    threads = cpus_per_task
    alive = [node for node in ray.nodes() if node.get("Alive")]
    largest = max((node.get("Resources", {}).get("CPU", 0.0) for node in alive), default=0.0)
    if max(1, threads) > largest:
        raise ValueError(
            f"cpus_per_task = {threads}: no node of this Ray cluster has that many CPUs (the largest has "
            f"{largest:g}); such a task would never be scheduled"
        )

    task = _remote(ray).options(
        num_cpus=max(1, threads),
        max_retries=max_retries,
        # retry the work's own exceptions too, but not bad input (it fails alike on every attempt)
        retry_exceptions=[_RetryableError],
    )

    obj_ref = ray.put(robot)
    bounds = chunks_of(n, chunk_size)
    pending = {}
    seed_key = _ITEM_SEEDED.get(method) if isinstance(method, str) else None
    for index, (s, e) in enumerate(bounds):
        chunk = tuple(a[s:e] for a in arrays)
        kw = kwargs
        if seed_key is not None:
            # item i of the batch draws from seed + i: chunk [s, e) starts at seed + s
            kw = dict(kwargs, **{seed_key: kwargs.get(seed_key, 0) + s})
        pending[task.remote(obj_ref, method, threads, chunk, kw)] = index
    results: Dict[int, Any] = {}
    bar = _Progress(len(bounds), progress)
    try:
        waiting = list(pending)
        while waiting:
            ready, waiting = ray.wait(waiting, num_returns=1)
            for ref in ready:
                index = pending[ref]
                try:
                    results[index] = ray.get(ref)
                except ray.exceptions.RayTaskError as err:
                    cause = _unwrap(err)
                    s, e = bounds[index]
                    attempts = 1 if isinstance(cause, armkit.ArmkitError) else max_retries + 1
                    for r in waiting:
                        ray.cancel(r)
                    raise ChunkError(index, s, e, attempts, cause) from cause
                except ray.exceptions.RayError as err:  # worker or node lost beyond the retries
                    s, e = bounds[index]
                    for r in waiting:
                        ray.cancel(r)
                    raise ChunkError(index, s, e, max_retries + 1, err) from err
                bar.update()
    finally:
        bar.close()
    return _concat([results[i] for i in range(len(bounds))])


class _RetryableError(Exception):
    """A task exception worth retrying (anything but armkit's own input errors), carrying the original."""

    def __init__(self, cause: BaseException):
        super().__init__(f"{type(cause).__name__}: {cause}")
        self.cause = cause


def _run_chunk_retryable(obj, method, threads, arrays, kwargs):
    """``_run_chunk``, with non-armkit exceptions wrapped so that Ray retries only those."""
    import armkit

    try:
        return _run_chunk(obj, method, threads, arrays, kwargs)
    except armkit.ArmkitError:
        raise
    except Exception as e:  # retried by Ray (retry_exceptions=[_RetryableError])
        raise _RetryableError(e) from e


_REMOTE = None


def _remote(ray):
    """The Ray remote function of a chunk (made once per process)."""
    global _REMOTE
    if _REMOTE is None:
        _REMOTE = ray.remote(_run_chunk_retryable)
    return _REMOTE


def _unwrap(err: BaseException) -> BaseException:
    """The user's exception inside a RayTaskError (and inside our retry wrapper)."""
    cause = getattr(err, "cause", None) or err
    if isinstance(cause, _RetryableError):
        cause = cause.cause
    return cause


def chunks_of(n: int, chunk_size: int) -> Sequence[Tuple[int, int]]:
    """The ``[start, stop)`` item ranges ``map_batch`` uses for ``n`` items."""
    return [(s, min(s + chunk_size, n)) for s in range(0, n, chunk_size)]
