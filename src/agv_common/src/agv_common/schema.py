"""Unknown-parameter checks shared by every node (no ROS).

A node's private parameters are validated against the keys its package declares: the fields of
its parameter dataclasses (nested dataclasses are sections, e.g. ``~pid.kp``). A key that is not
declared is a typo or a stale name; it is refused at start with the nearest declared name:
``unknown parameter '~gate_chi' (did you mean '~gate_chi2'?)``. Every package raises ``ParamError``.

A package's params module is its schema: each field declared with its type, unit, range and default
(``ranged`` / ``integer`` for numbers and number vectors, ``flag``, ``choice``, ``text``, ``names``,
``numbers``),
read by ``read(cls, d)``: unknown keys refused with the suggestion, missing keys keep the default (or,
``require_all``, are refused), each value converted and checked against its declaration, the message
naming the key (``parameter '~pid.kp' must be within (0, 1] rad/rad, got 1.5``). Only the checks that
relate several keys stay in the package.

A numeric field declared with ``ranged(unit, minimum, maximum, doc, tunable=...)`` also carries its
unit and range (``read`` and ``check_ranges`` enforce it at start); ``tunable`` fields are the ones a
node lets ``dynamic_reconfigure`` change while it runs. A package's ``cfg/*.cfg`` generator adds
exactly ``reconfigure_entries(cls, yaml_dict)`` - the dataclass's tunable fields, their ranges and
the package YAML's values as defaults - so a key renamed in one place fails the build, not silently.
"""
import difflib
import math
import typing
from dataclasses import MISSING, dataclass, field, fields, is_dataclass

from agv_common.config import ConfigError

SUGGESTION_CUTOFF = 0.6   # difflib similarity ratio above which a declared name is suggested


class ParamError(ConfigError):
    """A node parameter is unknown, missing, mistyped or out of range; the message names the key."""


RANGE = "agv_range"    # dataclasses.field metadata key of a Range


@dataclass(frozen=True)
class Range:
    """Unit and range of a numeric parameter: [minimum, maximum], a bound excluded when ``min_open`` /
    ``max_open``; ``tunable``: live-tunable; ``components``: the names of a vector parameter's elements
    (each in the range), () for a scalar; ``integer``: whole numbers only (read as int)."""
    unit: str
    minimum: float
    maximum: float
    doc: str
    tunable: bool = False
    components: tuple = ()
    min_open: bool = False
    max_open: bool = False
    integer: bool = False

    def contains(self, value):
        above = value > self.minimum if self.min_open else value >= self.minimum
        below = value < self.maximum if self.max_open else value <= self.maximum
        return above and below

    def text(self):
        """The range as written in a message: ``(0, 1] rad`` (a bound at infinity left out: ``> 0 s``)."""
        lo, hi = self.minimum, self.maximum
        if math.isinf(lo) and math.isinf(hi):
            span = "finite"
        elif math.isinf(hi):
            span = "%s %g" % (">" if self.min_open else ">=", lo)
        elif math.isinf(lo):
            span = "%s %g" % ("<" if self.max_open else "<=", hi)
        else:
            span = "within %s%g, %g%s" % ("(" if self.min_open else "[", lo, hi, ")" if self.max_open else "]")
        return span if self.unit in ("", "1") else span + " " + self.unit     # "1": dimensionless


def ranged(unit, minimum, maximum, doc, tunable=False, components=(), min_open=False, max_open=False, integer=False,
           **kwargs):
    """``dataclasses.field`` of a numeric parameter (a vector with ``components`` names) with its unit,
    range (``min_open`` / ``max_open``: that bound excluded) and one-line description (``kwargs``:
    default etc., as for ``field``)."""
    if not minimum <= maximum:
        raise ValueError("empty range [%r, %r]" % (minimum, maximum))
    meta = Range(unit, float(minimum), float(maximum), doc, bool(tunable), tuple(components), bool(min_open),
                 bool(max_open), bool(integer))
    return field(metadata={RANGE: meta}, **kwargs)


def integer(unit, minimum, maximum, doc, **kwargs):
    """``ranged`` for a whole number (read as int; 3.0 is 3, 3.5 is refused)."""
    return ranged(unit, minimum, maximum, doc, integer=True, **kwargs)


SPEC = "agv_spec"     # dataclasses.field metadata key of a Spec


@dataclass(frozen=True)
class Spec:
    """A parameter that is not a number: ``kind`` flag (true/false), choice (one of ``choices``), text
    (a non-empty string), names (a list of node names, [] = any), numbers (a list of numbers, any length)."""
    kind: str
    doc: str
    choices: tuple = ()


def flag(doc, **kwargs):
    """``dataclasses.field`` of a true/false parameter."""
    return field(metadata={SPEC: Spec("flag", doc)}, **kwargs)


def choice(choices, doc, **kwargs):
    """``dataclasses.field`` of a parameter that is one of ``choices`` (strings)."""
    return field(metadata={SPEC: Spec("choice", doc, tuple(choices))}, **kwargs)


def text(doc, **kwargs):
    """``dataclasses.field`` of a non-empty string parameter."""
    return field(metadata={SPEC: Spec("text", doc)}, **kwargs)


