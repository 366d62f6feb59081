"""Goal-conditioned navigation: the low-level task, its Gymnasium env and the learning agent."""
