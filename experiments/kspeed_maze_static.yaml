# Issue 6, Perlin's k_speed sensitivity and its two normalisers on the custom MazeStatic:
# PPO, base preset, 5 seeds, 300k steps (the budget of maze_static.yaml). k_speed 1.0 (an
# integer) is refused by the noise (every step would land on a lattice column), so 0.9 stands
# for the fastest setting.
#   perlin-rl sweep --config experiments/kspeed_maze_static.yaml --out runs/kspeed_maze_static
envs: [mazes/MazeStatic-v0]
seeds: 5
timesteps: 300000
eval_every: 25000
eval_episodes: 5
noises:
  - {name: perlin-k0.05, kind: perlin, noise_kwargs: {k_speed: 0.05}}
  - {name: perlin-k0.1, kind: perlin, noise_kwargs: {k_speed: 0.1}}
  - {name: perlin-k0.33, kind: perlin, noise_kwargs: {k_speed: 0.33}}
  - {name: perlin-k0.66, kind: perlin, noise_kwargs: {k_speed: 0.66}}
  - {name: perlin-k0.9, kind: perlin, noise_kwargs: {k_speed: 0.9}}
  - {name: perlin-quantile, kind: perlin, noise_kwargs: {k_speed: 0.33, normalize: quantile}}
