"""Run a study: plan its episodes, skip the finished ones, run the rest, append each record."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from drake_prosthesis.errors import UserError
from drake_prosthesis.study.executors import EpisodeRef, make_executor, resolve_episode_function
from drake_prosthesis.study.results import ResultStore
from drake_prosthesis.study.spec import StudySpec, plan_episodes, study_spec_to_dict


@dataclass
class StudyRun:
    """What one call of :func:`run_study` did."""

    folder: Path
    planned: int
    skipped: int
    """Episodes already finished in the folder (resumed)."""
    ran: int
    errors: int
    executor: str
    workers: int


def run_study(spec: StudySpec, out: str | Path, episode_fn: EpisodeRef | None = None,
              executor=None, workers: int | None = None, ray_address: str | None = None,
              progress: bool = True, limit: int | None = None) -> StudyRun:
    """Run (or resume) ``spec`` writing ``out/episodes.jsonl``.

    Parameters
    ----------
    spec : StudySpec
        A validated study spec.
    out : path
        Results folder; a folder holding an earlier run of the same spec is resumed (its
        finished episodes are skipped), one of a different spec is an error.
    episode_fn : callable or 'module:function', optional
        Runs one episode spec and returns its metrics dict; default ``spec.episode_function``.
        Must be importable by the workers (a module-level function).
    executor : optional
        An executor of :mod:`drake_prosthesis.study.executors`; default from ``workers``
        and ``ray_address`` (see :func:`make_executor`).
    progress : bool
        Show a tqdm progress bar with an ETA.
    limit : int, optional
        Run at most this many of the remaining episodes (then stop; resume later).
    """
    episode_fn = episode_fn if episode_fn is not None else spec.episode_function
    plan = plan_episodes(spec)
    check = getattr(resolve_episode_function(episode_fn), "validate_episode_spec", None)
    if check is not None:  # every planned episode, before anything is written or started
        for e in plan:
            check(e)
    store = ResultStore(out)
    spec_dict = study_spec_to_dict(spec)
    store.write_spec(spec_dict)
    done = store.read()
    by_id = {e["episode_id"]: e for e in plan}
    for eid in done.finished:
        if eid in by_id and done.records[eid]["spec"] != by_id[eid]:
            raise UserError(f"{store.path}: episode {eid} was run with other settings than the "
                            "study now plans; use another --out folder")
    todo = [e for e in plan if e["episode_id"] not in done.finished]
    skipped = len(plan) - len(todo)
    if limit is not None:
        todo = todo[: max(0, int(limit))]
    own = executor is None
    if own and todo:
        executor = make_executor(workers=workers, ray_address=ray_address)
    errors = ran = 0
    bar = None
    if progress and todo:
        from tqdm import tqdm

        bar = tqdm(total=skipped + len(todo), initial=skipped,
                   unit="ep", desc=spec.name, dynamic_ncols=True, smoothing=0.1)
    try:
        if todo:
            with store:
                for rec in executor.map_unordered(episode_fn, todo):
                    store.append(rec)
                    ran += 1
                    if rec["status"] != "ok":
                        errors += 1
                        if bar is not None:
                            bar.write(f"episode {rec['episode_id']} failed: {rec['error']}")
                    if bar is not None:
                        bar.update(1)
                        bar.set_postfix(errors=errors, refresh=False)
    finally:
        if bar is not None:
            bar.close()
        if own and executor is not None:
            executor.close()
    name = getattr(executor, "name", "none") if executor is not None else "none"
    n_workers = getattr(executor, "workers", 0) if executor is not None else 0
    return StudyRun(folder=Path(out), planned=len(plan), skipped=skipped, ran=ran, errors=errors, executor=name, workers=n_workers)


_NOT_IN_TABLE = {"wall_time_s", "build_time_s", "real_time_factor"}
"""Metrics that measure the machine, not the episode."""


def results_table(out: str | Path, include_practice: bool = False) -> list[dict]:
    """The finished episodes of a results folder as rows, sorted by episode id.

    Only what an episode's spec determines -- the scalar metrics without wall time, worker or
    finish time (per-trial details stay in ``episodes.jsonl``) -- so two runs of the same study
    give equal tables whatever executor, worker count or interruptions.
    """
    return rows_from_records(ResultStore(out).read().records, include_practice)


def rows_from_records(records: dict[str, dict], include_practice: bool = False) -> list[dict]:
    """:func:`results_table` of records already read (``ResultStore.read().records``)."""
    rows = []
    for eid in sorted(records):
        rec = records[eid]
        if rec.get("status") != "ok":
            continue
        s = rec["spec"]
        if s.get("practice") and not include_practice:
            continue
        row = {k: s[k] for k in ("episode_id", "scheme", "object", "approach", "practice", "block", "trial", "seed")}
        row["subject"] = s["subject_index"]
        row.update({k: v for k, v in rec["metrics"].items()
                    if k not in _NOT_IN_TABLE and not isinstance(v, (dict, list))})
        rows.append(row)
    return rows


__all__ = ["StudyRun", "run_study", "results_table", "rows_from_records"]
