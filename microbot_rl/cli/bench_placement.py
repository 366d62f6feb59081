"""``microbot-bench-placement``: see :mod:`microbot_rl.experiments.bench_placement`."""

from microbot_rl.experiments.bench_placement import main

if __name__ == "__main__":
    main()
