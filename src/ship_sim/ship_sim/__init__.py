"""Simulated Esso Osaka (1:100), 3-DOF, with ocean current."""
