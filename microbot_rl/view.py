"""``python -m microbot_rl.view figure=fig3 case=R50_f10``: runs :mod:`microbot_rl.cli.view`."""

import runpy

if __name__ == "__main__":
    # As __main__, as `python -m microbot_rl.cli.view` runs it.
    runpy.run_module("microbot_rl.cli.view", run_name="__main__", alter_sys=True)
