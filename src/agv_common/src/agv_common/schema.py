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
    """Unit and closed range [minimum, maximum] of a numeric parameter; ``tunable``: live-tunable;
    ``components``: the names of a vector parameter's elements (each in the range), () for a scalar."""
    unit: str
    minimum: float
    maximum: float
    doc: str
    tunable: bool = False
    components: tuple = ()


def ranged(unit, minimum, maximum, doc, tunable=False, components=(), **kwargs):
    """``dataclasses.field`` of a numeric parameter (a vector with ``components`` names) with its unit,
    range and one-line description (``kwargs``: default etc., as for ``field``)."""
    if not minimum <= maximum:
        raise ValueError("empty range [%r, %r]" % (minimum, maximum))
    meta = Range(unit, float(minimum), float(maximum), doc, bool(tunable), tuple(components))
    return field(metadata={RANGE: meta}, **kwargs)


def _elements(name, r):
    """[(entry name, index or None)] of a field: ``name`` itself, or ``name_<component>`` per element."""
    return [("%s_%s" % (name, c), i) for i, c in enumerate(r.components)] if r.components else [(name, None)]


def unfold_entries(cls, values):
    """{entry name: number} of the tunable fields of ``cls`` in dict ``values`` (a vector field gives one
    entry per component, ``process_noise_density_v``); the inverse of ``fold_entries``."""
    out = {}
    for name, r in tunables(cls).items():
        if name in values:
            for entry, i in _elements(name, r):
                out[entry] = values[name] if i is None else values[name][i]
    return out


def fold_entries(cls, entries):
    """{field: number or list} from dynamic_reconfigure's {entry name: number} (every component of a
    vector field present)."""
    out = {}
    for name, r in tunables(cls).items():
        elements = _elements(name, r)
        if all(entry in entries for entry, _ in elements):
            out[name] = entries[name] if not r.components else [entries[entry] for entry, _ in elements]
    return out


def ranges(cls):
    """{name: Range} of the fields of dataclass ``cls`` declared with ``ranged``, in field order."""
    return {f.name: f.metadata[RANGE] for f in fields(cls) if RANGE in f.metadata}


def tunables(cls):
    """{name: Range} of the live-tunable fields of ``cls``, in field order."""
    return {name: r for name, r in ranges(cls).items() if r.tunable}


def check_ranges(values, cls, where="~", error=ParamError):
    """Raise ``error`` naming the key if a value of dict ``values`` is outside its field's range."""
    for name, r in ranges(cls).items():
        if name not in values:
            continue
        elements = values[name] if r.components else [values[name]]
        if not all(r.minimum <= v <= r.maximum for v in elements):
            raise error("parameter '%s%s' must be within [%g, %g] %s, got %r"
                        % (where, name, r.minimum, r.maximum, r.unit, values[name]))


def reconfigure_entries(cls, defaults, where="~", error=ParamError):
    """[(name, default, minimum, maximum, description)] of the tunable fields of ``cls`` for a
    dynamic_reconfigure generator (a vector field: one ``name_<component>`` entry per element), the
    defaults taken from dict ``defaults`` (the package YAML). A tunable key the YAML lacks, a
    non-number, a vector of the wrong length or a default outside the range raises ``error``."""
    entries = []
    for name, r in tunables(cls).items():
        if name not in defaults:
            raise error("tunable parameter '%s%s' is not in the package YAML" % (where, name))
        value = defaults[name]
        if r.components and (not isinstance(value, (list, tuple)) or len(value) != len(r.components)):
            raise error("tunable parameter '%s%s' must be a list of %d numbers (%s) in the YAML, got %r"
                        % (where, name, len(r.components), ", ".join(r.components), value))
        for (entry, i), element in zip(_elements(name, r), value if r.components else [value]):
            if isinstance(element, bool) or not isinstance(element, (int, float)) or not math.isfinite(element):
                raise error("tunable parameter '%s%s' must be a finite number in the YAML, got %r"
                            % (where, name, element))
            if not r.minimum <= element <= r.maximum:
                raise error("YAML value of '%s%s' (%r) outside its range [%g, %g]" % (where, name, element,
                                                                                     r.minimum, r.maximum))
            doc = r.doc if i is None else "%s: %s" % (r.doc, r.components[i])
            entries.append((entry, float(element), r.minimum, r.maximum, "%s, %s" % (doc, r.unit)))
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
