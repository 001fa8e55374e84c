"""
Names the waypoint manager publishes and the mission supervisor reads (one home for both).

``ship_bringup.monitor`` (run_mission) and ``waypoint_manager.node`` import these; a key
renamed here is renamed for both.
"""

#: DiagnosticStatus.name of the waypoint manager (prefix matched by readers).
STATUS_NAME = 'waypoint_manager: path'
LEG = 'leg'                          #: active leg, 1-based
LEGS = 'legs'                        #: number of legs
MISSION_COMPLETE = 'mission_complete'  #: 'true' / 'false'
FAILURE = 'failure'                  #: '-' or why the mission failed (latched)
FEASIBILITY = 'feasibility'          #: 'settling', 'ok', 'slow', 'infeasible' or 'off'
FEASIBILITY_DETAIL = 'feasibility_detail'  #: one line with the numbers of the worst leg
HEADING_LOOPS = 'heading_loops'      #: full 360 deg turns on one leg, whole mission
LEG_HEADING_LOOPS = 'leg_heading_loops'  #: the same on the active leg
WAYPOINTS_REFUSED = 'waypoints_refused'  #: '-' or why the last /waypoints was refused

#: /waypoints_verdict (DiagnosticStatus): its name and keys; send_waypoints reads them.
VERDICT_NAME = 'waypoint_manager: waypoints'
VERDICT_STAMP = 'stamp_ns'             #: header stamp [ns] of the /waypoints it answers, or '-'
VERDICT_WAYPOINTS = 'waypoints'        #: number of poses in that message
