# @package _global_
# Movies S1-S4: the saved trajectories of Figs. 2-4 replayed among the cells of their maps.
# Nothing is simulated: `make movies` reads results/fig{2,3,4}/plot_data/trajectories.csv
# (committed; `make fig2 fig3 fig4` rewrite them) and rebuilds each panel's map from the world
# spec in conf/figure/fig{3,4}.yaml (the case's vessel, its lowest map seed).
figure_name: movies
figure_module: microbot_rl.experiments.movies
params:
  width: 1024          # pixels (multiples of 16 for H.264)
  height: 576
  fps: 20
  frames: 160          # frames of motion, evenly spaced in time over the longest panel
  hold_s: 1.0          # s: the last frame held
  quality: 6           # imageio-ffmpeg's 1-10 (libx264 crf = 51 (1 - quality / 10))
  max_megabytes: 5.0   # a larger movie is an error
  max_blocked: 0.01    # fraction of saved positions allowed inside obstacles of the rebuilt map
  position_tolerance: 0.05   # a: how deep "inside" starts (saved positions are rounded to 0.01 a)
  data_dir: ${paths.root}/results         # holds <fig>/plot_data/trajectories.csv
  figure_dir: ${paths.root}/conf/figure   # the figure configs that name each case's map
cases:
  S1:
    source: fig2
    title: "Movie S1  free space, 26 lattice targets (Fig. 2C, E, F)"
    panels: [lattice, lattice_flow0.5_remap, lattice_flow0.8_remap, lattice_flow0.8]
    titles: ["still fluid", "flow 0.5 v_sp along x, remapped", "flow 0.8 v_sp, remapped",
             "flow 0.8 v_sp, plain policy"]
    step_stride: 2     # fig2's plot data keep every 2nd control step and no time column
    size: [1024, 384]
    elev: 22.0
  S2:
    source: fig3
    title: "Movie S2  the axis path in vessels with RBCs (Fig. 3D-I), 6 robots each"
    panels: [R12_f10, R25_f10, R50_f5, R50_f10]
    titles: ["R12, 10 % RBCs", "R25, 10 %", "R50, 5 %", "R50, 10 %"]
    window: 100.0
    rbc_near: 15.0
    size: [1024, 448]
    elev: 12.0
  S3:
    source: fig3
    title: "Movie S3  curved vessels with 10 % RBCs (Fig. 3J-L), 6 robots each"
    panels: [curved_R1_5, curved_R1_15]
    titles: ["curved, R1 = 5 a", "curved, R1 = 15 a"]
    window: 100.0
    rbc_near: 15.0
    elev: 12.0
  S4:
    source: fig4
    title: "Movie S4  patrol of an R50 vessel along Eq. 2 (Fig. 4), one robot each"
    panels: [f0_learned, f5_learned, f10_learned]
    titles: ["no RBCs", "5 % RBCs", "10 % RBCs"]
    rbc_near: 8.0
    trail: 4.0         # tau (~400 a of path, about two turns of the helix)
    size: [960, 416]
    elev: 25.0
