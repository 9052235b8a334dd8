"""The ``solderpaste`` command.

``list [KIND]``, ``run SCENE -o ARCHIVE``, ``show ARCHIVE`` and ``demo``. Errors the user can
fix are printed as one line naming what is wrong and what to do, with exit status 2.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import signal
import sys
import threading
import warnings
from importlib import resources
from pathlib import Path

from solderpaste.core.errors import SolderpasteError

__all__ = ["main"]

DEMO_SCENE = "demo.toml"


def _parser() -> argparse.ArgumentParser:
    from solderpaste import __version__

    p = argparse.ArgumentParser(
        prog="solderpaste",
        description="Model solder paste for stencil printing: powders, packing, viscosity, "
                    "particle forces and the vibrating squeegee.")
    p.add_argument("--version", action="version", version=f"solderpaste {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    ls = sub.add_parser("list", help="list installed models and studies")
    ls.add_argument("kind", nargs="?", help="only this kind (viscosity, study, distribution, ...)")
    ls.add_argument("-v", "--verbose", action="store_true",
                    help="also show each entry's import target, entry point and parameters "
                    "(default with units, allowed range or choices, meaning)")

    run = sub.add_parser("run", help="run a scene and add its Dataset to an archive")
    run.add_argument("scene", help="scene TOML file")
    _run_options(run)

    show = sub.add_parser("show", help="say what an archive holds")
    show.add_argument("archive", help="netCDF archive written by solderpaste")
    show.add_argument("group", nargs="?", help="show one group in full")

    rerun = sub.add_parser("rerun", help="run a stored study again from its provenance and "
                           "compare with what the archive holds")
    rerun.add_argument("archive", help="netCDF archive written by solderpaste")
    rerun.add_argument("group", help="the group to re-run")
    rerun.add_argument("-o", "--output", metavar="ARCHIVE",
                       help="also add the new result to this archive")
    rerun.add_argument("--workers", type=int, metavar="N", help="run sweep points on N processes")
    rerun.add_argument("--scheduler", metavar="ADDRESS",
                       help="run sweep points on a dask.distributed scheduler at ADDRESS")
    rerun.add_argument("--scheduler-timeout", type=float, metavar="SECONDS",
                       help="with --scheduler: how long to wait to reach it")
    rerun.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    rerun.add_argument("--rtol", type=float, default=0.0, metavar="R",
                       help="accept numbers within this relative difference of the stored ones "
                       "(default 0: bit-identical; an archive of an earlier version may differ "
                       "by the rounding of a model made more accurate since)")

    report = sub.add_parser("report", help="run the numerical-quality report: error against "
                            "run time and the extreme-case suite of every family")
    report.add_argument("-o", "--output", metavar="DIR", default="solderpaste-report",
                        help="folder for report.nc, the figures and index.html "
                        "(default %(default)s)")
    report.add_argument("--fast", action="store_true", help="coarser work-precision grids")
    report.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")

    demo = sub.add_parser("demo", help="run the embedded demo scene (thesis Figure 6.2)")
    demo.add_argument("-o", "--output", default="solderpaste-demo.nc",
                      help="archive to write (replaced if it exists; default %(default)s)")
    demo.add_argument("--plot", metavar="DIR", help="also write the figure into DIR")
    demo.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    return p


def _run_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("-o", "--output", metavar="ARCHIVE", help="netCDF archive to add the study "
                   "to (created if missing); without it the Dataset is only printed")
    p.add_argument("--group", help="group name in the archive (default: the study's name)")
    p.add_argument("--stream", action=argparse.BooleanOptionalAction, default=None,
                   help="with -o: write sweep results into the archive as they come (through "
                   "a spool file beside it), so memory stays bounded on a long sweep; "
                   "--no-stream holds the Dataset in memory and saves it at the end "
                   "(default: stream sweeps of at least 2000 points, for the studies that "
                   "can: viscosity-curves, viscosity-work-precision)")
    p.add_argument("--workers", type=int, metavar="N", help="run sweep points on N processes")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run sweep points on a dask.distributed scheduler at ADDRESS")
    p.add_argument("--scheduler-timeout", type=float, metavar="SECONDS",
                   help="with --scheduler: how long to wait to reach it (default: dask's "
                   "distributed.comm.timeouts.connect, 30 s unless configured)")
    p.add_argument("--plot", metavar="DIR", help="write the study's figures into DIR")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar, no summary")


def _one_line_warnings(shown):
    """A ``warnings.showwarning`` that prints solderpaste's own warnings as one line each, as
    its errors are (they say what is wrong and what to do; the source line adds nothing), and
    hands the others to ``shown``."""
    def show(message, category, filename, lineno, file=None, line=None) -> None:
        if category.__module__.startswith("solderpaste"):
            print(f"solderpaste: warning: {message}", file=sys.stderr if file is None else file)
        else:
            shown(message, category, filename, lineno, file, line)
    return show


class Terminated(KeyboardInterrupt):
    """Raised in the main thread by the command's SIGTERM handler, so that a terminated run
    unwinds as an interrupted one does: its process pool is stopped, its temporary files and
    spools are removed, the archive is left as it was."""


#: Exit status of an interrupted command (128 + SIGINT), and of a terminated one (+ SIGTERM).
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143
#: Exit status when the reader of the output went away (``| head``): 128 + SIGPIPE, what a
#: command killed by that signal gives, so that ``set -o pipefail`` sees it as the shell would.
EXIT_BROKEN_PIPE = 141


def _terminate(signum, frame) -> None:
    raise Terminated()


@contextlib.contextmanager
def _sigterm_raises():
    """SIGTERM raises :class:`Terminated` while the command runs; the previous handler is put
    back after (``main`` may be called from a program that has its own)."""
    if not hasattr(signal, "SIGTERM") or threading.current_thread() is not \
            threading.main_thread():
        yield  # signal handlers can only be set from the main thread
        return
    previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        yield
    finally:
        # None: a handler not set from Python, which cannot be put back; the default is.
        signal.signal(signal.SIGTERM, signal.SIG_DFL if previous is None else previous)


def _interrupt_in(exc: BaseException) -> KeyboardInterrupt | None:
    """The interrupt in ``exc``'s chain of causes, if any: a signal landing inside compiled
    code (numba) comes back as a ``SystemError`` whose cause or context is the interrupt."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


