"""The ``flotilla`` command: parses arguments and delegates; user errors exit 1 with a message.

Commands: ``run``, ``examples``, ``rao``, ``equilibrium``, ``stats``, ``plot``, ``bem``, ``vlfs``, ``study``,
``dp-capability``.
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from . import __version__
from .errors import FlotillaError, RunInterrupted, SimulationError


# -- helpers ------------------------------------------------------------------------------------
def _load(case: str | None, example: str | None):
    from .case import load_case
    from .examples import example_path
    if example is not None:
        return load_case(example_path(example))
    if case is None:
        raise FlotillaError("give a case file, or --example NAME (see 'flotilla examples')")
    return load_case(case)


class _ProgressBar:
    """tqdm bar over simulated time showing the real-time factor."""

    def __init__(self, duration: float, enabled: bool):
        self.enabled = enabled
        self.bar = None
        self.last = 0.0
        self.compiling = False
        self.label = self.shown = "simulating"      # the description: wanted, shown
        if enabled:
            from tqdm import tqdm
            self.bar = tqdm(total=duration, unit="s", unit_scale=False, desc="simulating",
                            bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.0f}/{total:.0f} s "
                                       "[{elapsed}<{remaining}{postfix}]", file=sys.stderr)

    COMPILING = "loading the compiled kernels (a first run on this machine compiles them: a few minutes, once)"

    def __call__(self, p) -> None:
        if self.bar is None:
            return
        if self.label != self.shown:
            self.bar.set_description_str(self.label, refresh=False)
            self.shown = self.label
        if p.stage == "compiling":
            self.shown = None
            if p.compiled_functions:
                from .jit import compile_share
                share = compile_share(p.compiled_functions)
                self.bar.set_description_str(f"compiling kernels, once per installation: {share:2d} % "
                                             f"({p.compiled_functions} functions)")
            else:
                self.bar.set_description_str(self.COMPILING)
            self.compiling = True
            return
        if self.compiling:
            self.bar.set_description_str(self.label, refresh=False)
            self.shown = self.label
            self.compiling = False
            self.bar.reset(total=p.duration)        # the elapsed time and the estimate start with the loop
        if p.time - self.last < p.duration / 500:
            return
        self.bar.update(p.time - self.last)
        self.last = p.time
        if p.wall_time > 0:
            self.bar.set_postfix_str(f"real-time factor {p.time / p.wall_time:.0f}", refresh=False)

    def restart(self) -> None:
        """The run starts again from t = 0 (on another engine)."""
        self.label = self.shown = "simulating"
        if self.bar is not None:
            self.bar.set_description_str(self.label, refresh=False)
            self.bar.reset(total=self.bar.total)
            self.last = 0.0

    def write(self, text: str) -> None:
        """Print ``text`` to stderr above the bar."""
        if self.bar is not None:
            self.bar.write(text, file=sys.stderr)
        else:
            print(text, file=sys.stderr)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _summary(ds, model) -> str:
    from .analysis.statistics import describe
    lines = [f"Case {model.name!r}: {ds.sizes['time']} outputs over {float(ds.time[-1]):.1f} s; "
             f"{ds.attrs['integrator']} took {ds.attrs['integrator_steps']} steps "
             f"({ds.attrs['integrator_rejected_steps']} rejected) in {ds.attrs['integration_wall_time_s']:.2f} s, "
             f"real-time factor {ds.attrs['real_time_factor']:.0f}",
             "",
             f"{'body':<12}{'dof':<7}{'mean':>12}{'std':>12}{'min':>12}{'max':>12}{'sig. ampl.':>12}  unit"]
    t = ds.time.values
    for body in ds.body.values:
        for k, dof in enumerate(ds.dof.values):
            x = ds.motion.sel(body=body, dof=dof).values
            unit = "m" if k < 3 else "deg"
            scale = 1.0 if k < 3 else 180 / np.pi
            s = describe(t, x * scale)
            lines.append(f"{str(body):<12}{str(dof):<7}{s['mean']:12.4g}{s['std']:12.4g}{s['min']:12.4g}"
                         f"{s['max']:12.4g}{s['significant_amplitude']:12.4g}  {unit}")
    if ds.sizes.get("connection", 0):
        lines.append("")
        lines.append(f"{'connection':<12}{'mean':>14}{'min':>14}{'max':>14}  unit")
        for c in ds.connection.values:
            f = ds.connection_force.sel(connection=c).values
            lines.append(f"{str(c):<12}{f.mean():14.5g}{f.min():14.5g}{f.max():14.5g}  N")
    if ds.sizes.get("line", 0):
        lines.append("")
        lines.append(f"{'line':<12}{'fairlead mean':>14}{'max':>14}{'anchor max':>14}  unit")
        for name in ds.line.values:
            f = ds.line_tension.sel(line=name)
            lines.append(f"{str(name):<12}{float(f.sel(end='fairlead').mean()):14.5g}"
                         f"{float(f.sel(end='fairlead').max()):14.5g}{float(f.sel(end='anchor').max()):14.5g}  N")
    if ds.sizes.get("fender", 0):
        lines.append("")
        lines.append(f"{'fender':<12}{'max force':>14}{'max deflection':>16}  unit")
        for name in ds.fender.values:
            lines.append(f"{str(name):<12}{float(ds.fender_force.sel(fender=name).max()):14.5g}"
                         f"{float(ds.fender_deflection.sel(fender=name).max()):16.4g}  N, m")
    if ds.sizes.get("event", 0):
        kinds, counts = np.unique(ds.event_kind.values, return_counts=True)
        lines.append("")
        lines.append("events: " + ", ".join(f"{n} {k}" for k, n in zip(kinds, counts)))
        for k in np.flatnonzero(ds.event_kind.values == "break"):
            lines.append(f"  {str(ds.event_object.values[k])} broke at t = {float(ds.event_time[k]):.6g} s "
                         f"({float(ds.event_value[k]):.5g} N)")
    return "\n".join(lines)


def _rao_comparison(ds, model) -> str | None:
    """For a regular-wave run: RAOs from the last six periods beside the frequency domain."""
    from .analysis.harmonics import harmonic_amplitude
    from .frequency import response_amplitude_operators
    waves = model.waves
    if len(waves.omega) != 1 or model.hydro_database is None or waves.amplitude[0] == 0:
        return None
    omega, beta = float(waves.omega[0]), float(waves.direction[0])
    t = ds.time.values
    if t[-1] < 6 * 2 * np.pi / omega + model.settings.ramp_duration:
        return None
    eta = harmonic_amplitude(t, ds.wave_elevation.values, omega, n_periods=6)
    fd = response_amplitude_operators(model, [omega], [beta]).rao.values[0, 0]
    lines = [f"RAOs at {omega:.4g} rad/s, direction {np.degrees(beta):.0f} deg (time domain: DFT over the "
             "last 6 periods; frequency domain: same linear model)",
             f"{'body':<12}{'dof':<7}{'|RAO| TD':>12}{'|RAO| FD':>12}{'phase TD':>10}{'phase FD':>10}  unit"]
    for b, body in enumerate(ds.body.values):
        for k, dof in enumerate(ds.dof.values):
            x = harmonic_amplitude(t, ds.motion.sel(body=body, dof=dof).values, omega, n_periods=6)
            td = x / eta
            unit = "m/m" if k < 3 else "deg/m"
            scale = 1.0 if k < 3 else 180 / np.pi
            lines.append(f"{str(body):<12}{str(dof):<7}{abs(td) * scale:12.4g}{abs(fd[b, k]) * scale:12.4g}"
                         f"{np.degrees(np.angle(td)):10.1f}{np.degrees(np.angle(fd[b, k])):10.1f}  {unit}")
    return "\n".join(lines)


# -- commands -----------------------------------------------------------------------------------
def cmd_run(args) -> int:
    loaded = _load(args.case, args.example)
    if getattr(args, "own_process", False) and loaded.case.discrete_hook is None:
        from .optional_imports import without_dask
        without_dask()              # a run holds no dask array: xarray need not import dask
    from .model.compile import compile_case
    from .simulate import simulate
    started = time.perf_counter()
    model = compile_case(loaded, progress=not args.quiet)
    startup = time.perf_counter() - started
    output = Path(args.output or f"{model.name}.nc")
    _check_output_path(output)         # before the run, not after hours of it
    bar = _ProgressBar(model.settings.duration, enabled=not args.quiet)
    from .results.stream import ResultsStream
    from .engines import first_run

    def run_on(engine: str, progress):
        stream = ResultsStream(output, attributes={"startup_time_s": startup})    # written while it runs
        try:
            return simulate(model, progress=progress, output=stream, engine=engine)
        except first_run.KernelsReady:
            stream.discard()
            bar.restart()
            raise

    try:
        with _terminate_as_interrupt():
            if first_run.wanted(model):
                watch = first_run.CompileWatch(first_run.start_compile())
                print("flotilla: the compiled kernels are not in this machine's numba cache yet. They are compiling "
                      "in the background, once per installation (a few minutes; later runs load them in a second). "
                      "Meanwhile this run goes on the reference engine, and moves to the compiled engine if they "
                      "are ready first.", file=sys.stderr)
                bar.label = "simulating on the reference engine while the kernels compile"

                def shown(p) -> None:
                    if watch.compiled_functions and bar.label != "simulating":
                        from .jit import compile_share
                        share = compile_share(watch.compiled_functions)
                        bar.label = f"simulating on the reference engine while the kernels compile ({share} %)"
                    bar(p)

                ds = first_run.run_while_compiling(model, watch, run_on, progress=shown,
                                                   note=lambda text: bar.write(text))
                if watch.failed():
                    print(f"flotilla: warning: the background compile failed; see {first_run.log_path()} "
                          "('flotilla compile' tries again)", file=sys.stderr)
            else:
                ds = run_on("auto", bar)
    except (SimulationError, RunInterrupted) as stop:
        bar.close()
        return _stopped_run(stop, output, startup)
    finally:
        bar.close()
    print(_summary(ds, model))
    comparison = _rao_comparison(ds, model)
    if comparison:
        print()
        print(comparison)
    print(f"\nStart-up (case, database, kernels) {startup:.2f} s. Results written to {output}")
    if args.plot:
        from .plotting import plot_motions
        plot_motions(ds, args.plot)
        print(f"Plot written to {args.plot}")
    return 0


EXIT_RUN_STOPPED = 3
"""Exit status of ``flotilla run`` when the simulation stopped numerically (capsize, non-finite
state, a line that failed): the results up to the stop are in the ``.partial.nc`` file. Input
errors exit 1 and write nothing; Ctrl-C exits 130, SIGTERM 143, both after writing the partial file."""


class _terminate_as_interrupt:
    """Within it, SIGTERM raises KeyboardInterrupt (so a run killed by a batch system keeps its
    results as Ctrl-C does); ``signal_number`` says which signal came."""

    signal_number = None

    def __enter__(self):
        import signal
        _terminate_as_interrupt.signal_number = None
        self._previous = None
        try:
            self._previous = signal.signal(signal.SIGTERM, self._handler)
        except ValueError:                  # not the main thread: leave SIGTERM alone
            self._previous = None
        return self

    def _handler(self, number, frame):
        _terminate_as_interrupt.signal_number = number
        raise KeyboardInterrupt

    def __exit__(self, *exc):
        import signal
        if self._previous is not None:
            signal.signal(signal.SIGTERM, self._previous)
        return False


def _check_output_path(output: Path) -> None:
    """A FlotillaError if the results cannot be written at ``output``: a folder there, or a
    folder (the nearest existing one) this user cannot write into."""
    import os
    if output.is_dir():
        raise FlotillaError(f"output {str(output)!r} is a folder; give the results file's name")
    folder = output.parent if str(output.parent) else Path(".")
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    if not folder.is_dir():
        raise FlotillaError(f"output {str(output)!r}: {str(folder)!r} is not a folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise FlotillaError(f"output {str(output)!r}: folder {str(folder)!r} is not writable")


def _partial_path(output: Path) -> Path:
    """Where the results of a run that stopped go: ``<output stem>.partial.nc`` beside ``output``
    (a complete results file at ``output`` is never replaced by a partial one)."""
    return output.with_name(output.stem + ".partial" + (output.suffix or ".nc"))


def _stopped_run(stop, output: Path, startup: float) -> int:
    """Report a run that stopped (SimulationError or RunInterrupted), write its partial results."""
    import signal
    from .results.dataset import write_netcdf
    interrupted = isinstance(stop, RunInterrupted)
    if interrupted:
        terminated = _terminate_as_interrupt.signal_number == signal.SIGTERM
        print(f"flotilla: {'terminated' if terminated else 'interrupted'}: {stop}", file=sys.stderr)
    else:
        print(f"flotilla: error: {stop}", file=sys.stderr)
    if stop.results is not None:
        path = stop.results.encoding.get("source")         # a streamed run's partial file
        if path is not None:
            path = Path(path)
        else:
            stop.results.attrs["startup_time_s"] = startup
            path = write_netcdf(stop.results, _partial_path(output))
        print(f"flotilla: the results up to t = {float(stop.results.time[-1]):.6g} s "
              f"(status: {stop.results.attrs['status']}) are in {path}", file=sys.stderr)
    if interrupted:
        return 143 if _terminate_as_interrupt.signal_number == signal.SIGTERM else 130
    return EXIT_RUN_STOPPED


def cmd_examples(args) -> int:
    from .examples import example_description, example_names
    for name in example_names():
        print(f"{name:<22}{example_description(name)}")
    return 0


def _parse_range(text: str, what: str) -> np.ndarray:
    try:
        start, stop, count = text.split(":")
        return np.linspace(float(start), float(stop), int(count))
    except ValueError:
        raise FlotillaError(f"--{what} expects START:STOP:COUNT, got {text!r}") from None


def cmd_rao(args) -> int:
    from .frequency import natural_frequencies, response_amplitude_operators
    from .model.compile import compile_case
    from .results.dataset import write_netcdf
    from .results.complex_io import complex_to_real
    loaded = _load(args.case, args.example)
    model = compile_case(loaded, progress=not args.quiet)
    db = model.hydro_database
    if db is None:
        raise FlotillaError("the case has no hydrodynamic database, so no RAOs")
    omega = _parse_range(args.frequencies, "frequencies") if args.frequencies else db.omega
    if np.min(omega) < db.omega[0] * (1 - 1e-9) or np.max(omega) > db.omega[-1] * (1 + 1e-9):
        raise FlotillaError(f"--frequencies: {np.min(omega):.6g} to {np.max(omega):.6g} rad/s is outside the "
                            f"hydrodynamic database's range {db.omega[0]:.6g} to {db.omega[-1]:.6g} rad/s "
                            "(no extrapolation)")
    if args.directions:
        try:
            directions = np.radians([float(d) for d in args.directions.split(",")])
        except ValueError:
            raise FlotillaError(f"--directions expects comma-separated angles [deg], got {args.directions!r}") from None
    elif len(model.waves.direction):
        directions = np.unique(model.waves.direction)
    else:
        directions = db.directions
    ds = response_amplitude_operators(model, omega, directions)
    frequencies, _ = natural_frequencies(model)
    ds.attrs["natural_frequencies_rad_s"] = frequencies
    if model.second_order_loads.coefficients is not None:   # the drift report (frequency.drift)
        from .frequency.drift import drift_report
        report = drift_report(model, loaded.case.waves)
        ds = ds.merge(report, combine_attrs="no_conflicts")
        if "mean_drift_force" in report:
            print("Mean drift of the sea [N, N m]: " + "; ".join(
                f"{body}: " + ", ".join(f"{v:.4g}" for v in report.mean_drift_force.sel(body=body).values)
                for body in report.body.values))
    output = Path(args.output or f"{model.name}_rao.nc")
    write_netcdf(complex_to_real(ds), output)
    print("Undamped natural periods [s]: " + ", ".join(
        f"{2 * np.pi / w:.2f}" if w > 0 else "inf" for w in frequencies))
    print(f"RAOs at {len(omega)} frequencies x {len(directions)} directions written to {output}")
    return 0


def _matrix_text(matrix: np.ndarray, labels: list[str], unit: str) -> list[str]:
    """Rows of a labelled matrix: one line per row, %11.4g entries (below 1e-10 of the largest: 0)."""
    matrix = np.where(np.abs(matrix) < 1e-10 * np.abs(matrix).max(initial=0.0), 0.0, matrix) + 0.0
    dofs = [label.split(".")[-1][:5] for label in labels]
    width = max(len(label) for label in labels) + 2
    out = [" " * width + "".join(f"{d:>11}" for d in dofs) + f"   [{unit}]"]
    for label, row in zip(labels, matrix):
        out.append(f"{label:<{width}}" + "".join(f"{v:11.4g}" for v in row))
    return out


def _equilibrium_text(eq, model) -> str:
    lines = [f"Static equilibrium of {model.name!r}: {eq.iterations} Newton iterations; every residual is below "
             f"{eq.force_tolerance:.3g} N and {eq.moment_tolerance:.3g} N m (1e-6 of the weight "
             f"{eq.weight:.4g} N, x {eq.length_scale:.3g} m for moments)", "",
             f"{'body':<12}{'x':>10}{'y':>10}{'z':>10}{'roll':>9}{'pitch':>9}{'yaw':>9}{'dx':>10}{'dy':>10}{'dz':>10}"
             f"{'|F| res.':>11}{'|M| res.':>11}",
             f"{'':<12}{'[m]':>10}{'[m]':>10}{'[m]':>10}{'[deg]':>9}{'[deg]':>9}{'[deg]':>9}{'[m]':>10}{'[m]':>10}"
             f"{'[m]':>10}{'[N]':>11}{'[N m]':>11}"]
    for b, name in enumerate(eq.body_names):
        x, angles, d, r = eq.position[b], np.degrees(eq.euler[b]), eq.displacement[b], eq.residual[b]
        lines.append(f"{name:<12}{x[0]:10.4f}{x[1]:10.4f}{x[2]:10.4f}{angles[0]:9.4f}{angles[1]:9.4f}{angles[2]:9.4f}"
                     f"{d[0]:10.4f}{d[1]:10.4f}{d[2]:10.4f}{np.abs(r[:3]).max():11.3g}{np.abs(r[3:]).max():11.3g}")
    if eq.neutral:
        lines += ["", "No restoring (kept at the start value): " + ", ".join(eq.neutral)]
    labels = eq.dof_labels
    unit = "N/m, N/rad; N m/m, N m/rad"
    lines += ["", "Linearised mooring stiffness K = -dF/dx of the connections at equilibrium "
              "(rows: forces and moments about the CoGs; columns: translations and rotations, global axes)"]
    if len(labels) <= 12:
        lines += _matrix_text(eq.mooring_stiffness, labels, unit)
    else:
        lines.append("(each body's 6 x 6 block; the full matrix is in --output)")
        for b in range(len(eq.body_names)):
            block = slice(6 * b, 6 * b + 6)
            lines += _matrix_text(eq.mooring_stiffness[block, block], labels[block], unit)
    return "\n".join(lines)


def cmd_equilibrium(args) -> int:
    from .model.compile import compile_case
    from .statics import find_equilibrium
    output = Path(args.output) if args.output else None
    if output is not None and output.suffix.lower() not in (".nc", ".yaml", ".yml"):
        raise FlotillaError(f"--output: {str(output)!r} must end in .nc (netCDF) or .yaml")
    loaded = _load(args.case, args.example)
    model = compile_case(loaded, progress=not args.quiet)
    eq = model.equilibrium if model.equilibrium is not None else find_equilibrium(model)
    print(_equilibrium_text(eq, model))
    if output is not None:
        if output.suffix.lower() == ".nc":
            from .results.dataset import write_netcdf
            write_netcdf(eq.to_dataset(), output)
        else:
            import yaml
            output.parent.mkdir(parents=True, exist_ok=True)
            output.write_text(yaml.safe_dump(eq.to_dict(), sort_keys=False))
        print(f"\nEquilibrium and stiffness matrices written to {output}")
    return 0


def _check_results(ds, path: str) -> None:
    missing = [name for name in ("time", "body", "dof", "motion") if name not in ds.variables]
    if missing:
        raise FlotillaError(f"{path!r} is not a Flotilla results file (written by 'flotilla run'): "
                            f"it has no {', '.join(missing)}")


def cmd_stats(args) -> int:
    from .analysis.statistics import describe
    from .results.dataset import read_results
    ds = read_results(args.results)
    _check_results(ds, args.results)
    t = ds.time.values
    print(f"{'body':<12}{'dof':<7}{'mean':>12}{'std':>12}{'min':>12}{'max':>12}{'sig. ampl.':>12}{'Tz [s]':>9}  unit")
    for body in ds.body.values:
        for k, dof in enumerate(ds.dof.values):
            scale = 1.0 if k < 3 else 180 / np.pi
            s = describe(t, ds.motion.sel(body=body, dof=dof).values * scale)
            tz = s.get("zero_upcrossing_period", float("nan"))
            print(f"{str(body):<12}{str(dof):<7}{s['mean']:12.4g}{s['std']:12.4g}{s['min']:12.4g}{s['max']:12.4g}"
                  f"{s['significant_amplitude']:12.4g}{tz:9.3g}  {'m' if k < 3 else 'deg'}")
    if args.extremes:
        from .report.extremes_table import extremes_rows, format_extremes
        exceedances = _extreme_options(args)
        try:
            rows = extremes_rows(ds, args.duration, exceedances, args.transient)
        except ValueError as error:
            raise FlotillaError(f"--transient: {error}") from None
        print()
        print(format_extremes(rows, exceedances, args.duration))
    return 0


def _extreme_options(args) -> tuple[float, ...]:
    """The exceedance probabilities of ``--exceedance`` (default 0.1), checked with ``--duration``."""
    exceedances = tuple(args.exceedance or (0.1,))
    for p in exceedances:
        if not 0.0 < p < 1.0:
            raise FlotillaError(f"--exceedance: {p!r} is not a probability in (0, 1)")
    if not args.duration > 0.0:
        raise FlotillaError(f"--duration: {args.duration!r} s is not a positive duration")
    return exceedances


def cmd_report(args) -> int:
    source = Path(args.source)
    if source.is_dir():
        from .report import write_study_report
        output = write_study_report(source, args.output or source / "report.html")
    else:
        from .report import write_results_report
        exceedances = _extreme_options(args)
        from .results.dataset import read_results
        _check_results(read_results(source), args.source)
        try:
            output = write_results_report(source, args.output or source.with_suffix(".html"), args.duration,
                                          exceedances, args.transient)
        except ValueError as error:
            raise FlotillaError(f"--transient: {error}") from None
    print(f"Report written to {output}")
    return 0


def cmd_plot(args) -> int:
    from .plotting import plot_motions
    from .results.dataset import read_results
    ds = read_results(args.results)
    _check_results(ds, args.results)
    plot_motions(ds, args.output)
    print(f"Plot written to {args.output}")
    return 0


def cmd_bem(args) -> int:
    from .hydro.capytaine_io import write_database
    from .model.compile import load_hydrodynamics
    loaded = _load(args.case, args.example)
    if loaded.case.hydrodynamics is None or loaded.case.hydrodynamics.bem is None:
        raise FlotillaError("hydrodynamics.bem: the case has no BEM settings to compute a database from")
    db = load_hydrodynamics(loaded, progress=not args.quiet)
    output = Path(args.output or f"{loaded.case.name}_hydro.nc")
    write_database(db, output)
    print(f"Hydrodynamic database ({db.n_bodies} bodies, {len(db.omega)} frequencies, "
          f"{len(db.directions)} directions) written to {output}")
    return 0


def cmd_vlfs(args) -> int:
    import yaml
    from .vlfs import GridLayout, grid_case, parse_modules
    try:
        nx, ny = parse_modules(args.modules)
    except ValueError as exc:
        raise FlotillaError(str(exc)) from None
    layout = GridLayout(nx, ny, gap=args.gap, hinged=not args.no_hinges)
    if args.database:
        hydro = {"database": args.database}
    else:
        hydro = {"bem": {"frequencies": {"start": 0.1, "stop": 2.5, "count": 25}, "directions": [180.0],
                         "panel_size": args.panel_size}}
    hydro["interaction"] = not args.no_interaction
    case = grid_case(layout, hydrodynamics=hydro)
    output = Path(args.output or f"vlfs_{nx}x{ny}.yaml")
    output.write_text("# Written by 'flotilla vlfs'; see flotilla/vlfs.py for the layout rules.\n"
                      + yaml.safe_dump(case, sort_keys=False))
    print(f"{nx} x {ny} module grid ({nx * ny} bodies, {len(case.get('joints', []))} hinges, "
          f"{len(case['connections'])} springs) written to {output}")
    return 0


def cmd_dp_capability(args) -> int:
    from .control.capability import capability, plot_capability, time_domain_check
    from .simulate import simulate
    from .model.compile import compile_case
    loaded = _load(args.case, args.example)
    model = compile_case(loaded, progress=not args.quiet)
    if not model.dynamic_positioning:
        raise FlotillaError("dynamic_positioning: the case has no DP system")
    if model.wind is None:
        raise FlotillaError("environment.wind: the capability needs the case's wind (and the DP body's wind_load)")
    directions = np.arange(0.0, 360.0, args.step)
    failed = tuple(name.strip() for name in args.failed.split(",")) if args.failed else ()
    stem = Path(args.output or f"{loaded.case.name}_dp_capability")
    from .model.dp_wave_drift import capability_wave_drift
    for system in model.dynamic_positioning:
        wave_drift = capability_wave_drift(loaded, model, system)
        if wave_drift is not None:
            print(f"mean wave drift of {system.body_name!r} from {wave_drift.source}")
        speeds = capability(model, system, directions, failed, wave_drift)
        table = stem.with_name(f"{stem.stem}_{system.body_name}.csv")
        rows = "\n".join(f"{d:g},{v:.6g}" for d, v in zip(directions, speeds))
        table.write_text("direction_deg,wind_speed_m_s\n" + rows + "\n")
        plot_capability(directions, speeds, table.with_suffix(".png"), f"{system.body_name}: largest wind speed [m/s]")
        print(f"DP capability of {system.body_name!r} ({len(directions)} directions, lowest "
              f"{np.min(speeds):.3g} m/s) written to {table} and {table.with_suffix('.png')}")
        for text in (args.time_domain.split(",") if args.time_domain else ()):
            direction = float(text)
            limit = float(capability(model, system, np.array([direction]), failed, wave_drift)[0])
            if not np.isfinite(limit):
                print(f"  {direction:g} deg: no finite limit, no time-domain check")
                continue
            turned = None
            if model.waves.n_components:          # the waves turn too: recompile (model.dp_environment)
                from .model.dp_environment import turned_model
                turned = lambda d, v: turned_model(loaded, d, v)  # noqa: E731
            check = time_domain_check(simulate, model, system, direction, args.fraction * limit, args.duration,
                                      turned)
            print(f"  time domain at {direction:g} deg, wind {check['wind_speed']:.3g} m/s "
                  f"({args.fraction:g} of the static limit): largest offset {check['max_distance']:.3g} m, "
                  f"heading error {check['max_heading_error_deg']:.3g} deg, utilisation {check['utilisation']:.3g}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="flotilla", description="Time-domain simulation of interacting "
                                     "floating bodies (Cummins equation, 6N DOF).")
    parser.add_argument("--version", action="version", version=f"flotilla {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress messages")
    sub = parser.add_subparsers(dest="command", required=True)

    def case_arguments(p):
        p.add_argument("case", nargs="?", help="YAML case file")
        p.add_argument("--example", help="a built-in example instead of a case file")
        p.add_argument("-o", "--output", help="output file")
        p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")

    p = sub.add_parser("run", help="run a time-domain simulation")
    case_arguments(p)
    p.add_argument("--plot", help="also write a motion plot (PNG) to this path")
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("compile", help="compile the compiled engine's kernels into numba's cache (once per machine)")
    p.set_defaults(func=cmd_compile)
    p = sub.add_parser("examples", help="list the built-in examples")
    p.set_defaults(func=cmd_examples)
    p = sub.add_parser("rao", help="frequency-domain RAOs of the linearised model")
    case_arguments(p)
    p.add_argument("--frequencies", help="START:STOP:COUNT [rad/s] (default: the database's)")
    p.add_argument("--directions", help="comma-separated wave directions [deg] (default: the case's waves)")
    p.set_defaults(func=cmd_rao)
    p = sub.add_parser("equilibrium", help="static equilibrium and the linearised mooring stiffness there")
    case_arguments(p)
    p.set_defaults(func=cmd_equilibrium)
    p = sub.add_parser("stats", help="statistics of a results file")
    p.add_argument("results")
    p.add_argument("--extremes", action="store_true",
                   help="also the most probable maximum and exceedance levels of every record")
    p.add_argument("--duration", type=float, default=10800.0, help="duration the extremes are for [s] (10800)")
    p.add_argument("--exceedance", type=float, action="append",
                   help="probability that the record's maximum exceeds the level (repeatable; 0.1)")
    p.add_argument("--transient", type=float, default=0.0, help="seconds cut from the start for the extremes (0)")
    p.set_defaults(func=cmd_stats)
    p = sub.add_parser("report", help="a self-contained HTML report of a results file or a study folder")
    p.add_argument("source", help="a results file (out.nc) or a study folder (study_out/)")
    p.add_argument("-o", "--output", help="the HTML file (default: out.html beside the results, "
                                          "report.html in the study folder)")
    p.add_argument("--duration", type=float, default=10800.0, help="duration the extremes are for [s] (10800)")
    p.add_argument("--exceedance", type=float, action="append",
                   help="probability that the record's maximum exceeds the level (repeatable; 0.1)")
    p.add_argument("--transient", type=float, default=0.0, help="seconds cut from the start for spectra and extremes")
    p.set_defaults(func=cmd_report)
    p = sub.add_parser("plot", help="plot the motions of a results file")
    p.add_argument("results")
    p.add_argument("-o", "--output", default="motions.png")
    p.set_defaults(func=cmd_plot)
    p = sub.add_parser("vlfs", help="write the case file of a grid of hinged modules (VLFS)")
    p.add_argument("--modules", required=True, help="grid size NXxNY, e.g. 4x2")
    p.add_argument("--gap", type=float, default=7.56, help="gap between modules [m]")
    p.add_argument("--no-hinges", action="store_true", help="stiff springs instead of hinges along x")
    p.add_argument("--no-interaction", action="store_true", help="one module's hydrodynamics at every position")
    p.add_argument("--database", help="use this hydrodynamic database instead of a BEM run")
    p.add_argument("--panel-size", type=float, default=6.0, help="BEM panel size [m] (default 6)")
    p.add_argument("-o", "--output", help="case file to write")
    p.set_defaults(func=cmd_vlfs)
    p = sub.add_parser("study", help="run a study (a base case with varied values) on Dask; summary and extremes")
    p.add_argument("study", nargs="?", help="YAML study file (docs/study_file.md)")
    p.add_argument("--example", help="run a built-in study instead (space_at_sea: docs/examples.md)")
    p.add_argument("--output", help="with --example: its output folder (default NAME_out)")
    p.add_argument("--workers", type=int, help="worker processes of the local Dask cluster (default: CPU count)")
    p.add_argument("--scheduler", help="address of a running Dask scheduler instead of a local cluster")
    p.add_argument("--summary-only", action="store_true", help="run nothing; rebuild the summary from the files")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_study)
    p = sub.add_parser("dp-capability", help="static DP capability: the largest wind per direction (CSV, polar PNG)")
    case_arguments(p)
    p.add_argument("--step", type=float, default=10.0, help="direction step [deg] (default 10)")
    p.add_argument("--failed", help="comma-separated thrusters left out (a failure case)")
    p.add_argument("--time-domain", help="comma-separated directions [deg]: also run the case there (level 3)")
    p.add_argument("--fraction", type=float, default=0.9, help="wind of the time-domain runs: this fraction of "
                   "the static limit (default 0.9)")
    p.add_argument("--duration", type=float, help="duration of the time-domain runs [s] (default: the case's)")
    p.set_defaults(func=cmd_dp_capability)
    p = sub.add_parser("bem", help="compute the hydrodynamic database of a case with Capytaine")
    case_arguments(p)
    p.set_defaults(func=cmd_bem)
    p = sub.add_parser("view", help="write a self-contained HTML page replaying a results file in 3-D")
    p.add_argument("results")
    p.add_argument("-o", "--output", help="page to write (default: the results file's name with .html)")
    p.set_defaults(func=cmd_view)
    return parser


def cmd_view(args) -> int:
    from .view import write_view
    print(f"wrote {write_view(args.results, args.output)}")
    return 0


def cmd_study(args) -> int:
    from .study import run_study
    if args.example is not None or args.study is None:
        return cmd_example_study(args)
    outcome = run_study(args.study, workers=args.workers, scheduler=args.scheduler, progress=not args.quiet,
                        summary_only=args.summary_only)
    runs = len(outcome.records)
    print(f"Study {args.study}: {runs} runs; {outcome.ran} ran now, {outcome.skipped} were done before, "
          f"{outcome.failed} failed")
    for record in outcome.records:
        if record["status"] != "done":
            print(f"  run {record['index']}: {record['status']}: {record['message']}")
    print(f"Summary and plots written to {outcome.study.output}")
    return 0


def cmd_example_study(args) -> int:
    """``flotilla study --example NAME``: a built-in study and its RAO table (study/space_at_sea.py)."""
    from .study.space_at_sea import run_example_study
    if args.example is None or args.study is not None or args.summary_only:
        raise FlotillaError("give a study file, or --example NAME (built-in studies: space_at_sea), "
                            "not both; --summary-only needs a study file")
    result = run_example_study(args.example, args.output, workers=args.workers, scheduler=args.scheduler,
                               progress=not args.quiet)
    runs = sum(len(outcome.records) for outcome in result.outcomes)
    failed = [r for outcome in result.outcomes for r in outcome.records if r["status"] != "done"]
    print(f"Study --example {args.example}: {runs} runs, {len(failed)} not done")
    for record in failed:
        print(f"  run {record['index']}: {record['status']}: {record['message']}")
    print("Written: " + ", ".join(str(path) for path in result.files))
    return 0


def cmd_compile(args) -> int:
    from .engines.compiled import compile_kernels
    bar = _ProgressBar(1.0, enabled=sys.stderr.isatty())

    def shown(p) -> None:
        bar(p)
        if bar.bar is None and p.compiled_functions:    # no terminal (a background compile): its log
            from .engines.first_run import PROGRESS_LINE
            print(f"{PROGRESS_LINE}{p.compiled_functions}", flush=True)

    try:
        wall = compile_kernels(progress=shown)
    finally:
        bar.close()
    print(f"compiled engine kernels ready in {wall:.1f} s (numba cache)")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    args.own_process = argv is None     # the program itself (not a call from Python): cmd_run may keep dask out
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    warnings.simplefilter("default")
    warnings.formatwarning = lambda message, category, *rest, **kw: f"flotilla: warning: {message}\n"
    global _FINISHED_COMMAND
    _FINISHED_COMMAND = args.command
    try:
        return args.func(args)
    except FlotillaError as exc:
        print(f"flotilla: error: {exc}", file=sys.stderr)
        return 1
    except OSError as exc:
        where = f": {exc.filename!r}" if exc.filename else ""
        print(f"flotilla: error: {exc.strerror or exc}{where}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("flotilla: interrupted", file=sys.stderr)
        return 130


def program() -> None:
    """The ``flotilla`` program (``python -m flotilla.cli``, the installed script): :func:`main`
    on ``sys.argv``, then its exit status. After ``run`` the process ends without the
    interpreter's teardown (``os._exit``, once the output streams and the logs are flushed): its
    results are written and closed by then, and the teardown would only free the memory of the
    compiled kernels that numba loaded, a share of the command's time that the system's exit
    does at once (benchmarks/results.md)."""
    code = main()
    if _FINISHED_COMMAND == "run":
        import os
        logging.shutdown()
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    sys.exit(code)


_FINISHED_COMMAND: str | None = None
"""The command :func:`main` last ran (for :func:`program`)."""


if __name__ == "__main__":
    program()
