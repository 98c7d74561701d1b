"""``bikemodels tyre FILE.tir``: what a tyre property file holds, and its Fx.

    bikemodels tyre FILE.tir [--fz N,N,...] [--kappa K,K,...] [--grip NAME]
                             [--format table|json] [--plot FILE]

Prints the file's format and Magic Formula version, nominal load and
radius, and the pure-slip force Fx0 [N] at each load and slip (ISO-W:
braking slip is negative, -1 is a locked wheel). ``--grip`` applies one of
the road grips (good, normal, bad, worst) through the scaling factors.
JSON output is ``{"fz": [...], "kappa": [...], "fx": [[...], ...]}`` with one
row per load. ``--plot`` draws Fx against slip for each load.
Lists of negative slips work either way: ``--kappa -0.2,-0.1`` or ``--kappa=-0.2,-0.1``.
"""
from __future__ import annotations

import argparse
import json
import re

import numpy as np

from ..errors import BikemodelsError, ParameterError
from .burckhardt import GRIPS
from .fit import grip_scaling
from .magic_formula import MagicFormula
from .tir import read_tir

DEFAULT_KAPPA = (-1.0, -0.5, -0.3, -0.2, -0.15, -0.1, -0.05, -0.02, 0.0, 0.02, 0.05, 0.1)
DEFAULT_LOAD_FACTORS = (0.5, 1.0, 1.5)  # times FNOMIN


def add_parser(subparsers):
    """Register ``tyre`` on the ``bikemodels`` subcommand parsers."""
    doc = __doc__.splitlines()
    parser = subparsers.add_parser("tyre", help=doc[0], description=__doc__,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    # Let "-0.1,-0.2" be a value, not an unknown option (argparse only
    # recognises single negative numbers).
    parser._negative_number_matcher = re.compile(r"^-\.?\d")
    parser.add_argument("file", metavar="FILE.tir", help="MF-Tyre property file")
    parser.add_argument("--fz", metavar="N,N,...",
                        help="wheel loads [N] (default 0.5, 1 and 1.5 x FNOMIN)")
    parser.add_argument("--kappa", metavar="K,K,...",
                        help="longitudinal slips, ISO-W (default -1 ... 0.1)")
    parser.add_argument("--grip", choices=sorted(GRIPS), help="road grip to apply")
    parser.add_argument("--format", choices=("table", "json"), default="table")
    parser.add_argument("--plot", metavar="FILE", help="save a plot of Fx against slip")
    parser.set_defaults(func=run)
    return parser


def run(args) -> int:
    props = read_tir(args.file)
    tyre = MagicFormula(props)
    fz = (_numbers("--fz", args.fz) if args.fz is not None
          else tyre.coefficients["FNOMIN"] * np.array(DEFAULT_LOAD_FACTORS))
    if np.any(fz < 0.0):
        raise ParameterError("--fz", "wheel loads must not be negative")
    kappa = _numbers("--kappa", args.kappa) if args.kappa is not None else np.array(DEFAULT_KAPPA)
    scaling = {}
    if args.grip:
        scaling = grip_scaling(tyre, args.grip, fz=np.maximum(fz, 1.0))
        tyre = tyre.with_scaling(**scaling)
    fx = tyre.fx0(kappa[None, :], fz[:, None])
    if args.format == "json":
        print(json.dumps({"fz": fz.tolist(), "kappa": kappa.tolist(), "fx": fx.tolist()}))
    else:
        _print_table(args, props, tyre, fz, kappa, fx, scaling)
    if args.plot:
        _plot(args, props, tyre, fz, kappa)
    return 0


def _numbers(option, text):
    values = []
    for item in str(text).split(","):
        item = item.strip()
        try:
            value = float(item)
        except ValueError:
            raise ParameterError(option, f"{item!r} is not a number (give N,N,...)") from None
        if not np.isfinite(value):
            raise ParameterError(option, f"{item!r} is not a finite number")
        values.append(value)
    return np.array(values)


def _print_table(args, props, tyre, fz, kappa, fx, scaling):
    fmt = props.property_file_format
    fittyp = props.fittyp
    described = ", ".join(x for x in (f"PROPERTY_FILE_FORMAT {fmt!r}" if fmt else "",
                                      f"FITTYP {fittyp}" if fittyp is not None else
                                      "no FITTYP") if x)
    radius = props.unloaded_radius
    print(f"file            {args.file}")
    print(f"format          {described}: Magic Formula {tyre.version}")
    print(f"nominal load    FNOMIN = {props.fnomin:g} N")
    print("unloaded radius " + (f"UNLOADED_RADIUS = {radius:g} m" if radius is not None
                                 else "not given"))
    if args.grip:
        grip = GRIPS[args.grip]
        factors = ", ".join(f"{k} = {v:.4g}" for k, v in scaling.items())
        print(f"grip            {grip.name} ({grip.surface}): {factors}")
    print()
    print("Fx [N] (ISO-W: braking slip < 0)")
    header = f"{'kappa':>8s} " + "".join(f"{'Fz=' + format(f, 'g') + ' N':>14s}" for f in fz)
    print(header)
    for j, k in enumerate(kappa):
        print(f"{k:8.4f} " + "".join(f"{fx[i, j]:14.2f}" for i in range(len(fz))))


def _plot(args, props, tyre, fz, kappa):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lo, hi = min(-1.0, float(kappa.min())), max(0.0, float(kappa.max()))
    dense = np.linspace(lo, hi, 400)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for f in fz:
        line, = ax.plot(dense, tyre.fx0(dense, f), label=f"Fz = {f:g} N")
        ax.plot(kappa, tyre.fx0(kappa, f), "o", color=line.get_color(), ms=3)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.axvline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel("longitudinal slip kappa [-] (ISO-W, braking < 0)")
    ax.set_ylabel("Fx [N]")
    title = f"{props.path.split('/')[-1]}: MF {tyre.version}"
    ax.set_title(title + (f", grip {args.grip}" if args.grip else ""))
    ax.legend()
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.plot)
    plt.close(fig)