def _interrupted(exc: KeyboardInterrupt) -> int:
    if isinstance(exc, Terminated):
        print("solderpaste: terminated; archives were left as they were.", file=sys.stderr)
        return EXIT_TERMINATED
    print("solderpaste: interrupted; archives were left as they were.", file=sys.stderr)
    return EXIT_INTERRUPTED


def main(argv: list[str] | None = None) -> int:
    """The ``solderpaste`` command; return its exit status.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the program's name (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        0 on success, 2 for an error of the library's own (printed on one line), else one of
        this module's ``EXIT_*`` statuses (failed points, a rerun that differs, a failed
        report, an interrupt, a termination, a closed pipe).
    """
    args = _parser().parse_args(argv)
    try:
        with _sigterm_raises(), warnings.catch_warnings():  # both put back on the way out
            warnings.showwarning = _one_line_warnings(warnings.showwarning)
            status = {"list": _list, "run": _run, "show": _show, "rerun": _rerun,
                      "report": _report, "demo": _demo}[args.command](args)
            sys.stdout.flush()  # a reader gone (| head) is seen here, not at exit
            return status
    except SolderpasteError as exc:
        print(f"solderpaste: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        return _interrupted(exc)
    except BrokenPipeError:
        # Python's advice (signal module docs): point stdout at devnull, so that the flush
        # at exit does not fail again.
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, sys.stdout.fileno())
        finally:
            os.close(devnull)
        return EXIT_BROKEN_PIPE
    except Exception as exc:
        interrupt = _interrupt_in(exc)
        if interrupt is None:
            raise
        return _interrupted(interrupt)


def _list(args) -> int:
    import solderpaste

    entries = solderpaste.registry(args.kind)
    if not entries:
        print(f"no {args.kind or ''} plugins installed".replace("  ", " "))
        return 0
    width = max(len(e.name) for e in entries)
    kind = None
    for e in entries:
        if e.kind != kind:
            kind = e.kind
            print(f"{kind}:")
        origin = f"[{e.distribution} {e.version}]"
        print(f"  {e.name:<{width}}  {e.summary}  {origin}")
        if args.verbose:
            indent = " " * (width + 4)
            print(f"{indent}{e.target} (entry point {e.plugin!r})")
            for line in _parameter_lines(e):
                print(f"{indent}  {line}")
    return 0


