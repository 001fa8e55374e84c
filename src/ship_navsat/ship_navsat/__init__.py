"""The vessel's GNSS into the suite's odometry (navsat_adapter)."""
