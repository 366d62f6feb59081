# python -m microbot_rl.view figure=fig3 case=R50_f10: an interactive 3-D HTML of one figure case
# (vessel wall, RBCs, trajectories, targets) from its saved results. The figure and its cases
# are composed as for microbot-reproduce.
defaults:
  - reproduce
  - _self_

out: null            # the HTML file; null: outputs/view/<figure>_<case>.html

hydra:
  run:
    dir: outputs/view
  output_subdir: null
  job:
    chdir: false