def _parameter_lines(entry) -> list[str]:
    """One line per declared parameter of ``entry``'s class, in columns: ``name = default
    [units]``, the allowed range or choices where the declaration has them, the meaning.
    A plugin that cannot be imported gets one line saying why (the others are still listed)."""
    try:
        cls = entry.load_class()
    except SolderpasteError as exc:
        return [f"(its parameters cannot be shown: {exc})"]
    parameters = tuple(getattr(cls, "parameters", ()))
    if not parameters:
        return ["(no parameters)"]
    rows = [(p.name, _default_text(p), _allowed_text(p), p.description) for p in parameters]
    widths = [max(len(row[i]) for row in rows) for i in range(3)]
    lines = []
    for name, default, allowed, description in rows:
        text = f"{name:<{widths[0]}} = {default:<{widths[1]}}"
        if widths[2]:
            text += f"  {allowed:<{widths[2]}}"
        lines.append(f"{text}  {description}".rstrip())
    return lines


def _default_text(p) -> str:
    """A parameter's default as a scene would write it, with its SI unit."""
    value = p.default
    if value is None:
        return "unset"
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif isinstance(value, dict):  # a {start, stop, num} grid
        text = "{" + ", ".join(f"{k} = {v!r}" for k, v in value.items()) + "}"
    elif isinstance(value, (list, tuple)):
        text = "[" + ", ".join(repr(v) for v in value) + "]"
    else:
        text = repr(value)
    if p.units not in ("", "1") and p.kind in ("float", "floats", "int"):
        text += f" {p.units}"
    return text


def _allowed_text(p) -> str:
    """The choices or the range a parameter declares, or "" where it declares none."""
    if p.choices:
        return "one of " + ", ".join(repr(c) for c in p.choices)
    if p.low is None and p.high is None:
        return ""
    left = "[" if p.low is not None and p.low_inclusive else "("
    right = "]" if p.high is not None and p.high_inclusive else ")"
    low = "-inf" if p.low is None else f"{p.low:g}"
    high = "inf" if p.high is None else f"{p.high:g}"
    return f"in {left}{low}, {high}{right}"


def _run(args) -> int:
    from solderpaste.studies.runner import run_scene
    from solderpaste.studies.scene import load_scene

    _check_plot_folder(args.plot)
    scene = load_scene(args.scene)  # everything validated before any work starts
    if args.stream and not args.output:
        from solderpaste.core.errors import ParameterError

        raise ParameterError("--stream writes into an archive: give one with -o ARCHIVE.")
    if not args.output:
        with _executor_for(args) as executor:
            ds = run_scene(scene, executor=executor, progress=not args.quiet)
        _deliver(ds, scene, args.output, args.group, args.plot, args.quiet)
        return _failed_points_status(ds)
    # Into an archive: the runner saves it, or streams it there as the points come.
    with _executor_for(args) as executor:
        ds = run_scene(scene, executor=executor, progress=not args.quiet, archive=args.output,
                       group=args.group, stream=args.stream)
    with ds:
        group = ds.encoding["group"]
        if not args.quiet:
            print(f"added study {scene.study!r} to {args.output} as group {group!r}")
        if args.plot:
            from solderpaste.plot import save_figures

            for path in save_figures(ds, args.plot, scene.plots or None, stem=group):
                if not args.quiet:
                    print(f"wrote {path}")
        return _failed_points_status(ds)


def _check_plot_folder(plot_dir: str | None) -> None:
    """Refuse ``--plot DIR`` before any work starts where DIR cannot become a folder of
    figures: it, or the nearest of its parents that exists, is a file, or that parent is a
    folder this user cannot write into. A missing DIR is fine (it is created)."""
    if plot_dir is None:
        return
    import os

    from solderpaste.core.errors import ParameterError

    folder = Path(plot_dir)
    for path in (folder, *folder.parents):
        if not (path.exists() or path.is_symlink()):
            continue
        if not path.is_dir():
            where = "" if path == folder else f" cannot be a folder: {str(path)!r}"
            raise ParameterError(
                f"--plot {plot_dir!r}{where} is a file, not a folder; give --plot the path of "
                "a folder for the figures (it is created if missing), or move the file away.")
        if not os.access(path, os.W_OK | os.X_OK):
            raise ParameterError(f"--plot {plot_dir!r}: the folder {str(path)!r} cannot be "
                                 "written into; give --plot a folder you can write to.")
        return


