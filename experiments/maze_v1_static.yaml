# Issue 11's maze runs on the custom MazeStatic v1 (paper fig. 7 on MujocoMaze's kinematic Point,
# perlin_rl.envs.mujoco_maze.corners): PPO, base preset, the five noises plus Perlin at
# k_speed 0.05 and 0.1, 10 seeds, 1M steps per run. Not run yet.
#   perlin-rl sweep --config experiments/maze_v1_static.yaml --out runs/maze_v1_static
# Reading of appendix C's n_steps: per_env, the one under which white noise fails on
# MountainCar as figure 6a shows (issue 11 run 1, docs/results.md); total is not run here.
envs: [mazes/MazeStatic-v1]
seeds: 10
timesteps: 1000000
eval_every: 50000
eval_episodes: 5
samples: per_env
noises:
  - perlin
  - white
  - gsde
  - pink
  - halfbeta
  - {name: perlin-k0.05, kind: perlin, noise_kwargs: {k_speed: 0.05}}
  - {name: perlin-k0.1, kind: perlin, noise_kwargs: {k_speed: 0.1}}
