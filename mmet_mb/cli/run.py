"""``mmet-mb run``: simulate a model and write a results file; with a release or breaking sub-spans."""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import ParameterError, SimulationDiverged
from .options import check_output, parameters_from, release_of

EXIT_OVERSTRESSED = 3     # run: the tether's stress exceeded its strength; the run stopped there (README)


def cmd_run(args) -> int:
    from ..interrupts import exit_code, stop_on_signals
    from ..models import build
    from ..outputs import RunOutputs
    from ..simulation import Checkpoint, simulate
    out = Path(args.out)
    check_output(out)
    params = parameters_from(args)
    every = args.checkpoint_every
    if every is not None and not 0 < every <= 1e5:          # also NaN
        raise ParameterError(f"--checkpoint-every {every:g} is outside the allowed range (0, 1e5] orbits")
    if args.release_at_time is not None or args.release_when is not None:
        with RunOutputs(out, figures=_path(args.figures)) as outputs:
            return _cmd_run_release(args, params, outputs)
    if params.tether.break_at_strength:
        with RunOutputs(out, figures=_path(args.figures)) as outputs:
            return _cmd_run_breaks(args, params, outputs)
    checkpoint_path = Path(args.checkpoint) if args.checkpoint else out.with_suffix(".checkpoint")
    uses_checkpoint = every is not None or args.resume
    with RunOutputs(out, checkpoint_path if uses_checkpoint else None, _path(args.figures)) as outputs:
        scene = build(args.model, params)
        checkpoint = Checkpoint(str(checkpoint_path), every) if every is not None else None
        try:
            results = simulate(scene, args.orbits, progress=False if args.no_progress else None,
                               checkpoint=checkpoint, resume=str(checkpoint_path) if args.resume else None)
        except SimulationDiverged as err:
            if err.partial is not None and err.partial.ds.sizes.get("t", 0):
                with stop_on_signals():                  # a signal waits for the file (the run is over)
                    saved = outputs.save(err.partial, outputs.partial)
                raise SimulationDiverged(f"{err} (samples up to the failure saved in {saved})") from None
            raise
        with stop_on_signals():                          # a signal waits for the file (the run is over)
            outputs.save(results)
            status = results.ds.attrs.get("status", "complete")
            outputs.finish(status)
        if status == "interrupted":                      # one line: where the samples are, how to go on
            print(f"mmet-mb: {outputs.interrupted_line(results, args.argv)}", file=sys.stderr)
            return exit_code(results.ds.attrs.get("interrupted_by"))
        print(f"{args.model}: {len(results.t)} samples to Tn = {results.orbits[-1]:.4g} "
              f"(t = {results.t[-1]:.6g} s, step {results.ds.attrs['step_s']:.4g} s, {status}) → {out}")
        if "stress_max" in results:
            print(f"peak tether stress {float(results['stress_max'].max()):.4g} Pa")
        if status == "overstressed":
            print(f"mmet-mb: {results.ds.attrs['status_reason']}; the run stopped there, samples up to it → {out} "
                  f"(exit {EXIT_OVERSTRESSED}; --set tether.break_at_strength=true lets the sub-span break and the run "
                  "go on)", file=sys.stderr)
        _figures(results, args.figures)
    return EXIT_OVERSTRESSED if status == "overstressed" else 0


def _path(text: str | None) -> Path | None:
    return Path(text) if text else None


def _figures(results, folder: str | None) -> None:
    """Write the figures of ``results`` into ``folder`` (if given); a failure is one line (the results are saved)."""
    if not folder:
        return
    from ..figures import write_figures
    from ..files import OutputError
    try:
        paths = write_figures(results, folder)
    except OSError as err:
        raise OutputError(f"--figures {folder}: {err.strerror or err} (the results file is written)") from None
    print(f"{len(paths)} figures → {folder}")


def _cmd_run_release(args, params, outputs) -> int:
    """``run`` with --release-at-time / --release-when: run, cut the tether, free flight (mmet_mb.release)."""
    import warnings
    from ..release import release_table, simulate_with_release
    out = outputs.out
    if args.checkpoint_every is not None or args.resume:
        raise ParameterError("--checkpoint-every / --resume do not combine with a release")
    release, orbits = release_of(args)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        results = simulate_with_release(args.model, params, orbits, release, args.after_orbits,
                                        progress=False if args.no_progress else None)
    outputs.save(results)
    print(release_table(results))
    for w in caught:
        print(f"mmet-mb: warning: {w.message}", file=sys.stderr)
    attrs = results.ds.attrs
    print(f"{args.model}: released at t = {attrs['release_time_s']:.6g} s (Tn = {attrs['release_orbits']:.6g}), "
          f"free flight to Tn = {results.orbits[-1]:.6g} (step {attrs['after_step_s']:.4g} s, {attrs['status']}) → {out}")
    _figures(results, args.figures)                           # includes the post-release orbits
    return 130 if attrs["status"] == "interrupted" else 0


def _cmd_run_breaks(args, params, outputs) -> int:
    """``run`` with tether.break_at_strength = true: an overstressed sub-span breaks and the run goes on."""
    from ..release import simulate_with_breaks
    out = outputs.out
    if args.checkpoint_every is not None or args.resume:
        raise ParameterError("--checkpoint-every / --resume do not combine with tether.break_at_strength = true")
    results = simulate_with_breaks(args.model, params, args.orbits, progress=False if args.no_progress else None)
    outputs.save(results)
    attrs = results.ds.attrs
    for n in range(1, int(attrs.get("break_count", 0)) + 1):
        g = lambda key: attrs[f"break_{n}_{key}"]  # noqa: E731
        print(f"sub-span {g('subspan')} broke at t = {g('time_s'):.6g} s (Tn = {g('orbits'):.4g}): stress "
              f"{g('stress_Pa'):.4g} Pa > strength {g('strength_Pa'):.4g} Pa; {g('freed')} free on a = "
              f"{g('payload_a_m') / 1e3:.1f} km, e = {g('payload_e'):.4f}, perigee {g('payload_r_per_m') / 1e3:.1f} km")
    print(f"{args.model}: {len(results.t)} samples to Tn = {results.orbits[-1]:.4g} (t = {results.t[-1]:.6g} s, "
          f"step {attrs['step_s']:.4g} s, {attrs['status']}, {attrs.get('break_count', 0)} break(s)) → {out}")
    _figures(results, args.figures)
    return {"interrupted": 130, "overstressed": EXIT_OVERSTRESSED}.get(attrs["status"], 0)
