"""The problem registry: ``register`` a factory under a name, ``get`` a problem by name and dim.

A factory is ``factory(dim) -> Problem``.  Each entry records its default dim and whether that dim is
the only one the problem is defined for (the fixed-dimension functions f8-f15).

Names that carry their own parameters (COCO's ``bbob_f010_i03_d20``: function, instance, dim) are a
*pattern*: :func:`register_pattern` maps a regular expression to ``factory(match, dim) -> Problem``,
consulted when no plain name matches.

Other packages add problems without touching this repository through the entry-point group
``beetlebench.problems``: an entry point names either a factory ``factory(dim) -> Problem``
(registered under the entry point's name, with the optional attributes ``default_dim``,
``fixed_dim`` and ``title``) or a *suite*, a mapping ``{name: factory}``, whose members can be run
together as ``{suite = ENTRY_POINT_NAME, dims = [...]}``.  The registered name becomes the problem's
name, its identity in run keys.  A plugin that fails to
load is listed by :func:`broken_plugins` and named in the error when it is asked for; it never takes
the registry down.
"""

from __future__ import annotations

import copy
import difflib
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from importlib import metadata

from .base import Problem, validate_dim

Factory = Callable[[int], Problem]
PatternFactory = Callable[[re.Match, "int | None"], Problem]

ENTRY_POINT_GROUP = "beetlebench.problems"


class UnknownProblemError(LookupError):
    """No problem is registered under the requested name."""


class ProblemPluginError(LookupError):
    """A problem plugin could not be loaded, or its factory does not give a Problem."""


@dataclass(frozen=True)
class Entry:
    """One registered problem: how to build it and what to show in ``beetlebench list``."""

    name: str
    factory: Factory
    default_dim: int
    fixed_dim: bool
    title: str
    origin: str = "builtin"  # or "plugin <module:object>"


@dataclass(frozen=True)
class ProblemInfo:
    """A registered problem's metadata at its default dim (one row of ``beetlebench list``)."""

    name: str
    title: str
    default_dim: int
    fixed_dim: bool
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    optimum: float | None

    @property
    def domain(self) -> str:
        """The box as ``[lo, hi]^D`` when it is the same on every axis."""
        if len(set(self.lower)) == 1 and len(set(self.upper)) == 1:
            return f"[{self.lower[0]:g}, {self.upper[0]:g}]^{self.default_dim}"
        return f"per-coordinate box in R^{self.default_dim}"


@dataclass(frozen=True)
class Pattern:
    """Names matching ``regex`` (in full) built by ``factory(match, dim)``; ``example`` is one such name."""

    regex: re.Pattern
    factory: PatternFactory
    title: str
    example: str


_REGISTRY: dict[str, Entry] = {}
_SUITES: dict[str, tuple[str, ...]] = {}
_PATTERNS: list[Pattern] = []
_BROKEN: dict[str, str] = {}  # plugin name -> why it failed to load
_plugins_loaded = False


def _natural_key(name: str) -> list:
    """Sort key putting f2 before f10 (digit runs compare as numbers)."""
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", name)]


def register(name: str, factory: Factory | None = None, *, default_dim: int, fixed_dim: bool, title: str,
             origin: str = "builtin"):
    """Register ``factory(dim) -> Problem`` under ``name``; usable as a decorator when factory is omitted."""
    default_dim = validate_dim(default_dim)

    def add(factory: Factory) -> Factory:
        if name in _REGISTRY:
            raise ValueError(f"problem {name!r} is already registered; choose another name")
        if not callable(factory):
            raise TypeError(f"problem {name!r}: the factory must be callable as factory(dim), got {factory!r}")
        _REGISTRY[name] = Entry(name, factory, default_dim, bool(fixed_dim), title, origin)
        return factory

    return add if factory is None else add(factory)


def register_pattern(regex: str, factory: PatternFactory, *, title: str, example: str) -> None:
    """Build problems whose name matches ``regex`` in full with ``factory(match, dim)`` (``dim`` may be None)."""
    compiled = re.compile(regex)
    if not compiled.fullmatch(example):
        raise ValueError(f"pattern {regex!r}: its example {example!r} does not match it")
    _PATTERNS.append(Pattern(compiled, factory, title, example))


def register_suite(name: str, members) -> None:
    """Name an ordered list of registered problems as a suite (``{suite = NAME, dims = [...]}`` in experiments)."""
    members = tuple(members)
    unknown = [m for m in members if m not in _REGISTRY]
    if unknown or not members:
        raise ValueError(f"suite {name!r}: members must be registered problems, got unknown {unknown or 'none'}")
    if name in _SUITES:
        raise ValueError(f"suite {name!r} is already registered; choose another name")
    _SUITES[name] = members


def suites() -> dict[str, tuple[str, ...]]:
    """The registered suites and their members, plugins' included."""
    _load_plugins()
    return dict(_SUITES)


def suite(name: str) -> tuple[str, ...]:
    """The members of suite ``name``, or an UnknownProblemError listing the suites."""
    known = suites()
    if name not in known:
        if name in _BROKEN:
            raise ProblemPluginError(f"problem plugin {name!r} failed to load: {_BROKEN[name]}")
        raise UnknownProblemError(f"unknown suite {name!r}; registered suites: {', '.join(known) or 'none'}")
    return known[name]


