"""``microbot-bench-training``: see :mod:`microbot_rl.experiments.bench_training`."""

from microbot_rl.experiments.bench_training import main

if __name__ == "__main__":
    main()
