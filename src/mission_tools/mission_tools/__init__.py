"""Mission tools: batch runner, bring-up, bag recorder, player and analysis."""
