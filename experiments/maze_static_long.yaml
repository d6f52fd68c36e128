# Issue 6, a longer budget for Perlin noise alone on the custom MazeStatic (paper fig. 7):
# PPO, base preset, k_speed 0.33, 5 seeds, 1M steps per run (the paper's budget per run).
#   perlin-rl sweep --config experiments/maze_static_long.yaml --out runs/maze_static_long
envs: [mazes/MazeStatic-v0]
noises: [perlin]
seeds: 5
timesteps: 1000000
eval_every: 50000
eval_episodes: 5
