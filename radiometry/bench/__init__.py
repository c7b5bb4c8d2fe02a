"""Benchmarks, run by ``radiometry bench`` or ``python -m radiometry.bench``; never collected by
pytest (they live in the package, not under ``tests/``, and no function is named ``test_*``).

Every module of this package that defines ``run(quick: bool) -> str`` contributes one markdown
section to the report; :func:`main` runs them in name order and returns the report with the date
and a description of the machine. The report goes to stdout unless a file is asked for: the
repository's record is regenerated with ``radiometry bench --out docs/performance.md``, and a
bare ``radiometry bench`` (or ``--quick``) leaves ``docs/`` alone.
"""

from __future__ import annotations

import datetime as _dt
import importlib
import os
import pkgutil
import platform
import time
from pathlib import Path

import numpy as np

__all__ = ["main", "machine", "sections"]

# Modules that run first (the core table), then the others alphabetically.
_FIRST = ("throughput",)


def machine() -> str:
    """A markdown list describing the machine: CPU model, cores, Python, numpy and BLAS."""
    cpu = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    blas = "unknown (threadpoolctl not installed)"
    try:
        from threadpoolctl import threadpool_info

        libs = [f"{i.get('internal_api')} {i.get('version')} ({i.get('num_threads')} threads)"
                for i in threadpool_info() if i.get("user_api") == "blas"]
        blas = ", ".join(libs) or "none found"
    except ImportError:
        try:
            cfg = np.show_config(mode="dicts")
            info = cfg.get("Build Dependencies", {}).get("blas", {})
            blas = f"{info.get('name', 'unknown')} {info.get('version', '')}".strip()
        except Exception:  # noqa: BLE001 - the configuration format is numpy's, not ours
            pass
    return "\n".join([
        f"- CPU: {cpu}",
        f"- cores: {os.cpu_count()}",
        f"- Python {platform.python_version()}, numpy {np.__version__}",
        f"- BLAS: {blas}",
        f"- load average at start (1, 5, 15 min): {_load()}",
    ])


def _load() -> str:
    try:
        return ", ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "unknown"


def sections() -> list[str]:
    """Names of the benchmark modules of this package that define ``run``, in run order."""
    names = [m.name for m in pkgutil.iter_modules(__path__) if not m.name.startswith("_")]
    return sorted(names, key=lambda n: (n not in _FIRST, _FIRST.index(n) if n in _FIRST else 0, n))


def images_dir(out: str | Path | None) -> Path:
    """Where a full run puts its plots: ``images/bench/`` beside ``out``, the report's
    markdown links them relative to it; ``./images/bench/`` when the report goes to stdout."""
    return (Path(out).parent if out is not None else Path.cwd()) / "images" / "bench"


def main(quick: bool = False, out: str | None = None) -> str:
    """Run every benchmark module and return the report; write it only when ``out`` is given.

    Parameters
    ----------
    quick : bool
        Smaller problems and fewer repetitions (a smoke run, numbers not for the record).
    out : str or None
        Markdown file to write (its directory is created), e.g. ``docs/performance.md`` for
        the repository's record; None (the default) writes no report file. A full run's plots
        go to :func:`images_dir` of ``out``; quick runs write none.

    Returns
    -------
    str
        The markdown report.
    """
    stamp = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    parts = ["# Performance", "",
             f"Measured {stamp}{' (quick run)' if quick else ''} by `radiometry bench`."
             " Regenerate with `radiometry bench --out docs/performance.md`; every section "
             "comes from one module of `radiometry/bench/`.", "", "## Machine", "", machine(),
             ""]
    images = images_dir(out)
    for name in sections():
        module = importlib.import_module(f"{__name__}.{name}")
        if hasattr(module, "_IMAGES"):
            module._IMAGES = images  # the plots go beside the report, never into docs/ unasked
        run = getattr(module, "run", None)
        if not callable(run):
            continue
        t0 = time.perf_counter()
        try:
            text = run(quick)
        except Exception as exc:  # noqa: BLE001 - one broken benchmark must not hide the rest
            text = f"## {name}\n\nThis benchmark failed: `{type(exc).__name__}: {exc}`\n"
        parts += [text.rstrip(), "", f"*(section `{name}` took {time.perf_counter() - t0:.1f} s)*",
                  ""]
    report = "\n".join(parts).rstrip() + "\n"
    if out is not None:
        path = Path(out)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(report)
    return report
