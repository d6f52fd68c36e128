# Issue 11's maze runs on the custom MazeRandomGoal v1 (paper fig. 7 on MujocoMaze's kinematic
# Point; the goal corner is in the observation): PPO, base preset, the five noises, 5 seeds,
# 1M steps per run. Not run yet.
#   perlin-rl sweep --config experiments/maze_v1_random_goal.yaml --out runs/maze_v1_random_goal
# Reading of appendix C's n_steps: per_env, the one under which white noise fails on
# MountainCar as figure 6a shows (issue 11 run 1, docs/results.md); total is not run here.
envs: [mazes/MazeRandomGoal-v1]
noises: [perlin, white, gsde, pink, halfbeta]
seeds: 5
timesteps: 1000000
eval_every: 50000
eval_episodes: 5
samples: per_env
