"""``microbot-bench``: see :mod:`microbot_rl.experiments.bench_simulator`."""

from microbot_rl.experiments.bench_simulator import main

if __name__ == "__main__":
    main()
