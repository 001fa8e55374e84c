"""
The values a scenario runs with, as text: what a bag's scenario record stores beside the file.

The scenario loaded and checked by :func:`ship_mission.suite_config.load_config` (one reading of
the file), defaults included, so that a bag says what the nodes ran with and not only what the
file gave. run_mission hands them to the bag recorder (``--checked-values``), which stores them
(:func:`ship_bags.bag_recorder.scenario_record`) without loading the scenario itself.
"""

import dataclasses
import json

from ship_common.params import ParameterError
from ship_common.scenario import ScenarioError
from ship_mission.suite_config import load_config


def scenario_values(path: str) -> dict[str, str]:
    """
    Return {name: text} of the values the scenario file runs with.

    A scenario that does not load gives ``{'scenario_error': why}`` (one line).
    """
    try:
        cfg = load_config(path)
    except (ScenarioError, ParameterError, OSError) as exc:
        return {'scenario_error': ' '.join(str(exc).split())}
    return {'title': cfg.mission.title,
            'model_variant': cfg.ship.model_variant,
            'current_speed': repr(cfg.ship.current_speed),
            'current_direction_deg': repr(cfg.ship.current_direction_deg),
            'path_type': cfg.waypoints.path_type,
            'waypoints_ned': repr([float(v) for v in cfg.waypoints.waypoints_ned]),
            'guidance_law': cfg.guidance.guidance_law,
            # The sensors and the sea the sim ran with, and the seed of their random numbers.
            'seed': repr(cfg.sensors.seed),
            'sensors': json.dumps(dataclasses.asdict(cfg.sensors), sort_keys=True),
            'waves': json.dumps(dataclasses.asdict(cfg.waves), sort_keys=True),
            # What the sea turned on that the file did not set (suite_config.SEA_DEFAULTS).
            'sea_defaults': json.dumps({'%s.%s' % (sec, k): v
                                        for sec, k, v in cfg.sea_defaults}, sort_keys=True)}