def _same_value(x, y) -> bool:
    """Whether two attribute values are equal: arrays (``box_shape``, ``window``) compared
    element by element, NaN equal to NaN as in ``identical``, where ``==`` would raise."""
    import numpy as np

    if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
        x, y = np.asarray(x), np.asarray(y)
        if x.shape != y.shape:
            return False
        try:
            return bool(np.array_equal(x, y, equal_nan=True))
        except TypeError:  # strings or objects: no NaN to speak of
            return bool(np.array_equal(x, y))
    try:
        return bool(x == y) or (x != x and y != y)
    except (TypeError, ValueError):
        return False


def _differing_keys(old: dict, new: dict) -> list[str]:
    """The attribute names whose values differ (or are only in one of ``old``, ``new``)."""
    return sorted(key for key in set(old) | set(new)
                  if key not in old or key not in new or not _same_value(old[key], new[key]))


def _relative_difference(old, new) -> float:
    """The largest ``|new - old| / |old|`` of two variables' values (0 where both are equal,
    NaN in the same places included); ``inf`` where they cannot be compared so (attributes,
    dimensions, NaN placement or types differ)."""
    import numpy as np

    if old.dims != new.dims or old.shape != new.shape or _differing_keys(old.attrs, new.attrs):
        return math.inf
    x, y = np.asarray(old.values), np.asarray(new.values)
    if not (np.issubdtype(x.dtype, np.number) and np.issubdtype(y.dtype, np.number)):
        return 0.0 if np.array_equal(x, y) else math.inf
    x, y = x.astype(float), y.astype(float)
    if not np.array_equal(np.isnan(x), np.isnan(y)):
        return math.inf
    keep = ~np.isnan(x) & (x != y)
    if not keep.any():
        return 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        diff = np.abs(y[keep] - x[keep]) / np.abs(x[keep])
    return float(np.max(np.where(np.isnan(diff), np.inf, diff)))


#: Exit status of a run in which some sweep points failed (the rest were computed and kept).
EXIT_POINTS_FAILED = 3
#: Exit status of a rerun whose result differs from the stored one.
EXIT_RERUN_DIFFERS = 4


def _failed_points_status(ds) -> int:
    failed = int(ds.attrs.get("failed_points", 0))
    if failed:
        print(f"solderpaste: {failed} sweep point(s) failed; their values are NaN and the "
              "variable point_error says why. The other points were computed and kept.",
              file=sys.stderr)
        return EXIT_POINTS_FAILED
    return 0


def _executor_for(args):
    """The executor the command's ``--workers`` / ``--scheduler`` options ask for. An
    in-process (inproc://) scheduler lives in another process's memory, so the command line
    refuses it at once: dask's client failed to reach it and then hung for 60 s."""
    from solderpaste.studies.sweep import open_executor

    scheduler = args.scheduler
    if isinstance(scheduler, str) and scheduler.startswith("inproc://"):
        from solderpaste.core.errors import ParameterError

        raise ParameterError(
            f"--scheduler {scheduler!r}: an in-process (inproc://) scheduler cannot be reached "
            "from another process; start the cluster with a TCP address, e.g. "
            "distributed.LocalCluster(processes=False, protocol='tcp'), or, in that process, "
            "pass its client's executor: solderpaste.run(scene, "
            "executor=client.get_executor()).")
    return open_executor(workers=args.workers, scheduler=scheduler,
                         scheduler_timeout=args.scheduler_timeout)


def _folder_to_rerun_in(scene: dict, archive: str):
    """A stored scene's relative ``packing_archive`` (the microstructure studies read a
    packing from one) was relative to the folder the study ran in. Where it is not found from
    here but is beside the archive being re-run (the usual case: both in one folder), the
    study runs in the archive's folder, with the scene as it was recorded (so that its
    provenance compares equal); otherwise None (run here)."""
    import os

    params = scene.get("parameters")
    path = params.get("packing_archive") if isinstance(params, dict) else None
    if not isinstance(path, str) or os.path.isabs(path) or os.path.exists(path):
        return None
    folder = os.path.dirname(os.path.abspath(archive))
    return folder if os.path.exists(os.path.join(folder, path)) else None


