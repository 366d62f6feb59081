"""The paper's experiments: each figure's ``compute`` (one case, a Hydra job), ``aggregate``
(reads finished cases, recomputes nothing) and ``plot`` (draws from saved data only)."""
