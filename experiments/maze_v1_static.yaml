# Issue 11's maze runs on the custom MazeStatic v1 (paper fig. 7 on MujocoMaze's kinematic Point,
# perlin_rl.envs.mujoco_maze.corners): PPO, base preset, the five noises plus Perlin at
# k_speed 0.05 and 0.1, 10 seeds, 1M steps per run. Not run yet (issue 10 only adds it).
#   perlin-rl sweep --config experiments/maze_v1_static.yaml --out runs/maze_v1_static
envs: [mazes/MazeStatic-v1]
seeds: 10
timesteps: 1000000
eval_every: 50000
eval_episodes: 5
noises:
  - perlin
  - white
  - gsde
  - pink
  - halfbeta
  - {name: perlin-k0.05, kind: perlin, noise_kwargs: {k_speed: 0.05}}
  - {name: perlin-k0.1, kind: perlin, noise_kwargs: {k_speed: 0.1}}