def patterns() -> list[Pattern]:
    """The registered name patterns, in registration order."""
    return list(_PATTERNS)


def available() -> list[str]:
    """Registered problem names in natural order (f1, f2, ..., f10, ...), plugins included."""
    _load_plugins()
    return sorted(_REGISTRY, key=_natural_key)


def broken_plugins() -> dict[str, str]:
    """Problem plugins that failed to load, with the reason."""
    _load_plugins()
    return dict(_BROKEN)


def _entry(name: str) -> Entry:
    _load_plugins()
    try:
        return _REGISTRY[name]
    except (KeyError, TypeError):
        if name in _BROKEN:
            raise ProblemPluginError(f"problem plugin {name!r} failed to load: {_BROKEN[name]}") from None
        names = available()
        message = f"unknown problem {name!r}; available: {summary(names)}"
        close = difflib.get_close_matches(str(name).lower(), names, n=1)
        if close:
            message += f"; did you mean {close[0]!r}?"
        if _PATTERNS:
            message += "; or a name like " + ", ".join(repr(p.example) for p in _PATTERNS)
        raise UnknownProblemError(message) from None


def summary(names: list[str]) -> str:
    """Names joined, each run of three or more of one numbered family (``bbob_f001`` ... ``bbob_f024``:
    the same stem with an underscore, then digits) shown by its ends."""
    def stem(name):
        base = name.rstrip("0123456789")
        return base if "_" in base and base != name else None

    out, i = [], 0
    while i < len(names):
        j = i
        while stem(names[i]) and j + 1 < len(names) and stem(names[j + 1]) == stem(names[i]):
            j += 1
        out.extend([f"{names[i]} ... {names[j]}"] if j - i >= 2 else names[i : j + 1])
        i = j + 1
    return ", ".join(out)


def get(name: str, dim: int | None = None) -> Problem:
    """The problem registered as ``name`` at ``dim`` (None: its default dim), or built from a pattern."""
    if isinstance(name, str) and name not in _REGISTRY:
        for pattern in _PATTERNS:
            match = pattern.regex.fullmatch(name)
            if match:
                return pattern.factory(match, None if dim is None else validate_dim(dim))
    entry = _entry(name)
    if dim is None:
        dim = entry.default_dim
    dim = validate_dim(dim)
    if entry.fixed_dim and dim != entry.default_dim:
        raise ValueError(f"{name} ({entry.title}) is defined only for dim {entry.default_dim}, got {dim}")
    problem = entry.factory(dim)
    if entry.origin != "builtin" and not isinstance(problem, Problem):
        raise ProblemPluginError(f"problem plugin {name!r} ({entry.origin}): factory({dim}) returned "
                                 f"{type(problem).__name__}, not a problems.Problem")
    if problem.name != name:  # the registered name is the problem's identity in run keys
        problem = copy.copy(problem)
        problem.name = name
    return problem


def describe() -> list[ProblemInfo]:
    """Metadata of every registered problem at its default dim, in natural order (a plugin whose factory
    fails here is moved to :func:`broken_plugins`)."""
    rows = []
    for name in available():
        entry = _REGISTRY[name]
        try:
            problem = get(name)
        except Exception as exc:
            if entry.origin == "builtin":
                raise
            del _REGISTRY[name]
            _BROKEN[name] = f"{entry.origin}: factory({entry.default_dim}) failed: {type(exc).__name__}: {exc}"
            for suite_name in [k for k, members in _SUITES.items() if name in members]:
                del _SUITES[suite_name]
                _BROKEN[suite_name] = f"{entry.origin}: its member {name!r} is broken"
            continue
        rows.append(
            ProblemInfo(
                name=name,
                title=entry.title,
                default_dim=entry.default_dim,
                fixed_dim=entry.fixed_dim,
                lower=tuple(problem.lower.tolist()),
                upper=tuple(problem.upper.tolist()),
                optimum=problem.optimum,
            )
        )
    return rows


def _load_plugins() -> None:
    """Register the entry points of ``beetlebench.problems`` once: a factory, or a suite ``{name: factory}``."""
    global _plugins_loaded
    if _plugins_loaded:
        return
    _plugins_loaded = True
    for ep in metadata.entry_points(group=ENTRY_POINT_GROUP):
        origin = f"plugin {ep.value}"
        try:
            obj = ep.load()
            suite = obj if isinstance(obj, Mapping) else {ep.name: obj}
            for name, factory in suite.items():
                if name in _REGISTRY:
                    raise ValueError(f"problem {name!r} is already registered; the plugin must choose another name")
                register(str(name), factory, default_dim=getattr(factory, "default_dim", 2),
                         fixed_dim=getattr(factory, "fixed_dim", False),
                         title=getattr(factory, "title", f"plugin {ep.value}"), origin=origin)
            if isinstance(obj, Mapping):
                register_suite(ep.name, suite)
        except Exception as exc:  # a broken plugin must not take the registry down
            _BROKEN[ep.name] = f"{ep.value}: {type(exc).__name__}: {exc}"
