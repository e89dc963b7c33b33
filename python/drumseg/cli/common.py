"""What every verb of the command line shares: one parser class, scene options from the
registry, the value syntax of maps, and the one-line message for a missing optional extra.

A verb module ``drumseg/cli/<verb>.py`` defines ``register(subparsers)``, which adds its parser
(built with :func:`add_verb`) and sets ``func=run``; ``run(args) -> int`` is the exit code
(0 done, 1 a computed failure, 2 bad input). A ``ValueError`` or :class:`MissingExtra` raised by
``run`` is printed by :func:`drumseg.cli.main` as one line.
"""

from __future__ import annotations

import argparse
import importlib
import math
from typing import Iterable, Optional

import numpy as np

from ..registry import SCENES, Param

__all__ = ["MissingExtra", "need", "Parser", "add_verb", "add_scene_parsers", "add_param", "parse_values",
           "ORDER"]


class MissingExtra(ImportError):
    """An optional dependency is missing: the message names the extra that installs it."""

    def __init__(self, module: str, extra: str, what: str = "this command"):
        super().__init__(f"{what} needs {module}: pip install 'drumseg[{extra}]'")
        self.module, self.extra = module, extra


def need(module: str, extra: str, what: str = "this command"):
    """Import an optional dependency, or raise :class:`MissingExtra` naming its extra."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise MissingExtra(module, extra, what) from None


#: Namespace attribute that lists the options in the order they were given (map dimensions).
ORDER = "_given_order"


class _Once(argparse.Action):
    """Store an option's value; a second occurrence is an error, not a silent overwrite."""

    def __call__(self, parser, namespace, values, option_string=None):
        order = list(getattr(namespace, ORDER, None) or [])
        if self.dest in order:
            parser.error(f"{option_string} given twice: give each option once")
        order.append(self.dest)
        setattr(namespace, ORDER, order)
        setattr(namespace, self.dest, values)


class Parser(argparse.ArgumentParser):
    """argparse with no abbreviations and every valued option given at most once."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

    def add_argument(self, *args, **kwargs):
        return super().add_argument(*args, **_once(args, kwargs))

    def add_argument_group(self, *args, **kwargs):
        group = super().add_argument_group(*args, **kwargs)
        plain = group.add_argument
        group.add_argument = lambda *a, **k: plain(*a, **_once(a, k))
        return group


def _once(args, kwargs) -> dict:
    """Valued options (action 'store') are stored by _Once."""
    if kwargs.get("action") in (None, "store") and args and str(args[0]).startswith("-"):
        kwargs = dict(kwargs, action=_Once)
    return kwargs


def add_verb(subparsers, verb: str, help_text: str, description: Optional[str] = None, **kwargs) -> Parser:
    return subparsers.add_parser(verb, help=help_text, description=description or help_text, **kwargs)


def flags(name: str) -> list:
    """--name, and --name-with-dashes where the name has underscores."""
    return ["--" + name] + (["--" + name.replace("_", "-")] if "_" in name else [])


def add_param(parser, p: Param, metavar: str = "VALUE", type=float, syntax: str = "") -> None:
    default = "required" if p.required else f"default {p.default:g}"
    parser.add_argument(*flags(p.name), dest=p.name, type=type, default=None, metavar=metavar,
                        help=f"{p.long_name}, {p.range_text} ({default}){syntax}")


def add_scene_parsers(parser, verb: str, add_options, metavar: str = "VALUE", type=float,
                      syntax: str = "") -> None:
    """One sub-parser per scene, each with exactly that scene's parameters (from the registry),
    Phi and fill, and the verb's own options (``add_options(scene_parser)``): an option that the
    scene does not use is an error naming it."""
    sub = parser.add_subparsers(dest="scene", required=True, metavar="SCENE",
                                parser_class=Parser)
    for sc in SCENES.values():
        sp = sub.add_parser(sc.name, help=sc.summary, description=f"drumseg {verb} {sc.name}: {sc.summary}")
        group = sp.add_argument_group(f"parameters of the {sc.name} scene")
        for p in sc.all_params:
            add_param(group, p, metavar=metavar, type=type, syntax=syntax)
        add_options(sp)


def given_params(args, names: Iterable[str]) -> dict:
    """The parameters given on the command line, in the order they were given."""
    order = [d for d in (getattr(args, ORDER, None) or []) if d in set(names)]
    return {d: getattr(args, d) for d in order if getattr(args, d) is not None}


def parse_values(text: str, name: str = "value"):
    """A number, ``LO:HI:N`` (linspace), ``LO:HI:N:log`` (geomspace) or ``v1,v2,...``.

    Returns a float (scalar) or a 1-D float64 array. ValueError on malformed input.
    """
    t = str(text).strip()
    if not t:
        raise ValueError(f"--{name}: empty value")
    if ":" in t:
        parts = t.split(":")
        log = False
        if len(parts) == 4:
            if parts[3].strip().lower() != "log":
                raise ValueError(f"--{name}: the 4th field of LO:HI:N:log must be 'log', got {parts[3]!r}")
            log = True
            parts = parts[:3]
        if len(parts) != 3:
            raise ValueError(f"--{name}: expected LO:HI:N or LO:HI:N:log, got {t!r}")
        try:
            lo, hi = float(parts[0]), float(parts[1])
        except ValueError:
            raise ValueError(f"--{name}: LO and HI must be numbers, got {t!r}") from None
        try:
            n = int(parts[2])
        except ValueError:
            raise ValueError(f"--{name}: N must be an integer >= 1, got {parts[2]!r}") from None
        if n < 1:
            raise ValueError(f"--{name}: N must be an integer >= 1, got {n}")
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise ValueError(f"--{name}: LO and HI must be finite, got {t!r}")
        if log:
            if not (lo > 0 and hi > 0):
                raise ValueError(f"--{name}: a log range needs LO > 0 and HI > 0, got {t!r}")
            return np.geomspace(lo, hi, n)
        return np.linspace(lo, hi, n)
    if "," in t:
        try:
            return np.array([float(v) for v in t.split(",") if v.strip()], dtype=np.float64)
        except ValueError:
            raise ValueError(f"--{name}: expected a comma-separated list of numbers, got {t!r}") from None
    try:
        return float(t)
    except ValueError:
        raise ValueError(f"--{name}: expected a number, LO:HI:N[:log] or v1,v2,..., got {t!r}") from None


def scene_params(args, convert=None) -> dict:
    """The scene's parameters and Phi, fill as given (in command-line order), converted by
    ``convert(text, name)`` when given; a missing required one is an error naming its option."""
    sc = SCENES[args.scene]
    for p in sc.all_params:
        if p.required and getattr(args, p.name, None) is None:
            raise ValueError(f"scene {sc.name!r} needs --{p.name} ({p.long_name}, {p.range_text})")
    given = given_params(args, [p.name for p in sc.all_params])
    return {k: (convert(v, k) if convert else v) for k, v in given.items()}