def names(doc, **kwargs):
    """``dataclasses.field`` of a list of node names ([] = any), read as a tuple."""
    return field(metadata={SPEC: Spec("names", doc)}, **kwargs)


def numbers(doc, **kwargs):
    """``dataclasses.field`` of a list of finite numbers of any length, read as a tuple of floats."""
    return field(metadata={SPEC: Spec("numbers", doc)}, **kwargs)


def _number(value, key, r, error):
    """``value`` as the float (int with ``r.integer``) its Range ``r`` allows, else ``error`` naming ``key``."""
    kind = "an integer" if r.integer else "a number"
    if isinstance(value, bool):
        raise error("parameter '%s' must be %s, got %r" % (key, kind, value))
    try:
        number = float(value)
    except (TypeError, ValueError) as err:
        raise error("parameter '%s' must be %s, got %r" % (key, kind, value)) from err
    if not math.isfinite(number):
        raise error("parameter '%s' must be a finite number, got %r" % (key, value))
    if r.integer and number != int(number):
        raise error("parameter '%s' must be an integer, got %r" % (key, value))
    if not r.contains(number):
        raise error("parameter '%s' must be %s, got %r" % (key, r.text(), value))
    return int(number) if r.integer else number


def convert(f, value, where="~", error=ParamError):
    """The value of dataclass field ``f`` (declared with ``ranged``/``integer``/``flag``/``choice``/``text``/
    ``names``) from a parameter ``value``, checked against its declaration; ``error`` names the key."""
    key = where + f.name
    if RANGE in f.metadata:
        r = f.metadata[RANGE]
        if not r.components:
            return _number(value, key, r, error)
        if isinstance(value, (str, bytes)) or not isinstance(value, (list, tuple)) or len(value) != len(r.components):
            raise error("parameter '%s' must be a list of %d numbers (%s), got %r"
                        % (key, len(r.components), ", ".join(r.components), value))
        return tuple(_number(v, "%s' element '%s" % (key, c), r, error) for c, v in zip(r.components, value))
    if SPEC not in f.metadata:
        raise TypeError("field '%s' has no declaration (schema.ranged, integer, flag, choice, text, names)" % key)
    s = f.metadata[SPEC]
    if s.kind == "flag":
        if not isinstance(value, bool):
            raise error("parameter '%s' must be true or false, got %r" % (key, value))
        return value
    if s.kind == "choice":
        if value not in s.choices:
            raise error("parameter '%s' must be one of %s, got %r" % (key, "|".join(s.choices), value))
        return value
    if s.kind == "text":
        if not isinstance(value, str) or not value:
            raise error("parameter '%s' must be a non-empty string, got %r" % (key, value))
        return value
    if s.kind == "numbers":
        if isinstance(value, (str, bytes)) or not isinstance(value, (list, tuple)):
            raise error("parameter '%s' must be a list of numbers, got %r" % (key, value))
        free = Range("", -math.inf, math.inf, s.doc)
        return tuple(_number(v, key, free, error) for v in value)
    if isinstance(value, (str, bytes)) or not isinstance(value, (list, tuple)) or not all(
            isinstance(n, str) and n for n in value):
        raise error("parameter '%s' must be a list of node names ([] = any), got %r" % (key, value))
    return tuple(value)


def read(cls, d, where="~", error=ParamError, require_all=False):
    """An instance of parameter dataclass ``cls`` from dict ``d`` (a node's private parameters or the
    package YAML): undeclared keys refused with the nearest declared name, every given value converted
    and checked against its field's declaration (``convert``), sections (dataclass-typed fields) read
    recursively; a missing key keeps its default, or with ``require_all`` (or no default) is refused.
    Raises ``error`` naming the key."""
    if d is None:
        d = {}
    if not isinstance(d, dict):
        raise error("parameter '%s' must be a mapping, got %r" % (where.rstrip("."), d))
    reject_unknown(d, key_tree(cls), where, error)
    hints = typing.get_type_hints(cls)
    values = {}
    for f in fields(cls):
        if is_dataclass(hints.get(f.name)):
            values[f.name] = read(hints[f.name], d.get(f.name), "%s%s." % (where, f.name), error, require_all)
        elif f.name in d:
            values[f.name] = convert(f, d[f.name], where, error)
        elif require_all or (f.default is MISSING and f.default_factory is MISSING):
            raise error("missing parameter '%s%s'" % (where, f.name))
    return cls(**values)


def declarations(cls):
    """{name: Range or Spec} of every non-section field of ``cls`` (a field without one: TypeError)."""
    hints = typing.get_type_hints(cls)
    out = {}
    for f in fields(cls):
        if is_dataclass(hints.get(f.name)):
            continue
        meta = f.metadata.get(RANGE) or f.metadata.get(SPEC)
        if meta is None:
            raise TypeError("field '%s.%s' has no declaration" % (cls.__name__, f.name))
        out[f.name] = meta
    return out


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
        if not all(r.contains(v) for v in elements):
            raise error("parameter '%s%s' must be %s, got %r" % (where, name, r.text(), values[name]))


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
