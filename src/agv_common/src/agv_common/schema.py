"""Unknown-parameter checks shared by every node (no ROS).

A node's private parameters are validated against the keys its package declares: the fields of
its parameter dataclasses (nested dataclasses are sections, e.g. ``~pid.kp``). A key that is not
declared is a typo or a stale name; it is refused at start with the nearest declared name:
``unknown parameter '~gate_chi' (did you mean '~gate_chi2'?)``. Missing keys, types and ranges
stay each package's own checks; every package raises ``ParamError`` (or a subclass).

A numeric field declared with ``ranged(unit, minimum, maximum, doc, tunable=...)`` also carries its
unit and closed range (``check_ranges`` enforces it at start); ``tunable`` fields are the ones a
node lets ``dynamic_reconfigure`` change while it runs. A package's ``cfg/*.cfg`` generator adds
exactly ``reconfigure_entries(cls, yaml_dict)`` - the dataclass's tunable fields, their ranges and
the package YAML's values as defaults - so a key renamed in one place fails the build, not silently.
"""
import difflib
import math
import typing
from dataclasses import dataclass, field, fields, is_dataclass

from agv_common.config import ConfigError

SUGGESTION_CUTOFF = 0.6   # difflib similarity ratio above which a declared name is suggested


class ParamError(ConfigError):
    """A node parameter is unknown, missing, mistyped or out of range; the message names the key."""


RANGE = "agv_range"    # dataclasses.field metadata key of a Range


@dataclass(frozen=True)
class Range:
    """Unit and closed range [minimum, maximum] of a numeric parameter; ``tunable``: live-tunable."""
    unit: str
    minimum: float
    maximum: float
    doc: str
    tunable: bool = False


def ranged(unit, minimum, maximum, doc, tunable=False, **kwargs):
    """``dataclasses.field`` of a numeric parameter with its unit, range and one-line description
    (``kwargs``: default etc., as for ``field``)."""
    if not minimum <= maximum:
        raise ValueError("empty range [%r, %r]" % (minimum, maximum))
    return field(metadata={RANGE: Range(unit, float(minimum), float(maximum), doc, bool(tunable))}, **kwargs)


def ranges(cls):
    """{name: Range} of the fields of dataclass ``cls`` declared with ``ranged``, in field order."""
    return {f.name: f.metadata[RANGE] for f in fields(cls) if RANGE in f.metadata}


def tunables(cls):
    """{name: Range} of the live-tunable fields of ``cls``, in field order."""
    return {name: r for name, r in ranges(cls).items() if r.tunable}


def check_ranges(values, cls, where="~", error=ParamError):
    """Raise ``error`` naming the key if a value of dict ``values`` is outside its field's range."""
    for name, r in ranges(cls).items():
        if name in values and not r.minimum <= values[name] <= r.maximum:
            raise error("parameter '%s%s' must be within [%g, %g] %s, got %r"
                        % (where, name, r.minimum, r.maximum, r.unit, values[name]))


def reconfigure_entries(cls, defaults, where="~", error=ParamError):
    """[(name, default, minimum, maximum, description)] of the tunable fields of ``cls`` for a
    dynamic_reconfigure generator, the defaults taken from dict ``defaults`` (the package YAML).
    A tunable key the YAML lacks, a non-number or a default outside the range raises ``error``."""
    entries = []
    for name, r in tunables(cls).items():
        if name not in defaults:
            raise error("tunable parameter '%s%s' is not in the package YAML" % (where, name))
        value = defaults[name]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise error("tunable parameter '%s%s' must be a finite number in the YAML, got %r" % (where, name, value))
        if not r.minimum <= value <= r.maximum:
            raise error("YAML value of '%s%s' (%r) outside its range [%g, %g]" % (where, name, value, r.minimum,
                                                                                 r.maximum))
        entries.append((name, float(value), r.minimum, r.maximum, "%s, %s" % (r.doc, r.unit)))
    return entries


def key_tree(cls, extra=()):
    """The declared keys of parameter dataclass ``cls`` as {name: sub-tree or None}.

    A field whose type is itself a dataclass becomes a section (its own tree); ``extra`` adds
    names that a node reads beside the dataclass (e.g. a launch-set ``~robot_id``).
    """
    hints = typing.get_type_hints(cls)
    tree = {}
    for f in fields(cls):
        kind = hints.get(f.name)
        tree[f.name] = key_tree(kind) if is_dataclass(kind) else None
    for name in extra:
        tree[name] = None
    return tree


def _suggestion(key, names, where):
    close = difflib.get_close_matches(str(key), [str(n) for n in names], n=1, cutoff=SUGGESTION_CUTOFF)
    return " (did you mean '%s%s'?)" % (where, close[0]) if close else ""


def unknown_keys(d, tree, where="~"):
    """One message per key of dict ``d`` not declared in ``tree``, recursing into sections."""
    if not isinstance(d, dict):
        return []
    problems = []
    for key in sorted(d, key=str):
        if key not in tree:
            problems.append("unknown parameter '%s%s'%s" % (where, key, _suggestion(key, tree, where)))
        elif isinstance(tree[key], dict):
            problems.extend(unknown_keys(d[key], tree[key], "%s%s." % (where, key)))
    return problems


def reject_unknown(d, tree, where="~", error=ParamError):
    """Raise ``error`` listing every undeclared key of ``d`` (see ``unknown_keys``)."""
    problems = unknown_keys(d, tree, where)
    if problems:
        raise error("; ".join(problems))