def _rerun(args) -> int:
    import json

    from solderpaste.core.dataset import strip_timings
    from solderpaste.io import list_studies, open_study, stored_scene
    from solderpaste.studies.runner import run_scene

    if args.rtol < 0 or not math.isfinite(args.rtol):  # refused before the study runs
        from solderpaste.core.errors import ParameterError

        raise ParameterError(f"--rtol {args.rtol!r} is not allowed; give a relative "
                             "difference >= 0 (0: bit-identical).")
    stored = open_study(args.archive, args.group)
    info = {s.group: s for s in list_studies(args.archive)}[args.group]
    # An archive written before the seeding was recorded had positional streams (point i,
    # child i of the seed): it is re-run so (stored_scene fills that in), and compared as it
    # was stored, without the setting its scene and attributes could not have had.
    scene = stored_scene(args.archive, args.group)
    text = info.attrs["solderpaste_scene"]
    recorded_seeding = "solderpaste_seeding" in info.attrs
    stored_plugins = _plugin_origins(info.attrs)
    if stored_plugins is not None:
        _check_plugins_installed(stored_plugins, args.archive, args.group)
    folder = _folder_to_rerun_in(scene, args.archive)
    with _executor_for(args) as executor, \
            contextlib.chdir(folder) if folder else contextlib.nullcontext():
        fresh = run_scene(scene, executor=executor, progress=not args.quiet)
    if args.output:
        from solderpaste.io import save

        # under the group's own name where the output archive has it free, else numbered
        taken = ({s.group for s in list_studies(args.output)}
                 if os.path.isfile(args.output) else set())
        save(fresh, args.output, group=None if args.group in taken else args.group)
    a, b = strip_timings(stored), strip_timings(fresh)
    for ds in (a, b):
        ds.attrs.pop("solderpaste_version", None)
        ds.attrs.pop("source", None)
    if not recorded_seeding:
        b.attrs.pop("solderpaste_seeding", None)
        ran = json.loads(b.attrs.get("solderpaste_scene", "null"))
        if isinstance(ran, dict) and ran.pop("seeding", None) == "positional" \
                and ran == json.loads(text):
            b.attrs["solderpaste_scene"] = text
    # Which distribution provided each model is compared; its version is not (as the core's
    # own version is not): a new release may compute the same numbers, which the comparison
    # of the values decides. Version changes are said beside the verdict.
    plugin_lines: list[str] = []
    versions_note = ""
    fresh_plugins = _plugin_origins(b.attrs)
    if stored_plugins is not None and fresh_plugins is not None:
        a.attrs.pop(_PLUGINS_ATTR, None)
        b.attrs.pop(_PLUGINS_ATTR, None)
        plugin_lines = _plugin_differences(stored_plugins, fresh_plugins)
        versions_note = _version_changes(stored_plugins, fresh_plugins)
    # A variable this version adds (a coordinate recording more of what was computed) says
    # nothing against the stored result: it is named, and the stored variables are compared.
    added = sorted(set(b.variables) - set(a.variables))
    b = b.drop_vars(added)
    # Likewise a description this version gives a variable the stored one had none of: it
    # documents the same values (the values and every other attribute are still compared).
    described = sorted(name for name in set(a.variables) & set(b.variables)
                       if b.variables[name].attrs.get("description")
                       and not a.variables[name].attrs.get("description"))
    for name in described:  # (an older version wrote some as "", some not at all)
        b.variables[name].attrs.pop("description")
        a.variables[name].attrs.pop("description", None)
    notes = [f"new in this version, not compared: {', '.join(added)}"] if added else []
    if described:
        notes.append(f"descriptions new in this version: {', '.join(described)}")
    extra = "".join(f"; {note}" for note in notes)
    if a.identical(b) and not plugin_lines:
        print(f"re-ran {args.group!r} ({info.study}, seed {info.seed}): identical to the stored "
              f"result (timings and history aside{extra})")
        if versions_note:
            print(versions_note)
        return 0
    apart = {name: _relative_difference(a[name], b[name])
             for name in set(a.variables) & set(b.variables) if not a[name].identical(b[name])}
    same_attrs = (not _differing_keys(a.attrs, b.attrs) and set(a.variables) == set(b.variables)
                  and not plugin_lines)
    if same_attrs and apart and all(d <= args.rtol for d in apart.values()):
        worst = max(apart, key=apart.get)
        print(f"re-ran {args.group!r} ({info.study}, seed {info.seed}): agrees with the stored "
              f"result to --rtol {args.rtol:g} (largest relative difference "
              f"{apart[worst]:.3g}, in {worst}; timings and history aside{extra})")
        if versions_note:
            print(versions_note)
        return 0
    print(f"re-ran {args.group!r}: the result DIFFERS from the stored one "
          f"(stored by {stored.attrs.get('source', '?')}).", file=sys.stderr)
    for line in plugin_lines:
        print(f"  {line}", file=sys.stderr)
    for name in sorted(set(a.variables) | set(b.variables)):
        if name not in a.variables or name not in b.variables:
            print(f"  {name}: only in the {'new' if name in b.variables else 'stored'} result",
                  file=sys.stderr)
        elif name in apart:
            by = apart[name]
            print(f"  {name}: " + (f"values differ by up to {by:.3g} relative (an --rtol "
                                   "that large would accept them)" if math.isfinite(by) else
                                   "values or attributes differ"), file=sys.stderr)
    for key in _differing_keys(a.attrs, b.attrs):
        print(f"  attribute {key}: {a.attrs.get(key)!r} -> {b.attrs.get(key)!r}",
              file=sys.stderr)
    if versions_note:
        print(f"  {versions_note}", file=sys.stderr)
    return EXIT_RERUN_DIFFERS


