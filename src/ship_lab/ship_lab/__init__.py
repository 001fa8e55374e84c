"""Lab tools: bag analysis, law comparison, convergence, campaigns, benchmarks."""
