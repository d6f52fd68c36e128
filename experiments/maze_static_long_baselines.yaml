# Issue 6, the baselines of maze_static_long.yaml: white and HalfBeta on the custom MazeStatic
# (paper fig. 7), PPO, base preset, 5 seeds, 1M steps per run (a separate sweep because
# maze_static_long.yaml's results were stored first; a run depends only on its env, noise and seed).
#   perlin-rl sweep --config experiments/maze_static_long_baselines.yaml --out runs/maze_static_long_baselines
envs: [mazes/MazeStatic-v0]
noises: [white, halfbeta]
seeds: 5
timesteps: 1000000
eval_every: 50000
eval_episodes: 5
