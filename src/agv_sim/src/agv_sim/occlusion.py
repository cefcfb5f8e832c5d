"""Run-time occlusions for fault tests: landmarks and robots hidden from the simulated cameras (no ROS).

The sim-internal topic ``/sim/occlusions`` (std_msgs/String) carries one JSON document, which
replaces the previous one (an empty string or ``{}`` clears every occlusion)::

    {"rules": [{"landmarks": [4], "robots": [], "observers": []},
               {"landmarks": [], "robots": [1, 3, 4], "observers": [2]}]}

or a single rule without the ``rules`` list. ``landmarks``: scenario landmark ids covered (the
whole diamond is not drawn); ``robots``: robot ids not drawn (body, device and markers: as if
something stood in front of them); ``observers``: the robots whose cameras the rule applies to
(absent or empty: every camera). Unknown keys or non-integer ids make the whole document invalid
(the previous occlusions stay; the caller counts the rejection).
"""
import dataclasses
import json
from typing import FrozenSet, Tuple

RULE_KEYS = ("landmarks", "robots", "observers")


class OcclusionError(ValueError):
    """The occlusion document is malformed; the message says why."""


@dataclasses.dataclass(frozen=True)
class Rule:
    landmarks: FrozenSet[int] = frozenset()
    robots: FrozenSet[int] = frozenset()
    observers: FrozenSet[int] = frozenset()       # empty: every observer

    def applies_to(self, observer_id):
        return not self.observers or int(observer_id) in self.observers


@dataclasses.dataclass(frozen=True)
class Occlusions:
    rules: Tuple[Rule, ...] = ()

    def hidden_for(self, observer_id):
        """(landmark ids, robot ids) hidden from the camera of robot ``observer_id``."""
        landmarks, robots = set(), set()
        for rule in self.rules:
            if rule.applies_to(observer_id):
                landmarks |= rule.landmarks
                robots |= rule.robots
        return frozenset(landmarks), frozenset(robots)


def _ids(rule, key):
    values = rule.get(key, [])
    if not isinstance(values, list) or not all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        raise OcclusionError("'%s' must be a list of integer ids, got %r" % (key, values))
    return frozenset(values)


def _rule(item):
    if not isinstance(item, dict):
        raise OcclusionError("a rule must be a JSON object, got %r" % (item,))
    unknown = sorted(set(item) - set(RULE_KEYS))
    if unknown:
        raise OcclusionError("unknown key(s) %s (allowed: %s)" % (", ".join(unknown), ", ".join(RULE_KEYS)))
    return Rule(*(_ids(item, key) for key in RULE_KEYS))


def parse_occlusions(text):
    """The Occlusions of a ``/sim/occlusions`` JSON document; raises OcclusionError when malformed."""
    if not text.strip():
        return Occlusions()
    try:
        doc = json.loads(text)
    except ValueError as err:
        raise OcclusionError("not JSON: %s" % err) from err
    if not isinstance(doc, dict):
        raise OcclusionError("the document must be a JSON object")
    if "rules" in doc:
        if set(doc) != {"rules"} or not isinstance(doc["rules"], list):
            raise OcclusionError("'rules' must be a list and the only key")
        return Occlusions(tuple(_rule(item) for item in doc["rules"]))
    return Occlusions((_rule(doc),)) if doc else Occlusions()