#: The attribute recording which distribution (and version) provided the study and each model.
_PLUGINS_ATTR = "solderpaste_plugins"


def _plugin_origins(attrs) -> dict[str, dict[str, str]] | None:
    """A Dataset's ``solderpaste_plugins`` as ``{"kind/name": {"distribution", "version"}}``,
    or None where it is missing or not that (an archive of another writer)."""
    import json

    text = attrs.get(_PLUGINS_ATTR)
    if not isinstance(text, str):
        return None
    try:
        origins = json.loads(text)
    except ValueError:
        return None
    if not isinstance(origins, dict) or not all(
            isinstance(v, dict) and isinstance(k, str) and "/" in k for k, v in origins.items()):
        return None
    return {k: {"distribution": str(v.get("distribution", "unknown")),
                "version": str(v.get("version", "unknown"))} for k, v in origins.items()}


def _check_plugins_installed(origins: dict[str, dict[str, str]], archive, group: str) -> None:
    """Refuse, before any work, a rerun that needs a model or study not installed here, naming
    the distribution to install for each and the version the stored result used."""
    from solderpaste.core.errors import PluginError
    from solderpaste.core.registry import KINDS, get_registry

    reg = get_registry()
    missing: dict[tuple[str, str], list[str]] = {}
    for key, origin in origins.items():
        kind, _, name = key.partition("/")
        if kind in KINDS and name in reg.names(kind):
            continue
        missing.setdefault((origin["distribution"], origin["version"]), []).append(
            f"{kind} {name!r}")
    if not missing:
        return
    needs, named = [], []
    for (dist, version), what in missing.items():
        named += what
        target = f" for {', '.join(what)}" if len(missing) > 1 else ""
        if dist == "unknown":
            needs.append(f"install the plugin that provides {', '.join(what)} (its "
                         "distribution was not recorded)")
        else:
            needs.append(f"install {dist} ({version} was used: pip install "
                         f"'{dist}=={version}'){target}")
    raise PluginError(f"group {group!r} of {archive} was computed with {', '.join(named)}, "
                      f"which {'is' if len(named) == 1 else 'are'} not installed here; "
                      + "; ".join(needs) + ", then rerun (`solderpaste list` shows what is "
                      "installed).")


def _plugin_differences(old: dict[str, dict[str, str]], new: dict[str, dict[str, str]]
                        ) -> list[str]:
    """One line for each model or study that the new result took from another distribution
    than the stored one did, or that only one of them used."""
    lines = []
    for key in sorted(set(old) | set(new)):
        kind, _, name = key.partition("/")
        if key not in new:
            lines.append(f"{kind} {name!r}: only used by the stored result "
                         f"(from {old[key]['distribution']})")
        elif key not in old:
            lines.append(f"{kind} {name!r}: only used by the new result "
                         f"(from {new[key]['distribution']})")
        elif old[key]["distribution"] != new[key]["distribution"]:
            lines.append(f"{kind} {name!r}: from {old[key]['distribution']} in the stored "
                         f"result, from {new[key]['distribution']} now")
    return lines


