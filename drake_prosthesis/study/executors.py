"""Executors: run episode specs on local processes or a Ray cluster, yield records as they finish.

Only episode specs (JSON-able dicts) go to the workers and only records (dicts) come back;
every worker builds its own Drake diagram, nothing of Drake crosses a process boundary. An
episode is a pure function of its spec (its seed is in the spec), so the results are the same
whichever executor runs it and however many workers there are; only the order in which they
finish, their wall time and the worker's name differ.

Workers are reused for many episodes (the episode builds everything it needs and was checked
to give the same result whatever ran before it in the process); ``fresh_process=True`` runs
every episode in a new process (``max_tasks_per_child=1``, Ray ``max_calls=1``), which guards
against state leaking between episodes at the cost of a start-up (about 2 s) per episode.
"""

from __future__ import annotations

import importlib
import math
import multiprocessing
import os
import time
import traceback
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Callable, Iterable, Iterator, Union

from drake_prosthesis.errors import UserError
from drake_prosthesis.study.results import make_record

EpisodeFn = Callable[[dict], dict]
EpisodeRef = Union[str, EpisodeFn]


def resolve_episode_function(ref: EpisodeRef) -> EpisodeFn:
    """A callable from ``'module:function'`` (or the callable itself)."""
    if callable(ref):
        return ref
    module_name, _, attr = str(ref).partition(":")
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as err:
        raise UserError(f"episode_function: cannot import module {module_name!r} ({err})") from None
    fn = getattr(module, attr, None)
    if not callable(fn):
        raise UserError(f"episode_function: {module_name!r} has no function {attr!r}")
    return fn


def _clean(value):
    """JSON-safe copy: NaN/inf become None, numpy scalars become Python numbers."""
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        try:
            value = value.item()
        except (TypeError, ValueError):
            value = value.tolist()
            return _clean(value)
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def run_one(episode_fn: EpisodeRef, spec: dict) -> dict:
    """Run one episode and return its record; an exception becomes an ``error`` record."""
    t0 = time.perf_counter()
    try:
        metrics = _clean(resolve_episode_function(episode_fn)(dict(spec)))
        if not isinstance(metrics, dict):
            raise TypeError(f"episode function returned {type(metrics).__name__}, not a dict")
        error = None
    except Exception as err:  # one bad episode must not end the study
        metrics = None
        tb = traceback.format_exception_only(type(err), err)[-1].strip()
        error = tb
    return make_record(spec, metrics, error, time.perf_counter() - t0)


class InlineExecutor:
    """Runs episodes one after the other in this process (debugging, tiny studies)."""

    name = "inline"
    workers = 1

    def map_unordered(self, episode_fn: EpisodeRef, specs: Iterable[dict]) -> Iterator[dict]:
        for spec in specs:
            yield run_one(episode_fn, spec)

    def close(self) -> None:
        pass


class LocalExecutor:
    """A pool of local worker processes.

    Parameters
    ----------
    workers : int, optional
        Number of processes (default: every core, ``os.cpu_count()``).
    start_method : str
        ``spawn`` (default) or ``forkserver``; never ``fork``, whose copies of a process with
        Drake and thread pools loaded are not safe.
    fresh_process : bool
        Run every episode in a new process (see the module docstring).
    """

    name = "local"

    def __init__(self, workers: int | None = None, start_method: str = "spawn",
                 fresh_process: bool = False):
        if start_method not in ("spawn", "forkserver"):
            raise UserError(f"start_method: must be 'spawn' or 'forkserver', got {start_method!r}")
        self.workers = int(workers or os.cpu_count() or 1)
        if self.workers < 1:
            raise UserError(f"--workers: must be >= 1, got {workers}")
        self.start_method = start_method
        self.fresh_process = bool(fresh_process)
        self._pool: ProcessPoolExecutor | None = None

    def map_unordered(self, episode_fn: EpisodeRef, specs: Iterable[dict]) -> Iterator[dict]:
        specs = list(specs)
        if not specs:
            return
        ctx = multiprocessing.get_context(self.start_method)
        self._pool = ProcessPoolExecutor(max_workers=min(self.workers, len(specs)), mp_context=ctx,
                                         max_tasks_per_child=1 if self.fresh_process else None)
        # Keep at most 2 per worker in flight so an interrupt loses little queued work.
        pending, it = set(), iter(specs)
        try:
            for spec in it:
                pending.add(self._pool.submit(run_one, episode_fn, spec))
                if len(pending) >= 2 * self.workers:
                    break
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    yield fut.result()
                    nxt = next(it, None)
                    if nxt is not None:
                        pending.add(self._pool.submit(run_one, episode_fn, nxt))
        finally:
            self.close()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


class RayExecutor:
    """Episodes as Ray tasks, on an existing cluster or a local Ray instance.

    Parameters
    ----------
    address : str, optional
        Address of a running cluster (``ray.init(address=...)``, e.g. ``auto`` or
        ``ray://head:10001``); every node needs this package installed. None starts a local
        instance with ``workers`` CPUs.
    workers : int, optional
        CPUs of the local instance (ignored with ``address``); default every core.
    fresh_process : bool
        A new worker process per episode (Ray ``max_calls=1``; see the module docstring).
    """

    name = "ray"

    def __init__(self, address: str | None = None, workers: int | None = None,
                 fresh_process: bool = False):
        try:
            import ray
        except ImportError:
            raise UserError("--ray-address needs Ray: pip install 'drake_prosthesis[ray]'") from None
        self._ray = ray
        self._started = False
        if not ray.is_initialized():
            kwargs = dict(include_dashboard=False, log_to_driver=False)
            if address:
                ray.init(address=address, **kwargs)
            else:
                ray.init(num_cpus=int(workers or os.cpu_count() or 1), **kwargs)
            self._started = True
        self.workers = int(ray.cluster_resources().get("CPU", 1))
        self._remote = ray.remote(num_cpus=1, max_calls=1 if fresh_process else 0)(run_one)

    def map_unordered(self, episode_fn: EpisodeRef, specs: Iterable[dict]) -> Iterator[dict]:
        ray = self._ray
        specs = list(specs)
        fn_ref = ray.put(episode_fn)
        it = iter(specs)
        pending = []
        for spec in it:
            pending.append(self._remote.remote(fn_ref, spec))
            if len(pending) >= 2 * self.workers:
                break
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            for ref in done:
                yield ray.get(ref)
                nxt = next(it, None)
                if nxt is not None:
                    pending.append(self._remote.remote(fn_ref, nxt))

    def close(self) -> None:
        if self._started:
            self._ray.shutdown()
            self._started = False


def make_executor(workers: int | None = None, ray_address: str | None = None,
                  use_ray: bool = False, fresh_process: bool = False):
    """The executor the command line asks for: Ray if an address (or ``use_ray``), else local.

    ``workers=0`` runs inline in this process .
    """
    if ray_address or use_ray:
        return RayExecutor(address=ray_address, workers=workers, fresh_process=fresh_process)
    if workers == 0:
        return InlineExecutor()
    return LocalExecutor(workers=workers, fresh_process=fresh_process)
