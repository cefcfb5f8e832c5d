"""Unknown-parameter checks shared by every node (no ROS).

A node's private parameters are validated against the keys its package declares: the fields of
its parameter dataclasses (nested dataclasses are sections, e.g. ``~pid.kp``). A key that is not
declared is a typo or a stale name; it is refused at start with the nearest declared name:
``unknown parameter '~gate_chi' (did you mean '~gate_chi2'?)``. Missing keys, types and ranges
stay each package's own checks; every package raises ``ParamError`` (or a subclass).
"""
import difflib
import typing
from dataclasses import fields, is_dataclass

from agv_common.config import ConfigError

SUGGESTION_CUTOFF = 0.6   # difflib similarity ratio above which a declared name is suggested


class ParamError(ConfigError):
    """A node parameter is unknown, missing, mistyped or out of range; the message names the key."""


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