def _version_changes(old: dict[str, dict[str, str]], new: dict[str, dict[str, str]]) -> str:
    """A note of the distributions whose version changed since the stored result (empty if
    none): information, not a difference of the result."""
    changed: dict[tuple[str, str, str], list[str]] = {}
    for key in sorted(set(old) & set(new)):
        was, now = old[key], new[key]
        if was["distribution"] == now["distribution"] and was["version"] != now["version"]:
            kind, _, name = key.partition("/")
            changed.setdefault((was["distribution"], was["version"], now["version"]),
                               []).append(f"{kind} {name!r}")
    if not changed:
        return ""
    parts = [f"{dist} {was} -> {now} ({', '.join(what)})"
             for (dist, was, now), what in changed.items()]
    return ("note: versions changed since the stored result (not a difference of the result; "
            "the values were compared): " + "; ".join(parts))


def _deliver(ds, scene, output, group, plot_dir, quiet) -> None:
    if output:
        from solderpaste.io import save

        group = save(ds, output, group=group)
        if not quiet:
            print(f"added study {scene.study!r} to {output} as group {group!r}")
    elif not quiet:
        print(ds)
    if plot_dir:
        from solderpaste.plot import save_figures

        for path in save_figures(ds, plot_dir, scene.plots or None, stem=group or scene.study):
            if not quiet:
                print(f"wrote {path}")


def _show(args) -> int:
    import json

    from solderpaste.io import list_studies

    studies = list_studies(args.archive)
    print(f"{args.archive}: solderpaste archive with {len(studies)} "
          f"stud{'y' if len(studies) == 1 else 'ies'}")
    for info in studies:
        if args.group and info.group != args.group:
            continue
        dims = ", ".join(f"{k}={v}" for k, v in info.dims.items())
        print(f"\n[{info.group}] study {info.study!r}: {info.title}")
        print(f"  dimensions: {dims}")
        print(f"  variables:  {', '.join(info.variables)}")
        print(f"  seed: {info.seed}   history: {info.history}")
        plugins = info.attrs.get("solderpaste_plugins")
        if plugins:
            for key, origin in json.loads(plugins).items():
                print(f"  uses {key} from {origin['distribution']} {origin['version']}")
        if args.group:
            scene = json.loads(info.attrs.get("solderpaste_scene", "{}"))
            print("  scene:")
            for line in json.dumps(scene, indent=2).splitlines():
                print(f"    {line}")
    if args.group and args.group not in [s.group for s in studies]:
        from solderpaste.core.errors import ArchiveError, one_of

        raise ArchiveError(f"{args.archive} has no group {args.group!r}; "
                           f"{one_of(args.group, [s.group for s in studies])}")
    return 0


#: Exit status of a report in which some case failed.
EXIT_REPORT_FAILED = 5


def _report(args) -> int:
    from solderpaste.report import run_report

    result = run_report(args.output, fast=args.fast, progress=not args.quiet)
    if not args.quiet:
        print(f"{len(result.cases) - len(result.failed)} of {len(result.cases)} cases passed; "
              f"wrote {result.archive} and {result.html}")
    for case in result.failed:
        print(f"solderpaste: FAILED {case.family}: {case.name}: expected {case.expected_text()}"
              f", obtained {case.obtained_text()}", file=sys.stderr)
    return EXIT_REPORT_FAILED if result.failed else 0


def _demo(args) -> int:
    from solderpaste.studies.runner import run_scene
    from solderpaste.studies.scene import load_scene

    _check_plot_folder(args.plot)
    text = resources.files("solderpaste.scenes").joinpath(DEMO_SCENE).read_text(encoding="utf-8")
    scene = load_scene(text)
    ds = run_scene(scene, progress=not args.quiet)
    out = Path(args.output)
    if out.exists():
        from solderpaste.io import list_studies

        list_studies(out)  # only ever replace a demo archive of ours, never a foreign file
        out.unlink()
    _deliver(ds, scene, str(out), "demo", args.plot, args.quiet)
    if not args.quiet:
        eta = ds["relative_viscosity"].sel(phi=0.5, method="nearest")
        print("relative viscosity at phi = 0.50 (phi_m = 0.6; Sengun phi_m = 0.524):")
        for model, value in zip(ds["model"].values, eta.values):
            print(f"  {model:<28} {value:10.4g}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
