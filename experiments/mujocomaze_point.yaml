# The paper's MujocoMaze suite (section 4.3, fig. 8a) on our port, its Point tasks UMaze and
# 4Rooms (v1, the sparse goal reward; v0 behaves the same, see docs/envs.md): PPO, base preset,
# the five noises, 5 seeds. The paper's text states no budget for fig. 8a (its axes are not in
# the text); 1M steps per run, as our long custom-maze configs (maze_static_long.yaml). Not run.
#   perlin-rl sweep --config experiments/mujocomaze_point.yaml --out runs/mujocomaze_point
# Reading of appendix C's n_steps: per_env, the one under which white noise fails on
# MountainCar as figure 6a shows (issue 11 run 1, docs/results.md); total is not run here.
envs: [mujocomaze/PointUMaze-v1, mujocomaze/Point4Rooms-v1]
noises: [perlin, white, gsde, pink, halfbeta]
seeds: 5
timesteps: 1000000
eval_every: 50000
eval_episodes: 5
samples: per_env
