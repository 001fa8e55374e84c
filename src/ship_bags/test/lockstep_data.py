"""
Lockstep publications for the placement tests (pure): what the nodes send, step by step.

Not used by the recorder; the tests of :mod:`ship_bags.placement` and the laboratory share it.
"""

import random

STEP = 100_000_000           # 0.1 s of sim time per step [ns]
#: (topic, source time after the state's /odom [ns]) in lockstep order; /shaft_speed is sent
#: by the step to the next state, after the answers.
ORDER = (('/odom', 0), ('/clock', 2_000), ('/rudder_angle', 3_000),
         ('/speed_through_water', 3_500), ('/tf', 3_600), ('/ground_truth', 3_800),
         ('/path_reference', 150_000),
         ('/current_estimate', 151_000), ('/heading_ref', 170_000),
         ('/cross_track_error', 171_000), ('/rudder_cmd', 300_000), ('/shaft_speed', 400_000))
STAMPED = ('/odom', '/clock', '/ground_truth', '/path_reference', '/current_estimate')


def lockstep_publications(n: int, rounds: int = 1) -> list[tuple]:
    """
    Return (topic, src, stamp, seq, data) of ``n`` lockstep states, state 0 sent ``rounds`` times.

    /clock goes with every state (and every repeat); /shaft_speed with each step (none after
    the last state, none for a repeat).
    """
    out, seq = [], {}
    slot = 0
    for k in range(n):
        for r in range(rounds if k == 0 else 1):
            base = 1_000_000_000 + slot * 1_000_000
            slot += 1
            last_round = k > 0 or r == rounds - 1
            for topic, offset in ORDER:
                if topic == '/shaft_speed' and (not last_round or k == n - 1):
                    continue
                seq[topic] = seq.get(topic, 0) + 1
                stamp = k * STEP if topic in STAMPED else None
                out.append((topic, base + offset, stamp, seq[topic],
                            b'%s %d' % (topic.encode(), k)))
    return out


def arrivals(pubs: list[tuple], seed: int, burst: int = 40) -> list[tuple]:
    """Each topic in order, the topics in random bursts of up to ``burst`` (a lagging reader)."""
    rng = random.Random(seed)
    queues: dict[str, list] = {}
    for p in pubs:
        queues.setdefault(p[0], []).append(p)
    out = []
    while any(queues.values()):
        topic = rng.choice([t for t, q in queues.items() if q])
        k = rng.randint(1, burst)
        out += queues[topic][:k]
        del queues[topic][:k]
    return out
