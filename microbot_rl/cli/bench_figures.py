"""``microbot-bench-figures``: see :mod:`microbot_rl.experiments.bench_figures`."""

from microbot_rl.experiments.bench_figures import main

if __name__ == "__main__":
    main()
