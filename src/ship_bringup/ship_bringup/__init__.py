"""Bring-up of the suite: run_mission, its processes and monitor, send_waypoints."""
