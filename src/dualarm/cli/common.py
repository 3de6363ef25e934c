"""What every command shares: the app, the common options, errors to exit codes.

Thin by design: parse, load the scenario, call the library, write outputs, map errors to exit
codes (0 success, 1 no feasible answer or a run that breaks a limit, 2 bad input, 3 a bug, 130
interrupted; :data:`dualarm.cli.usage.EXIT_CODES`). Errors are one line on stderr, usage errors
included (:class:`dualarm.cli.usage.OneLineErrors`); ``--debug`` prints the traceback first
and keeps the exit code.
"""

from __future__ import annotations

import functools
import re
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any

import typer

from dualarm.cli.output import silence_stdout
from dualarm.cli.usage import EXIT_CODES, OneLineErrors

__all__ = ["EXIT_CODES", "app", "check_kind", "file_tag", "guarded", "plain", "scenario_app"]
from dualarm.errors import DualArmError
from dualarm.names import KindName

app = typer.Typer(
    name="dualarm",
    cls=OneLineErrors,
    help="Minimum-time trajectories for a cooperating dual-arm robot, checked on the closed loop "
    "of its own controller. Start with: dualarm reproduce",
    epilog=EXIT_CODES,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)
scenario_app = typer.Typer(
    help="Show or check scenario files.", epilog=EXIT_CODES, no_args_is_help=True
)
app.add_typer(scenario_app, name="scenario")

ScenarioOpt = Annotated[
    str,
    typer.Option(
        "--scenario",
        "-s",
        help="Built-in scenario name (paper, realistic, uncertain) or a TOML path.",
    ),
]
DebugOpt = Annotated[bool, typer.Option("--debug", help="Show tracebacks on errors.")]
EXPORT_HELP = (
    "Write the plan a robot controller loads as CSV: columns t, x, y, theta, dx, dy, dtheta, "
    "ddx, ddy, ddtheta, then q_i_j, dq_i_j, ddq_i_j and tau_i_j (arm i, joint j); SI units "
    "(s, m, rad, m/s, rad/s, m/s², rad/s², N m; README 'Exported plans')."
)
ExportOpt = Annotated[Path | None, typer.Option("--export", help=EXPORT_HELP)]
RateOpt = Annotated[
    float | None,
    typer.Option("--rate", help="Rows per second of --export [Hz] (default 1/dt)."),
]
TorqueScaleOpt = Annotated[
    float,
    typer.Option(
        "--torque-scale",
        help="Plan to this fraction of the torque limits (0 < s <= 1, e.g. 0.95: a plan with 5 % "
        "headroom), i.e. for the scenario with s x torque_max; the answer is also run on the "
        "full limits and the JSON gives limits_scale and full_limits (its margins there).",
    ),
]
VelocityScaleOpt = Annotated[
    float,
    typer.Option(
        "--velocity-scale",
        help="Plan to this fraction of the joint velocity limits (0 < s <= 1), like "
        "--torque-scale.",
    ),
]
KindOpt = Annotated[
    KindName,
    typer.Option(
        "--trajectory",
        "-t",
        help="Trajectory kind: cubic, quintic (the paper's polynomials), topp (time-optimal "
        "along the path, made trackable), spline (B-spline time law, CMA-ES), free (free path, "
        "optimal control).",
    ),
]


def _fail(message: str, code: int) -> None:
    one_line = " ".join(message.split())
    typer.echo(f"dualarm: error: {one_line}", err=True)
    raise typer.Exit(code)


def guarded(fn: Callable[..., Any]) -> Callable[..., Any]:
    """Run a command turning errors into one line on stderr and the documented exit code."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        debug = bool(kwargs.get("debug", False))
        try:
            return fn(*args, **kwargs)
        except typer.Exit:
            raise
        except BrokenPipeError:
            # the reader of stdout went away (`| head`): the work is done, say nothing more
            silence_stdout()
            raise typer.Exit(0) from None
        except KeyboardInterrupt:
            typer.echo("dualarm: interrupted", err=True)
            raise typer.Exit(130) from None
        except DualArmError as exc:
            if debug:  # the traceback, and still the documented exit code (2 for bad input)
                traceback.print_exc()
            _fail(str(exc), exc.exit_code)
        except Exception as exc:
            if _interrupted(exc):  # Ctrl-C while an extension module initialised
                typer.echo("dualarm: interrupted", err=True)
                raise typer.Exit(130) from None
            if debug:
                traceback.print_exc()
            _fail(
                f"internal error: {type(exc).__name__}: {exc} (rerun with --debug for the "
                "traceback)",
                3,
            )

    return wrapper


def _interrupted(exc: BaseException) -> bool:
    """True when a KeyboardInterrupt is among the causes of ``exc``."""
    seen: BaseException | None = exc
    while seen is not None:
        if isinstance(seen, KeyboardInterrupt):
            return True
        seen = seen.__cause__ or seen.__context__
    return False


def file_tag(*parts: object) -> str:
    """A file-name prefix from its parts (scenario, kind, ...): ``paper_quintic_``; characters
    other than letters, digits, ``.``, ``-`` become ``_``."""
    text = "_".join(str(p) for p in parts if str(p))
    return re.sub(r"[^A-Za-z0-9.-]+", "_", text) + "_"


def plain(name: str | None) -> str | None:
    """A name option's value (an enum of :mod:`dualarm.names`) as its plain text,
    what the command passes on and writes; None stays None."""
    return None if name is None else str(name)


def check_kind(kind: str, method: str | None = None) -> None:
    """Bad input (exit 2), naming the option, unless ``kind`` names a trajectory kind of the
    registry (:mod:`dualarm.plan.kinds.registry`) and ``method`` (when given) is one of its
    methods."""
    from dualarm.plan.kinds.registry import KINDS

    if kind not in KINDS:
        raise DualArmError(f"--trajectory must be one of {', '.join(KINDS)}, got {kind!r}")
    if method is not None and method not in KINDS[kind].methods:
        raise DualArmError(
            f"--method {method!r} is not valid for --trajectory {kind}: use one of "
            f"{', '.join(KINDS[kind].methods)}"
        )


def format_plant(values: dict[str, Any], keys: tuple[str, ...] | None = None) -> str:
    """Plant values as ``key = value, ...`` (only ``keys`` when given), numbers to 4-5 digits."""

    def fmt(v: Any) -> str:
        if isinstance(v, tuple | list):
            return "[" + ", ".join(fmt(x) for x in v) + "]"
        return f"{v:.5g}" if isinstance(v, float) else str(v)

    return ", ".join(f"{k} = {fmt(v)}" for k, v in values.items() if keys is None or k in keys)
