"""``bikemodels tyre FILE.tir``: what a tyre property file holds, and its Fx.

Prints the file's format and Magic Formula version, nominal load and
radius, and the pure-slip longitudinal force Fx0 [N] at each load Fz [N]
and slip kappa [-] (ISO-W: braking slip is negative, -1 is a locked wheel,
driving slip positive). Lists of negative slips work either way:
``--kappa -0.2,-0.1`` or ``--kappa=-0.2,-0.1``.

Limits: at most 50 loads and 10,000 slips; loads 0 to 100 x FNOMIN,
|kappa| <= 1000; a regular .tir file of at most 4 MiB. A file that lacks
coefficients a complete file carries is read with one warning line naming
them (--strict: an error). Bad input: one line on stderr, exit code 2.
"""
from __future__ import annotations

import argparse
import json
import re
import sys
import warnings
from pathlib import Path

# Light modules only: numpy and the tyre models are imported by the functions
# that run the command, so that `bikemodels --help` starts fast.
from ..errors import BikemodelsError, ParameterError
from .grip_surfaces import GRIP_SURFACES

DEFAULT_KAPPA = (-1.0, -0.5, -0.3, -0.2, -0.15, -0.1, -0.05, -0.02, 0.0,
                 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.5, 1.0)  # both peaks, both sides
DEFAULT_LOAD_FACTORS = (0.5, 1.0, 1.5)  # times FNOMIN
MAX_LOADS = 50
MAX_SLIPS = 10_000
PLOT_FORMATS = (".png", ".pdf", ".svg")

EXAMPLES = """examples:
  bikemodels tyre my_tyre.tir                                  # 0.5, 1, 1.5 x FNOMIN; kappa -1 ... 1
  bikemodels tyre my_tyre.tir --fz 300,800 --kappa=-1,-0.15,0 --grip worst
  bikemodels tyre my_tyre.tir --format json --plot fx.png       # JSON on stdout, figure in fx.png
"""


