"""
QoS compatibility of two endpoints, in DDS's request-offered terms (pure: no rclpy).

A subscription *requests* and a publisher *offers*; they match only when the offer is at least
the request on every policy. The two policies the suite sets are checked here:

* reliability: best effort < reliable. A reliable subscription never matches a best-effort
  publisher (an INS driver publishing odometry with sensor-data QoS, REP 2003), silently;
* durability: volatile < transient local. A transient-local subscription never matches a
  volatile publisher.

Deadline, lifespan and liveliness are left at their defaults by every node of the suite.
"""

#: Reliability choices of a sensor subscription (the ``*_reliability`` node parameters).
#: ``auto``: reliable while every publisher offers reliable, best effort from the first
#: best-effort publisher on (a best-effort subscription matches both kinds).
RELIABILITY_CHOICES = ('auto', 'reliable', 'best_effort')

_RANK = {'best_effort': 0, 'reliable': 1, 'volatile': 0, 'transient_local': 1}


def incompatibility(offered: tuple[str, str], requested: tuple[str, str]) -> str:
    """
    Return why a publisher offering ``offered`` cannot serve ``requested``, or ''.

    Each side is ``(reliability, durability)`` with reliability ``reliable`` or
    ``best_effort`` and durability ``volatile`` or ``transient_local``; anything else (a
    middleware's ``unknown``, ``system_default``) is taken as compatible.
    """
    reasons = []
    for what, off, req in (('reliability', offered[0], requested[0]),
                           ('durability', offered[1], requested[1])):
        if off in _RANK and req in _RANK and _RANK[off] < _RANK[req]:
            reasons.append('%s: offered %s, requested %s' % (what, off, req))
    return '; '.join(reasons)


def wants_best_effort(choice: str, offered_reliabilities: list[str]) -> bool:
    """
    Return True when a sensor subscription set to ``choice`` should be best effort.

    ``auto`` turns best effort once any publisher offers best effort (and stays so: a
    best-effort subscription also matches reliable publishers).
    """
    if choice == 'best_effort':
        return True
    if choice == 'reliable':
        return False
    return 'best_effort' in offered_reliabilities
