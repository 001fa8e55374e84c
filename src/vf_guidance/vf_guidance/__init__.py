"""Time-varying vector-field guidance (paper section 3)."""