def add_parser(subparsers):
    """Register the ``tyre`` command and its options.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``bikemodels`` command's subcommands (``build_parser``); the new
        parser's ``func`` is set to :func:`run`.

    Returns
    -------
    argparse.ArgumentParser
        The ``tyre`` parser.
    """
    doc = __doc__.splitlines()
    parser = subparsers.add_parser("tyre", help=doc[0].replace("``", ""),
                                   description=__doc__.replace("``", ""), epilog=EXAMPLES,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    # Let "-0.1,-0.2" be a value, not an unknown option (argparse only
    # recognises single negative numbers).
    parser._negative_number_matcher = re.compile(r"^-\.?\d")
    parser.add_argument("file", metavar="FILE.tir", help="MF-Tyre property file (.tir)")
    parser.add_argument("--fz", metavar="N,N,...",
                        help=f"wheel loads [N], comma-separated, at most {MAX_LOADS} "
                             "(default: 0.5, 1 and 1.5 x the file's FNOMIN)")
    parser.add_argument("--kappa", metavar="K,K,...",
                        help=f"longitudinal slips [-], ISO-W, comma-separated, at most "
                             f"{MAX_SLIPS} (default: {', '.join(f'{k:g}' for k in DEFAULT_KAPPA)})")
    parser.add_argument("--grip", choices=sorted(GRIP_SURFACES),
                        help="road grip applied through the scaling factors LMUX, LKX, LEX, "
                             "LCX: good = dry asphalt, normal = dry concrete, bad = wet "
                             "asphalt, worst = wet cobblestone (default: none, the file as it is)")
    parser.add_argument("--format", choices=("table", "json"), default="table",
                        help="output on stdout (default: table); json: {file, format, "
                             "fittyp, version, fnomin, grip, scaling, units, fz, kappa, "
                             "fx}, "
                             "fx one row per load")
    parser.add_argument("--plot", metavar="FILE",
                        help="also draw Fx against slip for each load into FILE (.png, .pdf "
                             "or .svg; default: no plot)")
    parser.add_argument("--strict", action="store_true",
                        help="refuse a file that lacks coefficients of a complete file "
                             "(default: read it, warn naming them)")
    parser.set_defaults(func=run)
    return parser


def run(args) -> int:
    """Run ``bikemodels tyre`` on parsed arguments: what a ``.tir`` file holds and its pure longitudinal force Fx0 [N] at the loads and slips asked, the curves with ``--plot``.

    Parameters
    ----------
    args : argparse.Namespace
        The options of the ``tyre`` parser (see the CLI reference).

    Returns
    -------
    int
        The exit code: 0.

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        Bad input, naming the option or the file and line; nothing is left half-written (``bikemodels.cli.main`` prints it as one line, exit 2).
    """
    import numpy as np

    from .fit import grip_scaling
    from .magic_formula import MagicFormula
    from .tir import TyreFileWarning, read_tir

    plot = _plot_path(args.plot)  # before anything is computed
    fz_given = _numbers("--fz", args.fz, MAX_LOADS) if args.fz is not None else None
    kappa = (_numbers("--kappa", args.kappa, MAX_SLIPS) if args.kappa is not None
             else np.array(DEFAULT_KAPPA))
    if fz_given is not None and np.any(fz_given < 0.0):
        raise ParameterError("--fz", "wheel loads must not be negative [N]")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", TyreFileWarning)
        props = read_tir(args.file)
        tyre = MagicFormula(props, strict=args.strict)
    fz = fz_given if fz_given is not None else props.fnomin * np.array(DEFAULT_LOAD_FACTORS)
    try:
        scaling = {}
        if args.grip:
            scaling = grip_scaling(tyre, args.grip, fz=np.maximum(fz, 1.0))
            tyre = tyre.with_scaling(**scaling)
        fx = tyre.fx0(kappa[None, :], fz[:, None])
    except ParameterError as exc:
        raise _as_option(exc) from None
    if plot is not None:
        _plot(plot, args, props, tyre, fz, kappa)
    for warning in caught:  # one line each, after the checks that could still fail
        if issubclass(warning.category, TyreFileWarning):
            sys.stderr.write(f"bikemodels tyre: warning: {warning.message}\n")
    if args.format == "json":
        out = {"file": str(args.file), "format": props.property_file_format,
               "fittyp": props.fittyp, "version": tyre.version, "fnomin": props.fnomin,
               "grip": args.grip, "scaling": scaling,
               "units": {"fz": "N", "kappa": "1 (ISO-W, braking < 0)", "fx": "N",
                         "fnomin": "N"},
               "fz": fz.tolist(), "kappa": kappa.tolist(), "fx": fx.tolist()}
        sys.stdout.write(json.dumps(out, allow_nan=False) + "\n")
    else:
        sys.stdout.write(_table(args, props, tyre, fz, kappa, fx, scaling))
    if plot is not None:
        sys.stderr.write(f"plot written to {plot}\n")
    return 0


def _as_option(exc):
    """A library error about an input named as the option the user gave."""
    names = {"fz": "--fz", "kappa": "--kappa"}
    if exc.parameter in names:
        return ParameterError(names[exc.parameter], str(exc).split(": ", 1)[1])
    return exc


def _plot_path(text):
    if text is None:
        return None
    path = Path(text)
    if path.suffix.lower() not in PLOT_FORMATS:
        raise BikemodelsError(f"--plot {text!r}: the figure format is taken from the "
                              f"extension, one of {', '.join(PLOT_FORMATS)}")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise BikemodelsError(f"--plot {text!r}: no such folder {str(folder)!r}")
    if path.exists() and not path.is_file():
        raise BikemodelsError(f"--plot {text!r}: exists and is not a regular file")
    return path


def _numbers(option, text, limit):
    import numpy as np

    items = str(text).split(",")
    if len(items) > limit:
        raise ParameterError(option, f"{len(items)} values given, at most {limit}")
    values = []
    for item in items:
        item = item.strip()
        try:
            value = float(item)
        except ValueError:
            raise ParameterError(option, f"{item[:40]!r} is not a number (give N,N,...)") from None
        if not np.isfinite(value):
            raise ParameterError(option, f"{item[:40]!r} is not a finite number")
        values.append(value)
    return np.array(values)


def _table(args, props, tyre, fz, kappa, fx, scaling):
    fmt = props.property_file_format
    fittyp = props.fittyp
    described = ", ".join(x for x in (f"PROPERTY_FILE_FORMAT {fmt!r}" if fmt else "",
                                      f"FITTYP {fittyp}" if fittyp is not None else
                                      "no FITTYP") if x)
    radius = props.unloaded_radius
    lines = [f"file            {args.file}",
             f"format          {described}: Magic Formula {tyre.version}",
             f"nominal load    FNOMIN = {props.fnomin:g} N",
             "unloaded radius " + (f"UNLOADED_RADIUS = {radius:g} m" if radius is not None
                                   else "not given")]
    if args.grip:
        from .burckhardt import GRIPS

        grip = GRIPS[args.grip]
        factors = ", ".join(f"{k} = {v:.4g}" for k, v in scaling.items())
        lines.append(f"grip            {grip.name} ({grip.surface}): {factors}")
    lines += ["", "Fx [N] (ISO-W: braking slip < 0)",
              f"{'kappa':>8s} " + "".join(f"{'Fz=' + format(f, 'g') + ' N':>14s}" for f in fz)]
    for j, k in enumerate(kappa):
        lines.append(f"{k:8.4f} " + "".join(f"{fx[i, j]:14.2f}" for i in range(len(fz))))
    return "\n".join(lines) + "\n"


def _plot(path, args, props, tyre, fz, kappa):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from ..figures import save_figure

    lo, hi = min(-1.0, float(kappa.min())), max(1.0, float(kappa.max()))
    dense = np.linspace(lo, hi, 801)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    try:
        for f in fz:
            line, = ax.plot(dense, tyre.fx0(dense, f), label=f"Fz = {f:g} N")
            ax.plot(kappa, tyre.fx0(kappa, f), "o", color=line.get_color(), ms=3)
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.axvline(0.0, color="0.6", lw=0.8)
        ax.set_xlabel("longitudinal slip kappa [-] (ISO-W, braking < 0)")
        ax.set_ylabel("Fx [N]")
        title = f"{Path(props.path).name}: MF {tyre.version}"
        ax.set_title(title + (f", grip {args.grip}" if args.grip else ""))
        if len(fz) <= 10:
            ax.legend()
        ax.grid(True, alpha=0.3)
        fig.tight_layout()
        save_figure(fig, path)
    finally:
        plt.close(fig)
