# hri: pushes, safety limits, scenarios, sessions, metrics, logs and plots. Not built yet (issue 3).
