# @package _global_
# Movie S5: deliveries of the network figure replayed by the machinery of Movies S1-S4
# (microbot_rl/experiments/movies.py). Nothing is simulated: it reads
# results/fig_network/plot_data/trajectories.csv (the example delivery, params.example of
# conf/figure/fig_network.yaml, on the first network) and rebuilds that network's map from the
# figure config; `make fig-network` writes it after the figure.
figure_name: movie_network
figure_module: microbot_rl.experiments.movies
out_dir: ${paths.root}/results/fig_network/movie
params:
  width: 1024          # pixels (multiples of 16 for H.264)
  height: 448
  fps: 20
  frames: 120          # frames of motion, evenly spaced in time over the longest panel
  hold_s: 1.0          # s: the last frame held
  quality: 6           # imageio-ffmpeg's 1-10 (libx264 crf = 51 (1 - quality / 10))
  max_megabytes: 5.0   # a larger movie is an error
  max_blocked: 0.01    # fraction of saved positions allowed inside obstacles of the rebuilt map
  position_tolerance: 0.05   # a: how deep "inside" starts (saved positions are rounded to 0.01 a)
  data_dir: ${paths.root}/results         # holds fig_network/plot_data/trajectories.csv
  figure_dir: ${paths.root}/conf/figure   # the figure config that names each case's map
cases:
  S5:
    source: fig_network
    title: "Movie S5  delivery to a leaf site of a vessel network, mean flow 0.5 v_sp, 6 robots each"
    panels: [learned_h0, learned_h10, learned_h20]
    titles: ["learned, no RBCs", "learned, 10 % RBCs", "learned, 20 % RBCs"]
    rbc_near: 10.0
    elev: 15.0
