# Issue 6, the custom MazeRandomGoal (paper fig. 7): PPO with the base preset, all five noises,
# 5 seeds, 100k steps per run (a reduced budget; see docs/results.md).
#   perlin-rl sweep --config experiments/maze_random_goal.yaml --out runs/maze_random_goal
envs: [mazes/MazeRandomGoal-v0]
noises: [perlin, white, gsde, pink, halfbeta]
seeds: 5
timesteps: 100000
eval_every: 20000
eval_episodes: 5
